// `hubot __complete WORD...`: the candidates for the last word, for the bash completion of
// scripts/hubot-completion.bash: commands and flags from the command line's own definition,
// type names from the registry, topic names from a running graph (discovery on the domain).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hubot/idl/types.hpp"

namespace hubot::cli {

namespace {

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

/// The short name of a registered type ("RobotState"), or the full name if another type shares it.
std::vector<std::string> type_names() {
  std::vector<std::string> out;
  for (const auto& t : registered_types()) {
    out.emplace_back(t.name);
    const std::string full = t.name;
    out.push_back(full.substr(full.rfind(':') + 1));
  }
  return out;
}

}  // namespace

int complete(const CLI::App& app, const std::vector<std::string>& words, int domain) {
  if (words.empty()) return 0;
  const CLI::App* at = &app;
  std::string path;
  std::size_t positionals = 0;
  std::string previous;
  for (std::size_t i = 0; i + 1 < words.size(); ++i) {
    const std::string& w = words[i];
    const auto subs = at->get_subcommands([&](const CLI::App* s) { return s->get_name() == w; });
    if (!subs.empty() && positionals == 0) {
      at = subs.front();
      path += (path.empty() ? "" : " ") + w;
      continue;
    }
    if (!starts_with(w, "-") && !starts_with(previous, "-")) ++positionals;
    if (previous == "--domain") domain = std::atoi(w.c_str());
    previous = w;
  }
  const std::string& word = words.back();
  std::vector<std::string> candidates;
  if (starts_with(word, "-")) {
    for (const CLI::Option* opt : at->get_options())
      for (const auto& l : opt->get_lnames()) candidates.push_back("--" + l);
  } else if (previous == "--type") {
    candidates = type_names();
  } else {
    for (const CLI::App* s : at->get_subcommands([](const CLI::App*) { return true; }))
      candidates.push_back(s->get_name());
    if (candidates.empty() || positionals > 0) {
      candidates.clear();
      if (path == "type show" || (path == "topic pub" && positionals == 1)) {
        candidates = type_names();
      } else if ((path == "topic echo" || path == "topic hz" || path == "topic pub") &&
                 positionals == 0) {
        TopicOptions o;
        o.domain = domain;
        o.wait_s = 4.0;  // at most, when nothing answers
        candidates = live_topics(o);
      } else {
        return 1;  // files: the shell's own completion
      }
    }
  }
  for (const auto& c : candidates)
    if (starts_with(c, word)) std::cout << c << "\n";
  return 0;
}

}  // namespace hubot::cli
