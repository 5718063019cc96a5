// hubot study run's report.md, from the run's summary and trials.
#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "study_results.hpp"

namespace hubot::cli {

namespace {

using study::Design;
using study::Task;

std::string number(double v) {
  if (!std::isfinite(v)) return "n/a";
  return std::abs(v) >= 10 ? fmt::format("{:.1f}", v) : fmt::format("{:.3g}", v);
}

}  // namespace

std::string report_markdown(const StudyFacts& f, const std::vector<TrialResult>& results,
                            const nlohmann::json& summary, const nlohmann::json& paper) {
  std::ostringstream r;
  r << "# The simulated user study\n\n";
  r << fmt::format(
      "Seed {}, {} subjects ({} experienced), design {}, {} trials of which {} failed; wall time "
      "{:.0f} s; task "
      "progress by the {} estimator.{}\n\n",
      f.options.seed, f.subjects, f.experienced, f.options.design, results.size(), f.failed,
      summary["wall_time_s"].get<double>(),
      f.options.progress == "forward" ? "forward (CHMM)" : "windowed",
      f.options.automated_speed == 1.0
          ? std::string()
          : fmt::format(" Automated surgemes at {}× the demonstrations' speed.",
                        f.options.automated_speed));
  r << "The population was fitted to the paper's first manual peg transfer only (time and master "
       "distances); every "
       "other figure is the simulation's prediction (docs/study.md).\n\n";
  for (Task task : f.tasks) {
    const std::string tn = study::task_name(task);
    const int count = task == Task::kPegTransfer ? 4 : 2;
    r << "## " << (task == Task::kPegTransfer ? "Peg transfer" : "Myomectomy") << "\n\n";
    r << "| trial | condition | completed | time [s] | master left [m] | master right [m] | "
         "efficiency left | efficiency right |\n";
    r << "|---|---|---|---|---|---|---|---|\n";
    for (int n = 1; n <= count; ++n) {
      const auto& t = summary["tasks"][tn]["trial"][std::to_string(n)];
      bool on = false;
      for (const TrialResult& x : results)
        if (x.trial.task == task && x.trial.number == n) on = x.trial.hubot;
      r << "| " << n << " | "
        << (f.design == Design::kBetween ? "both groups" : (on ? "Hubot" : "manual")) << " | "
        << t["completed"].get<std::size_t>() << "/" << t["run"].get<std::size_t>();
      for (const char* m :
           {"time_s", "master_left_m", "master_right_m", "efficiency_left", "efficiency_right"}) {
        const auto& s = t[m];
        r << " | "
          << (s.is_null()
                  ? std::string("n/a")
                  : number(s["mean"].get<double>()) + " ± " + number(s["sd"].get<double>()) +
                        " (median " + number(s["median"].get<double>()) + ")");
      }
      r << " |\n";
    }
    r << "\n";
    if (summary["tasks"][tn].contains("group_comparisons")) {
      r << "Between the groups at each trial (Hubot against manual): change of the means, the "
           "two-sided Mann-Whitney U "
           "test and the rank-biserial correlation r (positive: higher with Hubot).\n\n";
      r << "| trial | measure | n manual / Hubot | manual | Hubot | change | p | r "
           "|\n|---|---|---|---|---|---|---|---|\n";
      for (const auto& g : summary["tasks"][tn]["group_comparisons"])
        for (const auto& m : kCompared) {
          const auto& x = g[m];
          if (!x.contains("mann_whitney")) continue;
          r << "| " << g["trial"].get<int>() << " | " << m << " | "
            << x["n_manual"].get<std::size_t>() << " / " << x["n_hubot"].get<std::size_t>() << " | "
            << number(x["mean_manual"].get<double>()) << " | "
            << number(x["mean_hubot"].get<double>()) << " | "
            << fmt::format("{:+.0f} %", x["change_percent"].get<double>()) << " | "
            << fmt::format("{:.3g}", x["mann_whitney"]["p"].get<double>()) << " | "
            << fmt::format("{:+.2f}", x["mann_whitney"]["rank_biserial"].get<double>()) << " |\n";
        }
      r << "\n";
    }
    if (summary["tasks"][tn].contains("comparisons")) {
      r << "Paired comparisons (subjects who completed both trials): change of the means, the "
           "two-sided Wilcoxon "
           "signed-rank test, the rank-biserial correlation and Cohen's d_z with its bootstrap "
           "95 % interval.\n\n";
      r << "| comparison | measure | n | change | p | r | d_z [95 % CI] "
           "|\n|---|---|---|---|---|---|---|\n";
      for (const auto& c : summary["tasks"][tn]["comparisons"])
        for (const auto& m : kCompared) {
          const auto& x = c[m];
          if (!x.contains("mean_a")) continue;
          r << "| " << c["what"].get<std::string>() << " | " << m << " | "
            << x["n"].get<std::size_t>() << " | "
            << fmt::format("{:+.0f} %", x["change_percent"].get<double>()) << " | "
            << (x["wilcoxon"].is_null() ? std::string("n/a")
                                        : fmt::format("{:.3g}", x["wilcoxon"]["p"].get<double>()))
            << " | "
            << (x["wilcoxon"].is_null()
                    ? std::string("n/a")
                    : fmt::format("{:+.2f}", x["wilcoxon"]["rank_biserial"].get<double>()))
            << " | "
            << (x.contains("cohens_dz") ? fmt::format("{:+.2f} [{:+.2f}, {:+.2f}]",
                                                      x["cohens_dz"]["value"].get<double>(),
                                                      x["cohens_dz"]["ci95"][0].get<double>(),
                                                      x["cohens_dz"]["ci95"][1].get<double>())
                                        : std::string("n/a"))
            << " |\n";
        }
      r << "\n";
    }
  }
  r << "## Beside the paper\n\n";
  if (f.design != Design::kWithin)
    r << "The paper's figures come from its within-subject design; run `hubot study run --design "
         "within` to set them "
         "beside the simulation's.\n\n";
  else
    r << "Every figure the paper states, the simulated one, and whether the simulation "
         "reproduces "
         "its direction: the change from the trial it is compared with (trial 1 for trials 2 and "
         "3, trial 3 for trial 4) "
         "has the paper's sign and the paired Wilcoxon signed-rank test finds it (p < 0.05). "
         "\"fitted\": what the "
         "population was fitted to (the first manual peg transfer only).\n\n"
         "| figure | paper | simulated | direction reproduced |\n|---|---|---|---|\n";
  for (const auto& p : paper)
    r << "| " << p["what"].get<std::string>() << " | "
      << (p["sign_only"].get<bool>() ? std::string("higher") : number(p["paper"].get<double>()))
      << " | "
      << (p["simulated"].is_null()     ? std::string("n/a")
          : p["sign_only"].get<bool>() ? fmt::format("{:+.0f} %", p["simulated"].get<double>())
                                       : number(p["simulated"].get<double>()))
      << " | " << p["direction_reproduced"].get<std::string>() << " |\n";
  r << "\n";
  if (f.figures) {
    r << "## Figures\n\n![Tool paths, first manual and fourth Hubot peg "
         "transfer](figures/tool_paths.png)\n\n"
         "![Peg transfer](figures/peg_transfer.png)\n\n";
    if (f.tasks.size() > 1) r << "![Myomectomy](figures/myomectomy.png)\n\n";
  }
  if (f.failed) {
    r << "## Failed trials\n\n";
    for (const TrialResult& x : results)
      if (!x.completed) r << "- " << x.name << ": " << x.failure << "\n";
    r << "\n";
  }
  return r.str();
}

}  // namespace hubot::cli
