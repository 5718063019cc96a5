// What the surgeon is shown of the graph's other processes (docs/deployment.md, "When a process
// dies"): from the launch's notices, each process's last one while it holds — a death while
// the process is being restarted, its return for a while after, down for good for ever.
#pragma once

#include <map>
#include <string>

namespace hubot::execution {

class ProcessAlarms {
 public:
  enum class Kind { kDied, kBack, kDown };

  /// `back_hold_s`: how long "runs again" stays shown.
  explicit ProcessAlarms(double back_hold_s = 10.0) : back_hold_s_(back_hold_s) {}

  /// The launch's notice of `process` (HOST/PROCESS) at `now_s`.
  void note(Kind kind, const std::string& process, const std::string& text, double now_s);

  /// Drops what no longer holds at `now_s`; true if text() changed since the last call. Makes
  /// the text only when a notice came or an entry went (it runs on the control loop's thread).
  bool update(double now_s);

  /// The alarms shown now, oldest process first, "; "-joined ("ALARM: " before); empty: none.
  const std::string& text() const { return text_; }

 private:
  struct Entry {
    Kind kind;
    std::string text;
    double since_s;
  };
  double back_hold_s_;
  std::map<std::string, Entry> entries_;
  std::string text_;
  bool noted_ = false;  // a notice since text_ was made
};

}  // namespace hubot::execution
