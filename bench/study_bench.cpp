// The simulated study's speed: a peg-transfer trial on the simulated clock, how many times
// faster than real time, through the runtime's in-process bus (with and without the recorder)
// and, as the reference in the same run, through Fast DDS's own intra-process path
// (HUBOT_SIM_THROUGH_DDS=1); then, with --study, the whole simulated study's wall time.
//   hubot_study_bench [--rounds 5] [--study] [--markdown]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {

struct Run {
  double graph_s = 0, run_wall_s = 0, process_wall_s = 0;
  bool ok = false;
};

/// Runs a shell command, its output captured; the process's wall time.
Run launch(const std::string& command) {
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  r.process_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto at = out.find("simulated clock, ");
  if (status != 0 || at == std::string::npos) {
    std::fprintf(stderr, "failed: %s\n%s\n", command.c_str(), out.c_str());
    return r;
  }
  r.ok = std::sscanf(out.c_str() + at, "simulated clock, %lf s graph time, %lf s wall time",
                     &r.graph_s, &r.run_wall_s) == 2;
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  bool study = false, markdown = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rounds" && i + 1 < argc)
      rounds = std::max(1, std::atoi(argv[++i]));
    else if (a == "--study")
      study = true;
    else if (a == "--markdown")
      markdown = true;
    else {
      std::fprintf(stderr, "usage: hubot_study_bench [--rounds N] [--study] [--markdown]\n");
      return 2;
    }
  }
  const std::string bin = HUBOT_BIN, configs = HUBOT_LAUNCH_CONFIGS;
  char tmpl[] = "/tmp/hubot_study_bench.XXXXXX";
  if (!mkdtemp(tmpl)) return 1;
  const std::string dir = tmpl;
  if (std::system((bin + " demo generate --count 6 --seed 1 --fixed-board -o " + dir +
                   "/demos > /dev/null && " + bin + " learn " + dir + "/demos/*.csv -o " + dir +
                   "/task.yaml > /dev/null 2>&1")
                      .c_str()) != 0)
    return 1;
  // Subject 1's first manual peg transfer (about 100 s of graph time), the study's teleoperation.
  const std::string trial = " --arg model=" + dir + "/task.yaml --arg subject=1 --arg hubot=false";
  const std::map<std::string, std::string> variants = {
      {"1 in-process bus, recorder on",
       bin + " launch " + configs +
           "/sim_peg_transfer.yaml --arg camera=false --arg overwrite=true" + trial +
           " --arg record=" + dir + "/bus.mcap"},
      {"2 in-process bus, no recorder",
       bin + " launch " + configs + "/sim_study.yaml" + trial + " --arg scale=0.3"},
      {"3 Fast DDS intra-process, recorder on (reference)",
       "HUBOT_SIM_THROUGH_DDS=1 " + bin + " launch " + configs +
           "/sim_peg_transfer.yaml --arg camera=false --arg overwrite=true" + trial +
           " --arg record=" + dir + "/dds.mcap"},
  };
  std::map<std::string, std::vector<double>> run_speed, process_speed, graph;
  for (int r = 0; r < rounds; ++r)
    for (const auto& [name, cmd] : variants) {
      const Run x = launch(cmd);
      if (!x.ok) return 1;
      run_speed[name].push_back(x.graph_s / x.run_wall_s);
      process_speed[name].push_back(x.graph_s / x.process_wall_s);
      graph[name].push_back(x.graph_s);
    }
  const double reference = median(run_speed["3 Fast DDS intra-process, recorder on (reference)"]);
  std::printf(markdown ? "| trial path | graph time [s] | × real time (run) | × real time (whole "
                         "process) | vs Fast DDS |\n|---|---|---|---|---|\n"
                       : "%-52s %14s %18s %28s %11s\n",
              "trial path", "graph time [s]", "x real time (run)", "x real time (whole process)",
              "vs Fast DDS");
  for (const auto& [name, cmd] : variants) {
    const double speed = median(run_speed[name]);
    if (markdown)
      std::printf("| %s | %.1f | %.1f | %.1f | %.2f |\n", name.c_str() + 2, median(graph[name]),
                  speed, median(process_speed[name]), speed / reference);
    else
      std::printf("%-52s %14.1f %18.1f %28.1f %11.2f\n", name.c_str() + 2, median(graph[name]),
                  speed, median(process_speed[name]), speed / reference);
  }
  std::printf(
      "\nmedians of %d rounds; run: the launch summary's graph time over its wall time; whole "
      "process: over the "
      "wall time of `hubot launch` from start to exit\n",
      rounds);
  if (study) {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system(
        (bin + " study run --no-figures -o " + dir + "/study > " + dir + "/study.log 2>&1")
            .c_str());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "\nthe whole study (hubot study run, 20 subjects, every trial of the protocol): %.0f s "
        "wall, exit %d\n",
        s, WIFEXITED(rc) ? WEXITSTATUS(rc) : -1);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
