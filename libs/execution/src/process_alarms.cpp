#include "hubot/execution/process_alarms.hpp"

namespace hubot::execution {

void ProcessAlarms::note(Kind kind, const std::string& process, const std::string& text,
                         double now_s) {
  entries_[process] = Entry{kind, text, now_s};
  noted_ = true;
}

bool ProcessAlarms::update(double now_s) {
  const auto gone = std::erase_if(entries_, [&](const auto& e) {
    return e.second.kind == Kind::kBack && now_s - e.second.since_s > back_hold_s_;
  });
  if (gone == 0 && !noted_) return false;
  noted_ = false;
  std::string text;
  for (const auto& [process, e] : entries_) text += (text.empty() ? "ALARM: " : "; ") + e.text;
  if (text == text_) return false;
  text_ = std::move(text);
  return true;
}

}  // namespace hubot::execution
