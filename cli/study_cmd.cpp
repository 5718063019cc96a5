// hubot study run: the paper's user study, simulated (docs/study.md). It learns the task model
// from generated demonstrations, draws the population, runs every trial of the protocol as a
// simulated-clock launch of launch_configs/sim_study.yaml (in parallel processes), and writes
// trials.csv, summary.json and report.md with the figures (scripts/study_figures.py).
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "hubot/core/files.hpp"
#include "hubot/core/output_folder.hpp"
#include "hubot/learning/generator.hpp"
#include "hubot/study/population.hpp"
#include "hubot/study/statistics.hpp"
#include "progress.hpp"
#include "study_results.hpp"

namespace hubot::cli {
namespace {

namespace fs = std::filesystem;
using study::Design;
using study::Task;
using study::Trial;

/// The measures of a trial, in the order of trials.csv.
const std::vector<std::string> kMeasures = {"time_s",           "master_left_m", "master_right_m",
                                            "robot_left_m",     "robot_right_m", "efficiency_left",
                                            "efficiency_right", "clutches",      "corrections",
                                            "missed_grasps",    "takeovers"};

std::string trial_name(const Trial& t) {
  return fmt::format("s{:02d}_{}_{}", t.subject, study::task_name(t.task), t.number);
}

/// Reads a trial's report (sim_operator's YAML) into `r`; false with r.failure set if it cannot.
bool read_report(const std::string& file, TrialResult& r) {
  try {
    const YAML::Node y = YAML::LoadFile(file);
    auto num = [](const YAML::Node& n) -> std::optional<double> {
      if (!n || n.IsNull()) return std::nullopt;
      return n.as<double>();
    };
    r.completed = y["completed"].as<bool>();
    r.measures["time_s"] = num(y["time_s"]);
    r.measures["master_left_m"] = num(y["master_distance_m"][0]);
    r.measures["master_right_m"] = num(y["master_distance_m"][1]);
    r.measures["robot_left_m"] = num(y["robot_distance_m"][0]);
    r.measures["robot_right_m"] = num(y["robot_distance_m"][1]);
    r.measures["efficiency_left"] = num(y["efficiency"][0]);
    r.measures["efficiency_right"] = num(y["efficiency"][1]);
    for (const char* k : {"clutches", "corrections", "missed_grasps", "takeovers"})
      r.measures[k] = num(y[k]);
    if (!r.completed) r.failure = "the task was not completed";
    return true;
  } catch (const std::exception& e) {
    r.failure = file + ": " + e.what();
    return false;
  }
}

/// Runs `argv` to its end, its output to `log`; its exit status (127: could not start).
int run_to_end(const std::vector<std::string>& argv, const std::string& log) {
  const pid_t pid = spawn(argv, log);
  if (pid < 0) return 127;
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/// The progress of the trials: a bar on a terminal, a line per trial otherwise.
class TrialProgress {
 public:
  explicit TrialProgress(std::size_t total) : total_(total), bar_("hubot study", "trials", total) {}
  void finished(const TrialResult& r) {
    ++done_;
    failed_ += !r.completed;
    if (bar_.on_terminal())
      bar_.update(done_, ", " + std::to_string(failed_) + " failed");
    else
      std::fprintf(stderr, "trial %zu/%zu %s (%s): %s\n", done_, total_, r.name.c_str(),
                   r.trial.hubot ? "Hubot" : "manual",
                   r.completed
                       ? fmt::format("completed in {:.1f} s", *r.measures.at("time_s")).c_str()
                       : ("FAILED: " + r.failure).c_str());
  }

 private:
  std::size_t total_, done_ = 0, failed_ = 0;
  Progress bar_;
};

std::vector<double> values(const std::vector<TrialResult>& rs, Task task, int number,
                           const std::string& m) {
  std::vector<double> out;
  for (const TrialResult& r : rs)
    if (r.trial.task == task && r.trial.number == number && r.completed && r.measures.at(m))
      out.push_back(*r.measures.at(m));
  return out;
}

/// The values of measure m in trial `number` of a task, of the subjects with Hubot on (or off).
std::vector<double> group_values(const std::vector<TrialResult>& rs, Task task, int number,
                                 bool hubot, const std::string& m) {
  std::vector<double> out;
  for (const TrialResult& r : rs)
    if (r.trial.task == task && r.trial.number == number && r.trial.hubot == hubot && r.completed &&
        r.measures.at(m))
      out.push_back(*r.measures.at(m));
  return out;
}

/// The paired values of measure m between trials a and b of a task, over the subjects who completed
/// both.
std::pair<std::vector<double>, std::vector<double>> paired(const std::vector<TrialResult>& rs,
                                                           Task task, int a, int b,
                                                           const std::string& m) {
  std::map<int, std::pair<std::optional<double>, std::optional<double>>> by;
  for (const TrialResult& r : rs) {
    if (r.trial.task != task || !r.completed) continue;
    if (r.trial.number == a) by[r.trial.subject].first = r.measures.at(m);
    if (r.trial.number == b) by[r.trial.subject].second = r.measures.at(m);
  }
  std::pair<std::vector<double>, std::vector<double>> out;
  for (const auto& [s, v] : by)
    if (v.first && v.second) {
      out.first.push_back(*v.first);
      out.second.push_back(*v.second);
    }
  return out;
}

nlohmann::json summary_json(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const study::Summary s = study::summarize(v);
  return {{"n", s.n},   {"mean", s.mean}, {"sd", s.sd},   {"median", s.median},
          {"q1", s.q1}, {"q3", s.q3},     {"min", s.min}, {"max", s.max}};
}

struct Comparison {
  Task task;
  int a, b;
  std::string what;
};

nlohmann::json compare(const std::vector<TrialResult>& rs, const Comparison& c,
                       const std::string& m, std::uint64_t seed) {
  const auto [x, y] = paired(rs, c.task, c.a, c.b, m);
  nlohmann::json j = {{"n", x.size()}};
  if (x.size() < 2) return j;
  const study::Summary sx = study::summarize(x), sy = study::summarize(y);
  j["mean_a"] = sx.mean;
  j["mean_b"] = sy.mean;
  j["change_percent"] = sx.mean != 0 ? 100.0 * (sy.mean - sx.mean) / sx.mean : 0.0;
  try {
    const study::SignedRankTest w = study::wilcoxon_signed_rank(y, x);
    j["wilcoxon"] = {{"n", w.n},
                     {"statistic", w.statistic},
                     {"p", w.p},
                     {"exact", w.exact},
                     {"rank_biserial", w.rank_biserial}};
  } catch (const std::invalid_argument&) {
    j["wilcoxon"] = nullptr;  // every difference zero
  }
  // Cohen's d_z of b − a, with its percentile-bootstrap 95 % interval (the pairs resampled).
  double dz = std::nan("");
  try {
    dz = study::cohens_dz(y, x);
  } catch (const std::invalid_argument&) {
    // the differences do not vary: no standardized effect
  }
  if (std::isfinite(dz)) {
    const study::Interval ci = study::bootstrap_interval(
        y, x,
        [](const std::vector<double>& p, const std::vector<double>& q) {
          try {
            return study::cohens_dz(p, q);
          } catch (const std::invalid_argument&) {
            return std::nan("");  // a resample whose differences do not vary: left out
          }
        },
        0.95, 2000, seed);
    j["cohens_dz"] = {{"value", dz}, {"ci95", {ci.low, ci.high}}};
  }
  return j;
}

/// A figure the paper states, beside the simulated one.
struct PaperFigure {
  std::string what;
  Task task;
  std::string measure;
  int trial;      ///< the trial whose mean it is
  int reference;  ///< 0: a level; else the trial it is compared with (the direction is checked)
  double
      paper;  ///< the paper's value (a mean, in the measure's unit), or a change in % when `change`
  bool change = false;
  bool sign_only = false;  ///< the paper states only the change's sign ("higher")
};

const std::vector<PaperFigure>& paper_figures() {
  static const std::vector<PaperFigure> f = {
      {"peg transfer time, trial 1 (manual) [s]", Task::kPegTransfer, "time_s", 1, 0, 100.0},
      {"peg transfer time, trial 2 (Hubot) [s]", Task::kPegTransfer, "time_s", 2, 1, 56.0},
      {"peg transfer time, trial 3 (manual) [s]", Task::kPegTransfer, "time_s", 3, 1, 75.0},
      {"peg transfer time, trial 4 (Hubot) [s]", Task::kPegTransfer, "time_s", 4, 3, 42.5},
      {"peg transfer time, trial 3 vs 1 [%]", Task::kPegTransfer, "time_s", 3, 1, -25.0, true},
      {"master distance left, trial 1 [m]", Task::kPegTransfer, "master_left_m", 1, 0, 0.58},
      {"master distance left, trial 2 [m]", Task::kPegTransfer, "master_left_m", 2, 1, 0.200},
      {"master distance left, trial 3 [m]", Task::kPegTransfer, "master_left_m", 3, 1, 0.576},
      {"master distance left, trial 4 [m]", Task::kPegTransfer, "master_left_m", 4, 3, 0.174},
      {"master distance right, trial 1 [m]", Task::kPegTransfer, "master_right_m", 1, 0, 0.49},
      {"master distance right, trial 2 [m]", Task::kPegTransfer, "master_right_m", 2, 1, 0.146},
      {"master distance right, trial 3 [m]", Task::kPegTransfer, "master_right_m", 3, 1, 0.432},
      {"master distance right, trial 4 [m]", Task::kPegTransfer, "master_right_m", 4, 3, 0.128},
      {"master distance left, trial 2 vs 1 [%]", Task::kPegTransfer, "master_left_m", 2, 1, -65.0,
       true},
      {"master distance right, trial 2 vs 1 [%]", Task::kPegTransfer, "master_right_m", 2, 1, -70.0,
       true},
      {"master distance left, trial 4 vs 1 [%]", Task::kPegTransfer, "master_left_m", 4, 1, -70.0,
       true},
      {"master distance right, trial 4 vs 1 [%]", Task::kPegTransfer, "master_right_m", 4, 1, -74.0,
       true},
      {"efficiency left higher with Hubot (trial 2 vs 1)", Task::kPegTransfer, "efficiency_left", 2,
       1, +1, true, true},
      {"efficiency right higher with Hubot (trial 2 vs 1)", Task::kPegTransfer, "efficiency_right",
       2, 1, +1, true, true},
      {"efficiency left higher with Hubot (trial 4 vs 3)", Task::kPegTransfer, "efficiency_left", 4,
       3, +1, true, true},
      {"efficiency right higher with Hubot (trial 4 vs 3)", Task::kPegTransfer, "efficiency_right",
       4, 3, +1, true, true},
      {"myomectomy time, manual [s]", Task::kMyomectomy, "time_s", 1, 0, 240.6},
      {"myomectomy time, Hubot [s]", Task::kMyomectomy, "time_s", 2, 1, 186.2},
      {"myomectomy time, Hubot vs manual [%]", Task::kMyomectomy, "time_s", 2, 1, -22.6, true},
      {"myomectomy master distance left, manual [m]", Task::kMyomectomy, "master_left_m", 1, 0,
       1.164},
      {"myomectomy master distance left, Hubot [m]", Task::kMyomectomy, "master_left_m", 2, 1,
       0.555},
      {"myomectomy master distance right, manual [m]", Task::kMyomectomy, "master_right_m", 1, 0,
       1.362},
      {"myomectomy master distance right, Hubot [m]", Task::kMyomectomy, "master_right_m", 2, 1,
       0.623},
      {"myomectomy efficiency left higher with Hubot", Task::kMyomectomy, "efficiency_left", 2, 1,
       +1, true, true},
      {"myomectomy efficiency right higher with Hubot", Task::kMyomectomy, "efficiency_right", 2, 1,
       +1, true, true},
  };
  return f;
}

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

}  // namespace

int study_run(const StudyOptions& o) {
  Design design;
  if (o.design == "within")
    design = Design::kWithin;
  else if (o.design == "between")
    design = Design::kBetween;
  else {
    std::cerr << "hubot study run: --design: 'within' or 'between', not '" << o.design << "'\n";
    return 2;
  }
  if (o.subjects < 1 || o.subjects > 1000) {
    std::cerr << "hubot study run: --subjects: from 1 to 1000, not " << o.subjects << "\n";
    return 2;
  }
  const std::string graph =
      o.graph.empty() ? std::string(HUBOT_SOURCE_DIR) + "/launch_configs/sim_study.yaml" : o.graph;
  if (!fs::is_regular_file(graph)) {
    std::cerr << "hubot study run: the trial graph " << graph << " does not exist (--graph)\n";
    return 2;
  }
  const fs::path out(o.out);
  std::error_code ec;
  if (fs::exists(out) && !fs::is_empty(out, ec)) {
    if (!o.overwrite) {
      std::cerr << "hubot study run: " << o.out
                << " exists and is not empty (--overwrite replaces it)\n";
      return 2;
    }
    // Only a study folder this command made, and never /, a home folder, the source tree or a
    // folder holding the trial graph.
    if (const std::string why =
            files::replace_output_folder(o.out, "hubot study run", {graph}, {HUBOT_SOURCE_DIR});
        !why.empty()) {
      std::cerr << "hubot study run: " << why << "\n";
      return 2;
    }
  }
  for (const char* d : {"", "logs", "trials", "paths", "figures"}) {
    fs::create_directories(out / d, ec);
    if (ec) {
      std::cerr << "hubot study run: cannot create " << (out / d).string() << ": " << ec.message()
                << "\n";
      return 2;
    }
  }
  if (const std::string why = files::mark_output_folder(o.out, "hubot study run"); !why.empty()) {
    std::cerr << "hubot study run: " << why << "\n";
    return 2;
  }
  const int jobs =
      o.jobs > 0 ? o.jobs : std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
  const auto started = std::chrono::steady_clock::now();

  // The models: learned from the demonstrator's generated demonstrations of each task, as
  // scripts/demo.sh does; as in the paper's study the board is fixed, the model absolute (no
  // camera).
  const std::string self = self_path();
  std::map<Task, std::string> model;
  for (Task task : {Task::kPegTransfer, Task::kMyomectomy}) {
    const std::string tn = study::task_name(task);
    model[task] = (out / (tn + "_model.yaml")).string();
    std::cerr << "hubot study: learning the " << tn << " model from 6 generated demonstrations\n";
    const fs::path demos_dir = out / "demos" / tn;
    if (run_to_end({self, "demo", "generate", "--task", tn, "--count", "6", "--seed",
                    std::to_string(o.seed), "--fixed-board", "-o", demos_dir.string()},
                   (out / "logs" / (tn + "_demos.log")).string()) != 0) {
      std::cerr << "hubot study run: generating the " << tn << " demonstrations failed (logs/" << tn
                << "_demos.log)\n";
      return 1;
    }
    std::vector<std::string> learn = {self, "learn"};
    std::vector<std::string> demos;
    for (const auto& e : fs::directory_iterator(demos_dir))
      if (e.path().extension() == ".csv") demos.push_back(e.path().string());
    std::sort(demos.begin(), demos.end());
    learn.insert(learn.end(), demos.begin(), demos.end());
    learn.insert(learn.end(), {"-o", model[task]});
    if (run_to_end(learn, (out / "logs" / (tn + "_learn.log")).string()) != 0) {
      std::cerr << "hubot study run: learning the " << tn << " model failed (logs/" << tn
                << "_learn.log)\n";
      return 1;
    }
  }

  const study::Population population = study::Population::calibrated();
  const int experienced = study::experienced_of(o.subjects),
            second = study::myomectomy_of(o.subjects);
  const std::vector<study::Subject> subjects =
      study::draw_subjects(population, o.seed, o.subjects, experienced, second);
  const std::vector<Trial> trials = study::protocol(subjects, design);
  std::vector<TrialResult> results(trials.size());
  std::cerr << "hubot study: " << subjects.size() << " subjects (" << experienced
            << " experienced), " << trials.size() << " trials, " << jobs << " at a time\n";

  TrialProgress progress(trials.size());
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  auto start_trial = [&](std::size_t i) {
    TrialResult& r = results[i];
    r.trial = trials[i];
    r.name = trial_name(r.trial);
    r.experienced = subjects[static_cast<std::size_t>(r.trial.subject - 1)].experienced;
    const std::uint64_t trial_seed =
        o.seed * 100000 + static_cast<std::uint64_t>(r.trial.subject) * 100 +
        (r.trial.task == Task::kMyomectomy ? 50 : 0) + static_cast<std::uint64_t>(r.trial.number);
    // Every trial's simulated clock starts at 1970-01-01 whenever it runs, so that the same seed
    // gives the same numbers to the last bit (a date's larger seconds round time differently).
    std::vector<std::string> argv = {self, "launch", graph, "--clock-origin", "0"};
    auto arg = [&](const std::string& k, const std::string& v) {
      argv.insert(argv.end(), {"--arg", k + "=" + v});
    };
    arg("model", model[r.trial.task]);
    arg("task", study::task_name(r.trial.task));
    if (r.trial.task == Task::kMyomectomy) {
      // The myomectomy's sites: the organ and the uterus.
      auto site = [](const Eigen::Vector3d& v) {
        return fmt::format("[{}, {}, {}]", v.x(), v.y(), v.z());
      };
      arg("site2", site(learning::kOrganSite));
      arg("site3", site(learning::kUterusSite));
    }
    arg("hubot", r.trial.hubot ? "true" : "false");
    arg("automated_speed", fmt::format("{}", o.automated_speed));
    arg("progress", o.progress);
    arg("subject", std::to_string(r.trial.subject));
    arg("subjects", std::to_string(o.subjects));
    arg("population_seed", std::to_string(o.seed));
    arg("trial", std::to_string(r.trial.number));
    arg("seed", std::to_string(trial_seed % 1000000));
    arg("report", (out / "trials" / (r.name + ".yaml")).string());
    arg("tool_path", (out / "paths" / (r.name + ".csv")).string());
    const pid_t pid = spawn(argv, (out / "logs" / (r.name + ".log")).string());
    if (pid < 0) {
      r.failure = std::string("cannot start the trial: ") + std::strerror(errno);
      progress.finished(r);
      return;
    }
    running[pid] = i;
  };
  while (next < trials.size() || !running.empty()) {
    while (next < trials.size() && static_cast<int>(running.size()) < jobs) start_trial(next++);
    if (running.empty()) continue;
    int st = 0;
    const pid_t pid = waitpid(-1, &st, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    TrialResult& r = results[it->second];
    running.erase(it);
    const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    const std::string report = (out / "trials" / (r.name + ".yaml")).string();
    const bool read = read_report(report, r);
    if (code != 0 && r.failure.empty())
      r.failure = fmt::format("the launch exited with {} (logs/{}.log)", code, r.name);
    if (!read || code != 0) r.completed = false;
    progress.finished(r);
  }

  // trials.csv: every trial, failed ones too (their measures empty, the reason given).
  {
    files::AtomicFile csv((out / "trials.csv").string());
    auto& f = csv.stream();
    f << "subject,experienced,task,trial,hubot,completed";
    for (const auto& m : kMeasures) f << "," << m;
    f << ",failure\n";
    for (const TrialResult& r : results) {
      f << r.trial.subject << "," << (r.experienced ? 1 : 0) << ","
        << study::task_name(r.trial.task) << "," << r.trial.number << "," << (r.trial.hubot ? 1 : 0)
        << "," << (r.completed ? 1 : 0);
      for (const auto& m : kMeasures) {
        f << ",";
        const auto it = r.measures.find(m);
        if (r.completed && it != r.measures.end() && it->second)
          f << fmt::format("{}", *it->second);
      }
      std::string why = r.failure;
      std::replace(why.begin(), why.end(), ',', ';');
      f << "," << why << "\n";
    }
    std::string why;
    if (!csv.commit(&why)) {
      std::cerr << "hubot study run: " << why << "\n";
      return 1;
    }
  }

  // summary.json: the subjects, each trial's summaries, the comparisons, the paper's figures.
  nlohmann::json j;
  j["seed"] = o.seed;
  j["design"] = o.design;
  j["automated_speed"] = o.automated_speed;
  j["progress"] = o.progress;
  j["subjects"] = nlohmann::json::array();
  for (const auto& s : subjects)
    j["subjects"].push_back({{"id", s.id},
                             {"experienced", s.experienced},
                             {"myomectomy", s.myomectomy},
                             {"fitts_a_s", s.params.fitts_a},
                             {"fitts_b_s_per_bit", s.params.fitts_b},
                             {"motor_noise_s", s.params.motor_noise},
                             {"depth_perception_m", s.params.depth_perception},
                             {"plan_pause_s", s.params.plan_pause},
                             {"search_pause_s", s.params.search_pause},
                             {"clutch_at", s.params.clutch_at},
                             {"practice", s.params.practice}});
  std::size_t failed = 0;
  for (const TrialResult& r : results) failed += !r.completed;
  j["trials"] = {{"run", results.size()}, {"failed", failed}};
  std::vector<Task> tasks = {Task::kPegTransfer};
  for (const Trial& t : trials)
    if (t.task == Task::kMyomectomy) {
      tasks.push_back(Task::kMyomectomy);
      break;
    }
  for (Task task : tasks) {
    const std::string tn = study::task_name(task);
    const int count = task == Task::kPegTransfer ? 4 : 2;
    for (int n = 1; n <= count; ++n) {
      nlohmann::json t;
      std::size_t run = 0, done = 0;
      for (const TrialResult& r : results)
        if (r.trial.task == task && r.trial.number == n) ++run, done += r.completed;
      t["run"] = run;
      t["completed"] = done;
      for (const auto& m : kMeasures) t[m] = summary_json(values(results, task, n, m));
      j["tasks"][tn]["trial"][std::to_string(n)] = t;
    }
    if (design == Design::kBetween) {
      // The groups compared at each trial: the Mann-Whitney U test of Hubot against manual.
      for (int n = 1; n <= count; ++n) {
        nlohmann::json g = {{"trial", n}};
        for (const auto& m : kCompared) {
          const auto manual = group_values(results, task, n, false, m),
                     hubot = group_values(results, task, n, true, m);
          nlohmann::json x = {{"n_manual", manual.size()}, {"n_hubot", hubot.size()}};
          if (!manual.empty() && !hubot.empty()) {
            const double a = mean_of(manual), b = mean_of(hubot);
            const study::RankSumTest t = study::mann_whitney_u(hubot, manual);
            x["mean_manual"] = a;
            x["mean_hubot"] = b;
            x["change_percent"] = a != 0 ? 100.0 * (b - a) / a : 0.0;
            x["mann_whitney"] = {
                {"u", t.u}, {"p", t.p}, {"exact", t.exact}, {"rank_biserial", t.rank_biserial}};
          }
          g[m] = x;
        }
        j["tasks"][tn]["group_comparisons"].push_back(g);
      }
    }
    if (design == Design::kWithin) {
      std::vector<Comparison> cs =
          task == Task::kPegTransfer
              ? std::vector<Comparison>{{task, 1, 2, "manual 1 vs Hubot 2"},
                                        {task, 3, 4, "manual 3 vs Hubot 4"},
                                        {task, 1, 3, "manual 1 vs manual 3 (practice)"},
                                        {task, 2, 4, "Hubot 2 vs Hubot 4 (practice)"},
                                        {task, 1, 4, "manual 1 vs Hubot 4"}}
              : std::vector<Comparison>{{task, 1, 2, "manual vs Hubot"}};
      for (const auto& c : cs) {
        nlohmann::json cj = {{"a", c.a}, {"b", c.b}, {"what", c.what}};
        for (const auto& m : kCompared) cj[m] = compare(results, c, m, o.seed);
        j["tasks"][tn]["comparisons"].push_back(cj);
      }
    }
  }
  // The paper's figures beside the simulated ones. A direction is reproduced when the simulated
  // change from the reference trial has the paper's sign and the paired Wilcoxon test finds it
  // (p < 0.05); the same sign without that is said so.
  nlohmann::json paper = nlohmann::json::array();
  for (const PaperFigure& p : paper_figures()) {
    // The paper's figures come from its within-subject design: a between-groups study is not
    // compared.
    if (design != Design::kWithin) break;
    if (std::find(tasks.begin(), tasks.end(), p.task) == tasks.end()) continue;
    const double sim = mean_of(values(results, p.task, p.trial, p.measure));
    nlohmann::json row = {{"what", p.what}, {"paper", p.paper}, {"sign_only", p.sign_only}};
    double simulated = sim;
    // The first manual peg transfer's levels are what the population was fitted to; the
    // myomectomy's manual levels are predictions.
    std::string direction = p.task == Task::kPegTransfer ? "fitted" : "a level, predicted";
    if (p.reference) {
      const double ref = mean_of(values(results, p.task, p.reference, p.measure));
      if (p.change) simulated = 100.0 * (sim - ref) / ref;
      // The paper's sign: of the change it states, or of its level against its reference level.
      double paper_sign = p.paper;
      if (!p.change)
        for (const auto& f : paper_figures())
          if (f.task == p.task && f.measure == p.measure && f.trial == p.reference && !f.change)
            paper_sign = p.paper - f.paper;
      const auto [x, y] = paired(results, p.task, p.reference, p.trial, p.measure);
      const double sim_sign = sim - ref;
      if (!std::isfinite(sim_sign) || x.size() < 2) {
        direction = "n/a";
      } else if ((paper_sign < 0) != (sim_sign < 0)) {
        direction = "no (the opposite)";
      } else {
        double pv = 1;
        try {
          pv = study::wilcoxon_signed_rank(y, x).p;
        } catch (const std::invalid_argument&) {
        }
        direction = pv < 0.05 ? fmt::format("yes (p = {:.2g})", pv)
                              : fmt::format("no: the same sign, not significant (p = {:.2g})", pv);
      }
    }
    row["simulated"] =
        std::isfinite(simulated) ? nlohmann::json(simulated) : nlohmann::json(nullptr);
    row["direction_reproduced"] = direction;
    paper.push_back(row);
  }
  j["paper"] = paper;
  j["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  {
    files::AtomicFile f((out / "summary.json").string());
    f.stream() << j.dump(2) << "\n";
    std::string why;
    if (!f.commit(&why)) {
      std::cerr << "hubot study run: " << why << "\n";
      return 1;
    }
  }

  // The figures, drawn by matplotlib from trials.csv and the tool paths.
  bool figures = false;
  if (o.figures) {
    const std::string script = std::string(HUBOT_SOURCE_DIR) + "/scripts/study_figures.py";
    const int rc = run_to_end({"/usr/bin/python3", script, out.string()},
                              (out / "logs" / "figures.log").string());
    figures = rc == 0;
    if (!figures)
      std::cerr << "hubot study run: the figures were not drawn ("
                << (out / "logs" / "figures.log").string() << "; they need python3-matplotlib)\n";
  }

  // report.md
  {
    files::AtomicFile f((out / "report.md").string());
    StudyFacts facts{o, design, tasks, subjects.size(), experienced, failed, figures};
    f.stream() << report_markdown(facts, results, j, paper);
    std::string why;
    if (!f.commit(&why)) {
      std::cerr << "hubot study run: " << why << "\n";
      return 1;
    }
  }
  std::cerr << "hubot study: " << results.size() << " trials (" << failed << " failed) -> "
            << (out / "report.md").string() << "\n";
  return failed ? 1 : 0;
}

}  // namespace hubot::cli
