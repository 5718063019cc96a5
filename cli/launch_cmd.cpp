// hubot launch: check, select this host's part, run process groups, summarize.
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <iostream>
#include <set>
#include <thread>

#include "commands.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/process.hpp"

namespace hubot::cli {

namespace {

std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "hubot";
  buf[n] = 0;
  return buf;
}

int run_children(const LaunchOptions& o, const std::set<std::string>& groups) {
  std::vector<pid_t> children;
  for (const auto& g : groups) {
    std::vector<std::string> argv = {self_path(), "launch", o.file, "--process", g};
    for (const auto& a : o.raw_args) {
      argv.push_back("--arg");
      argv.push_back(a);
    }
    if (!o.host.empty()) argv.insert(argv.end(), {"--host", o.host});
    for (const auto& c : o.only) argv.insert(argv.end(), {"--only", c});
    for (const auto& c : o.except) argv.insert(argv.end(), {"--except", c});
    if (o.duration_s) argv.insert(argv.end(), {"--duration", std::to_string(*o.duration_s)});
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
      std::cerr << "hubot: cannot start process group '" << g << "': " << std::strerror(errno) << "\n";
      for (pid_t c : children) kill(c, SIGTERM);
      return 1;
    }
    if (pid == 0) {
      // A group dies with its launch, even one killed with SIGKILL: never a graph running on,
      // adopted by init, that no one supervises.
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(1);  // the launch died before the line above
      std::vector<char*> cargv;
      for (auto& s : argv) cargv.push_back(s.data());
      cargv.push_back(nullptr);
      execv(cargv[0], cargv.data());
      std::perror("hubot: exec");
      _exit(127);
    }
    children.push_back(pid);
  }
  install_stop_signals();
  int worst = 0;
  std::size_t alive = children.size();
  bool forwarded = false;
  while (alive > 0) {
    if (stop_signal().load() && !forwarded) {
      for (pid_t c : children) kill(c, SIGTERM);
      forwarded = true;
    }
    int st = 0;
    const pid_t done = waitpid(-1, &st, WNOHANG);
    if (done > 0) {
      --alive;
      const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      worst = std::max(worst, code);
      if (code != 0 && !forwarded) {
        // All or nothing: one group failing ends the others.
        for (pid_t c : children)
          if (c != done) kill(c, SIGTERM);
        forwarded = true;
      }
      continue;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return worst;
}

}  // namespace

int launch(const LaunchOptions& o) {
  const Catalog catalog = Catalog::load();
  CheckedGraph g = check_graph_file(o.file, o.args, catalog);
  for (const auto& p : g.problems) std::cerr << p.str() << "\n";
  if (!g.ok()) return 1;

  std::set<std::string> names;
  for (const auto& rc : g.components) names.insert(rc.entry->full_name());
  for (const auto* list : {&o.only, &o.except})
    for (const auto& n : *list)
      if (!names.count(n)) {
        std::cerr << "hubot: no component '" << n << "' in " << o.file << "\n";
        return 2;
      }
  std::vector<const ResolvedComponent*> selected;
  std::set<std::string> groups;
  std::set<std::string> hosts;
  for (const auto& rc : g.components) {
    const auto& e = *rc.entry;
    hosts.insert(e.host);
    if (!o.host.empty() && e.host != o.host) continue;
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), e.full_name()) == o.only.end())
      continue;
    if (std::find(o.except.begin(), o.except.end(), e.full_name()) != o.except.end()) continue;
    groups.insert(e.process);
    if (!o.process.empty() && e.process != o.process) continue;
    selected.push_back(&rc);
  }
  if (!o.host.empty() && !hosts.count(o.host)) {
    std::string h;
    for (const auto& x : hosts) h += (h.empty() ? "" : ", ") + x;
    std::cerr << "hubot: no component is placed on host '" << o.host << "' (hosts: " << h << ")\n";
    return 2;
  }
  if (selected.empty()) {
    std::cerr << "hubot: nothing to launch\n";
    return 2;
  }
  if (o.process.empty() && groups.size() > 1) return run_children(o, groups);

  std::optional<std::chrono::nanoseconds> duration = g.graph.duration;
  if (o.duration_s) duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*o.duration_s * 1e9));
  const bool sim = g.graph.clock == ClockKind::kSimulated;
  if (sim && !duration) {
    std::cerr << o.file << ": a graph on the simulated clock needs a duration: --duration S or "
              << "'duration:' in the graph\n";
    return 2;
  }
  const std::string group = selected.front()->entry->process;
  install_stop_signals();
  const auto wall0 = std::chrono::steady_clock::now();
  try {
    Process p({g.graph.domain, g.graph.clock, g.graph.name + "/" + group, graph_topics(g), o.file, g.graph.text,
               g.graph.name});
    for (const auto* rc : selected) p.add(*rc);
    p.start();
    std::cerr << "hubot: graph '" << g.graph.name << "' process '" << group << "': "
              << selected.size() << " components running on the " << (sim ? "simulated" : "wall")
              << " clock\n";
    const auto t0 = p.now();
    p.run(duration);
    p.stop();
    const double graph_s = std::chrono::duration<double>(p.now() - t0).count();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::cout << "launch summary: graph '" << g.graph.name << "', process '" << group << "', "
              << (sim ? "simulated" : "wall") << " clock, " << graph_s << " s graph time, "
              << wall_s << " s wall time"
              << (p.stop_reason().empty() ? std::string() : "; stopped by " + p.stop_reason())
              << "\n"
              << p.summary();
    for (const auto& f : p.failures()) std::cout << "FAILED: " << f << "\n";
    return p.failed() ? 1 : 0;
  } catch (const StartError& e) {
    std::cerr << "hubot: launch stopped: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hubot: launch stopped: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace hubot::cli
