// hubot trial compare: the measures of simulated trials (the reports sim_operator writes) side
// by side — the seed paper's user-study measures.
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/yaml_check.hpp"

namespace hubot::cli {

int trial_compare(const std::vector<std::string>& reports) {
  struct Row {
    std::string name;
    YAML::Node r;
  };
  std::vector<Row> rows;
  for (const auto& file : reports) {
    try {
      YAML::Node r;
      if (const auto issue = load_checked_yaml(files::read_text(file, files::kMaxYamlBytes), r)) {
        std::fprintf(stderr, "hubot trial compare: %s:%d:%d: %s\n", file.c_str(), issue->line,
                     issue->column, issue->message.c_str());
        return 2;
      }
      for (const char* key : {"hubot", "completed", "time_s", "master_distance_m",
                              "robot_distance_m", "efficiency", "modes"})
        if (!r[key]) {
          std::fprintf(stderr, "hubot trial compare: %s: no '%s' (not a trial report)\n",
                       file.c_str(), key);
          return 2;
        }
      rows.push_back({file, r});
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hubot trial compare: %s: %s\n", file.c_str(), e.what());
      return 2;
    }
  }
  std::printf("%-28s %-6s %-9s %9s %21s %21s %19s\n", "trial", "hubot", "completed", "time [s]",
              "master dist. L/R [m]", "robot dist. L/R [m]", "efficiency L/R");
  for (const auto& [name, r] : rows) {
    const auto m = r["master_distance_m"], s = r["robot_distance_m"], e = r["efficiency"];
    // A measure the trial could not compute is null in its report: "n/a" here, never nan.
    auto v = [](const YAML::Node& n) {
      char b[32] = "n/a";
      if (n && !n.IsNull()) std::snprintf(b, sizeof b, "%.3f", n.as<double>());
      return std::string(b);
    };
    std::printf("%-28s %-6s %-9s %9.2f %10s / %-8s %10s / %-8s %8s / %-8s\n", name.c_str(),
                r["hubot"].as<bool>() ? "on" : "off", r["completed"].as<bool>() ? "yes" : "NO",
                r["time_s"].as<double>(), v(m[0]).c_str(), v(m[1]).c_str(), v(s[0]).c_str(),
                v(s[1]).c_str(), v(e[0]).c_str(), v(e[1]).c_str());
  }
  std::printf("\nmode timeline [s]\n");
  for (const auto& [name, r] : rows) {
    std::string line;
    for (const auto& m : r["modes"]) {
      char item[96];
      std::snprintf(item, sizeof item, "%s%.2f %s", line.empty() ? "" : ", ", m["t"].as<double>(),
                    m["mode"].as<std::string>().c_str());
      line += item;
    }
    std::printf("%-28s %s\n", name.c_str(), line.c_str());
  }
  for (const auto& row : rows)
    if (!row.r["completed"].as<bool>()) return 1;
  return 0;
}

}  // namespace hubot::cli
