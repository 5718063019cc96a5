// hubot launch: check, select this host's part, run process groups, summarize.
#include <arpa/inet.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <set>
#include <thread>

#include "commands.hpp"
#include "hubot/runtime/catalog.hpp"
#include "hubot/runtime/dds.hpp"
#include "hubot/runtime/process.hpp"
#include "progress.hpp"

namespace hubot::cli {

std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "hubot";
  buf[n] = 0;
  return buf;
}

pid_t spawn(std::vector<std::string> argv, const std::string& log, int* ready, int* notice) {
  int pipe_fds[2] = {-1, -1}, notice_fds[2] = {-1, -1};
  if (ready && pipe2(pipe_fds, O_CLOEXEC) != 0) return -1;
  if (notice && pipe2(notice_fds, O_CLOEXEC) != 0) {
    if (ready) close(pipe_fds[0]), close(pipe_fds[1]);
    return -1;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid != 0) {
    if (ready) {
      close(pipe_fds[1]);
      if (pid < 0) close(pipe_fds[0]);
      *ready = pid < 0 ? -1 : pipe_fds[0];
    }
    if (notice) {
      close(notice_fds[0]);
      if (pid < 0)
        close(notice_fds[1]);
      else
        fcntl(notice_fds[1], F_SETFL,
              O_NONBLOCK);  // a child that does not read never stalls the launch
      *notice = pid < 0 ? -1 : notice_fds[1];
    }
    return pid;
  }
  if (ready) {
    // The child says it started by writing to this end (signal_ready), which exec keeps open.
    close(pipe_fds[0]);
    fcntl(pipe_fds[1], F_SETFD, 0);
    setenv(kReadyFdVariable, std::to_string(pipe_fds[1]).c_str(), 1);
  }
  if (notice) {
    close(notice_fds[1]);
    fcntl(notice_fds[0], F_SETFD, 0);
    setenv(kLaunchNoticeFd, std::to_string(notice_fds[0]).c_str(), 1);
  }
  // A child dies with its launch, even one killed with SIGKILL: never a graph running on,
  // adopted by init, that no one supervises.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(1);  // the launch died before the line above
  if (!log.empty()) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0 || dup2(fd, 1) < 0 || dup2(fd, 2) < 0) {
      std::perror(("hubot: " + log).c_str());
      _exit(127);
    }
  }
  std::vector<char*> cargv;
  for (auto& s : argv) cargv.push_back(s.data());
  cargv.push_back(nullptr);
  execv(cargv[0], cargv.data());
  std::perror("hubot: exec");
  _exit(127);
}

void signal_ready() {
  const char* v = std::getenv(kReadyFdVariable);
  if (!v) return;
  const int fd = std::atoi(v);
  unsetenv(kReadyFdVariable);
  if (fd <= 2) return;
  const char byte = 'R';
  // The launch may be gone: a write to a pipe without a reader is an error here, not a SIGPIPE.
  struct sigaction ignore {
  }, before{};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &before);
  (void)!write(fd, &byte, 1);
  sigaction(SIGPIPE, &before, nullptr);
  close(fd);
}

namespace {

/// Whether the child behind `fd` (spawn's ready end) said it started; closes `fd` once it is
/// known. -1 stays -1.
bool read_ready(int& fd) {
  if (fd < 0) return false;
  pollfd p{fd, POLLIN, 0};
  if (poll(&p, 1, 0) <= 0) return false;
  char byte = 0;
  const ssize_t n = read(fd, &byte, 1);
  close(fd);
  fd = -1;
  return n == 1;
}

/// "exit 3" or "killed by signal 9 (Killed)".
std::string status_text(int st) {
  if (WIFEXITED(st)) return "exit " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st))
    return "killed by signal " + std::to_string(WTERMSIG(st)) + " (" + strsignal(WTERMSIG(st)) +
           ")";
  return "status " + std::to_string(st);
}

/// The IPv4 addresses of this machine's interfaces.
std::set<std::string> local_addresses() {
  std::set<std::string> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (ifaddrs* i = list; i; i = i->ifa_next)
    if (i->ifa_addr && i->ifa_addr->sa_family == AF_INET) {
      char buf[INET_ADDRSTRLEN];
      const auto* a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
      if (inet_ntop(AF_INET, &a->sin_addr, buf, sizeof buf)) out.insert(buf);
    }
  freeifaddrs(list);
  return out;
}

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
  return out.empty() ? "none" : out;
}

/// Whether a policy of `graph` restarts one of `groups` (HOST/PROCESS).
bool restarts_any(const Graph& graph, const std::set<std::string>& groups) {
  for (const auto& g : groups) {
    const auto slash = g.find('/');
    if (graph.policy_of(g.substr(0, slash), g.substr(slash + 1)).on_exit == OnExit::kRestart)
      return true;
  }
  return false;
}

int run_children(const LaunchOptions& o, const Graph& graph, const std::set<std::string>& groups,
                 const std::string& keys, std::int64_t clock_origin_ns) {
  struct Child {
    std::string group;  // HOST/PROCESS
    std::vector<std::string> argv;
    ProcessPolicy policy;
    pid_t pid = -1;
    int ready_fd = -1;
    int notice_fd = -1;  // the launch's notices of the others (LaunchNotice)
    bool ready = false;
    int deaths = 0, restarts = 0;
    std::string last_death;  // "killed by signal 9 (Killed)"
  };
  std::vector<Child> children;
  // What the processes on this host are told of each other, and what a restarted one is told
  // of the ones down for good.
  std::map<std::string, std::string> down;  // group -> its notice
  auto tell = [](Child& to, const std::string& line) {
    if (to.pid <= 0 || to.notice_fd < 0) return;
    const std::string l = line + "\n";
    (void)!write(to.notice_fd, l.data(), l.size());  // full (a child that does not read): dropped
  };
  auto tell_others = [&](const Child& about, const std::string& line) {
    for (Child& c : children)
      if (&c != &about) tell(c, line);
  };
  auto stop_all = [&] {
    for (const Child& c : children)
      if (c.pid > 0) kill(c.pid, SIGTERM);
  };
  auto start = [&](Child& c) {
    c.ready = false;
    if (c.notice_fd >= 0) close(c.notice_fd), c.notice_fd = -1;
    c.pid = spawn(c.argv, {}, &c.ready_fd, &c.notice_fd);
    return c.pid > 0;
  };
  for (const auto& g : groups) {
    Child c;
    c.group = g;
    // One origin for every process of the graph: the one this launch chose.
    c.argv = {self_path(),
              "launch",
              o.file,
              "--process",
              g,
              "--clock-origin",
              std::to_string(clock_origin_ns)};
    if (!keys.empty()) c.argv.insert(c.argv.end(), {"--security", keys});
    for (const auto& a : o.raw_args) {
      c.argv.push_back("--arg");
      c.argv.push_back(a);
    }
    if (!o.host.empty()) c.argv.insert(c.argv.end(), {"--host", o.host});
    for (const auto& a : o.raw_host_addresses) c.argv.insert(c.argv.end(), {"--host-address", a});
    for (const auto& n : o.only) c.argv.insert(c.argv.end(), {"--only", n});
    for (const auto& n : o.except) c.argv.insert(c.argv.end(), {"--except", n});
    if (o.duration_s) c.argv.insert(c.argv.end(), {"--duration", std::to_string(*o.duration_s)});
    const auto slash = g.find('/');
    c.policy = graph.policy_of(g.substr(0, slash), g.substr(slash + 1));
    children.push_back(std::move(c));
  }
  for (Child& c : children)
    if (!start(c)) {
      std::cerr << "hubot: cannot start process group '" << c.group << "': " << std::strerror(errno)
                << "\n";
      stop_all();
      return 1;
    }
  install_stop_signals();
  signal(SIGPIPE, SIG_IGN);  // a notice to a child that just died: an error, not the launch's end
  int worst = 0;
  bool stopping = false;
  auto alive = [&] {
    for (const Child& c : children)
      if (c.pid > 0) return true;
    return false;
  };
  while (alive()) {
    if (stop_signal().load() && !stopping) {
      stop_all();
      stopping = true;
    }
    for (Child& c : children)
      if (!c.ready && read_ready(c.ready_fd)) {
        c.ready = true;
        if (c.restarts > 0) {
          const std::string back = "back " + c.group + " " + c.group + " runs again (restart " +
                                   std::to_string(c.restarts) + " of " +
                                   std::to_string(c.policy.max_restarts) +
                                   ", after it died: " + c.last_death + ")";
          tell_others(c, back);
          tell(c, back);
        }
        for (const auto& [group, line] : down) tell(c, line);
      }
    Child* ended = nullptr;
    int st = 0;
    for (Child& c : children)
      if (c.pid > 0 && waitpid(c.pid, &st, WNOHANG) == c.pid) {
        ended = &c;
        break;
      }
    if (!ended) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    Child& c = *ended;
    c.pid = -1;
    if (!c.ready) c.ready = read_ready(c.ready_fd);
    if (c.ready_fd >= 0) close(c.ready_fd), c.ready_fd = -1;
    const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (stopping) {
      worst = std::max(worst, code == 128 + SIGTERM ? 0 : code);
      continue;
    }
    if (!c.ready) {
      // It never started: the graph is not what was asked for.
      std::cerr << "hubot: process '" << c.group << "' ended before it started (" << status_text(st)
                << "): launch stopped\n";
      worst = std::max(worst, std::max(code, 1));
      stop_all();
      stopping = true;
      continue;
    }
    if (code == 0) {
      // It ended by itself: the trial is over, the replay ended. All or nothing.
      stop_all();
      stopping = true;
      continue;
    }
    ++c.deaths;
    c.last_death = status_text(st);
    worst = std::max(worst, code);
    if (c.policy.on_exit == OnExit::kStopGraph) {
      std::cerr << "hubot: ALARM: process '" << c.group << "' died (" << status_text(st)
                << "); on_exit: stop_graph stops the graph\n";
      stop_all();
      stopping = true;
    } else if (c.policy.on_exit == OnExit::kRestart && c.restarts < c.policy.max_restarts) {
      ++c.restarts;
      std::cerr << "hubot: ALARM: process '" << c.group << "' died (" << status_text(st)
                << "); restarting it (restart " << c.restarts << " of " << c.policy.max_restarts
                << "); the rest of the graph runs on\n";
      tell_others(c, "died " + c.group + " " + c.group + " died (" + status_text(st) +
                         "): restarting it (restart " + std::to_string(c.restarts) + " of " +
                         std::to_string(c.policy.max_restarts) + ")");
      if (!start(c))
        std::cerr << "hubot: ALARM: process '" << c.group
                  << "' cannot be restarted: " << std::strerror(errno) << "\n";
    } else {
      std::cerr << "hubot: ALARM: process '" << c.group << "' died (" << status_text(st) << ")"
                << (c.policy.on_exit == OnExit::kRestart
                        ? " after " + std::to_string(c.restarts) + " restarts"
                        : std::string())
                << "; the rest of the graph runs on without it\n";
      down[c.group] = "down " + c.group + " " + c.group + " died (" + status_text(st) + ")" +
                      (c.policy.on_exit == OnExit::kRestart
                           ? " after " + std::to_string(c.restarts) + " restarts"
                           : std::string()) +
                      ": not restarted, the rest runs on without it";
      tell_others(c, down[c.group]);
    }
  }
  for (const Child& c : children)
    if (c.deaths > 0)
      std::cout << "launch processes: '" << c.group << "' died " << c.deaths
                << " time(s), restarted " << c.restarts
                << " (on_exit: " << on_exit_name(c.policy.on_exit) << ")\n";
  return worst;
}

}  // namespace

int discovery_server(const DiscoveryServerOptions& o) {
  if (!local_addresses().count(o.address)) {
    std::cerr << "hubot: discovery server: this machine has no address " << o.address
              << " (its addresses: " << join(local_addresses()) << ")\n";
    return 2;
  }
  NetworkOptions n;
  n.serve = true;
  n.discovery_server = NetworkOptions::Server{o.address, o.port, o.id};
  SecurityOptions security;
  if (!o.security.empty()) {
    if (!verify_security(o.security, "discovery", o.domain)) return 2;
    security = security_options(o.security, "discovery");
  }
  install_stop_signals();
  try {
    DdsSession server(o.domain, "hubot discovery server " + std::to_string(o.id), false, n,
                      security);
    std::cerr << "hubot: discovery server " << o.id << " listening on " << o.address << ":"
              << o.port << " (domain " << o.domain << ")\n";
    signal_ready();
    while (!stop_signal().load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } catch (const std::exception& e) {
    std::cerr << "hubot: discovery server on " << o.address << ":" << o.port << ": " << e.what()
              << "\n";
    return 1;
  }
  return 0;
}

namespace {

/// Runs this launch's one process group here.
int run_here(const LaunchOptions& o, const CheckedGraph& g,
             const std::vector<const ResolvedComponent*>& selected, const NetworkOptions& network,
             const std::string& keys, std::int64_t clock_origin_ns) {
  std::optional<std::chrono::nanoseconds> duration = g.graph.duration;
  if (o.duration_s)
    duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*o.duration_s * 1e9));
  const bool sim = g.graph.clock == ClockKind::kSimulated;
  const std::string group = selected.front()->entry->process;
  install_stop_signals();
  const auto wall0 = std::chrono::steady_clock::now();
  try {
    ProcessOptions po{g.graph.domain,  g.graph.clock, g.graph.name + "/" + group,
                      graph_topics(g), o.file,        g.graph.text,
                      g.graph.name};
    po.network = network;
    po.parameters = graph_parameters(g);
    std::set<std::string> processes;
    for (const auto& rc : g.components) processes.insert(rc.entry->host + "/" + rc.entry->process);
    po.graph_processes = static_cast<int>(processes.size());
    po.clock_origin_ns = clock_origin_ns;
    if (!keys.empty())
      po.security = security_options(keys, identity_of(selected.front()->entry->host, group));
    Process p(po);
    for (const auto* rc : selected) p.add(*rc);
    p.start();
    signal_ready();  // to the launch that started this process, if one did (before it says so
                     // below)
    const std::string& host = selected.front()->entry->host;
    const std::string where = g.graph.hosts.empty() ? std::string() : " on host '" + host + "'";
    std::cerr << "hubot: graph '" << g.graph.name << "' process '" << group << "'" << where << ": "
              << selected.size() << " components running on the " << (sim ? "simulated" : "wall")
              << " clock\n";
    const auto t0 = p.now();
    // On the simulated clock a launch runs faster than real time: its progress in graph time.
    struct Watcher {
      std::atomic<bool> running{true};
      std::thread thread;
      void stop() {
        running = false;
        if (thread.joinable()) thread.join();
      }
      ~Watcher() { stop(); }
    } watcher;
    if (sim && duration && o.process.empty()) {
      watcher.thread =
          std::thread([&p, &watcher, t0, total = std::chrono::duration<double>(*duration).count()] {
            Progress progress("hubot launch", "s of graph time",
                              static_cast<std::size_t>(std::ceil(total)));
            const auto graph_s = [&] {
              return static_cast<std::size_t>(std::chrono::duration<double>(p.now() - t0).count() +
                                              1e-6);
            };
            while (watcher.running.load()) {
              progress.update(graph_s());
              std::this_thread::sleep_for(std::chrono::milliseconds(200));
            }
            progress.update(graph_s());  // where it ended
            progress.finish();
          });
    }
    p.run(duration);
    watcher.stop();
    p.stop();
    const double graph_s = std::chrono::duration<double>(p.now() - t0).count();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::cout << "launch summary: graph '" << g.graph.name << "', process '" << group << "'"
              << where << ", " << (sim ? "simulated" : "wall") << " clock, " << graph_s
              << " s graph time, " << wall_s << " s wall time"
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

}  // namespace

int launch_show_args(const std::string& file, const GraphArgs& args) {
  const CheckedGraph g = check_graph_file(file, args, Catalog::load());
  if (g.graph.name.empty()) {  // not a graph file at all
    for (const auto& p : g.problems) std::cerr << p.str() << "\n";
    return 2;
  }
  if (g.graph.args.empty()) {
    std::cout << "Graph '" << g.graph.name << "' takes no arguments.\n";
    return 0;
  }
  std::cout << "Arguments of graph '" << g.graph.name << "' (give them as '--arg NAME=VALUE'):\n";
  const auto top = std::filesystem::weakly_canonical(file);
  for (const auto& a : g.graph.args) {
    std::cout << "\n    '" << a.name << "':\n";
    if (!a.description.empty()) std::cout << "        " << a.description << "\n";
    std::cout << "        (default: '" << a.default_value << "'";
    if (std::filesystem::weakly_canonical(a.file) != top)
      std::cout << ", from " << std::filesystem::path(a.file).filename().string();
    std::cout << ")\n";
  }
  return 0;
}

std::optional<std::int64_t> parse_clock_origin(const std::string& text, std::string* why) {
  constexpr std::int64_t kSecond = 1'000'000'000;
  constexpr std::int64_t kLast = 4'294'967'295;  // a stamp's seconds are a uint32 (until 2106)
  std::int64_t ns = -1;
  if (text == "now") {
    const auto wall = std::chrono::system_clock::now().time_since_epoch();
    ns = std::chrono::duration_cast<std::chrono::seconds>(wall).count() * kSecond;
  } else if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) {
    if (text.size() <= 19) ns = std::stoll(text);
  } else {
    std::tm tm{};
    int used = 0;
    double seconds = 0;
    if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                    &tm.tm_hour, &tm.tm_min, &seconds, &used) == 6 &&
        text.substr(static_cast<std::size_t>(used)) == "Z" && seconds >= 0 && seconds < 60 &&
        tm.tm_mon >= 1 && tm.tm_mon <= 12 && tm.tm_mday >= 1 && tm.tm_mday <= 31 &&
        tm.tm_hour < 24 && tm.tm_min < 60 && tm.tm_year >= 1970) {
      tm.tm_year -= 1900;
      tm.tm_mon -= 1;
      tm.tm_sec = static_cast<int>(seconds);
      const std::time_t t = timegm(&tm);
      ns = static_cast<std::int64_t>(t) * kSecond + std::llround((seconds - tm.tm_sec) * 1e9);
    }
  }
  if (ns < 0 || ns > kLast * kSecond) {
    if (why)
      *why = "--clock-origin '" + text +
             "' is not 'now', nanoseconds since 1970 or a UTC date such as 2026-12-20T09:30:00Z"
             " (up to 2106-02-07T06:28:15Z)";
    return std::nullopt;
  }
  return ns;
}

int launch(const LaunchOptions& o) {
  if (o.show_args) return launch_show_args(o.file, o.args);
  std::string origin_problem;
  const auto origin = parse_clock_origin(o.clock_origin, &origin_problem);
  if (!origin) {
    std::cerr << "hubot launch: " << origin_problem << "\n";
    return 2;
  }
  const std::int64_t clock_origin = *origin;
  const Catalog catalog = Catalog::load();
  CheckedGraph g = check_graph_file(o.file, o.args, catalog);
  for (const auto& p : g.problems) std::cerr << p.str() << "\n";
  if (!g.ok()) return 1;
  if (const auto problems = set_host_addresses(g, o.host_addresses); !problems.empty()) {
    for (const auto& p : problems) std::cerr << p.str() << "\n";
    return 2;
  }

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
    // A process per host and group: each is one identity of a secured graph.
    const std::string group = e.host + "/" + e.process;
    groups.insert(group);
    if (!o.process.empty() && group != o.process) continue;
    selected.push_back(&rc);
  }
  for (const auto& h : g.graph.hosts) hosts.insert(h.name);
  if (!o.host.empty() && !hosts.count(o.host)) {
    std::cerr << "hubot: no component is placed on host '" << o.host << "' (hosts: " << join(hosts)
              << ")\n";
    return 2;
  }
  const bool sim = g.graph.clock == ClockKind::kSimulated;
  if (sim && !g.graph.duration && !o.duration_s) {
    std::cerr << o.file << ": a graph on the simulated clock needs a duration: --duration S or "
              << "'duration:' in the graph\n";
    return 2;
  }

  // The network: this host's address, and the graph's discovery server if it names one.
  NetworkOptions network;
  bool run_server = false;
  if (!o.host.empty() && !sim) {
    network.address = host_address(g.graph, o.host);
    if (!network.address.empty() && !local_addresses().count(network.address)) {
      std::cerr << "hubot: host '" << o.host << "' is at " << network.address << " in " << o.file
                << ", but this machine has no such address (its addresses: "
                << join(local_addresses()) << "): give --host-address " << o.host << "=ADDR\n";
      return 2;
    }
  }
  if (const auto& d = g.graph.discovery; !d.server_host.empty() && !sim) {
    // The whole graph on this machine (no --host): a server of its own on the loopback.
    const bool here = o.host.empty() && !d.external;
    network.discovery_server = NetworkOptions::Server{
        here ? "127.0.0.1" : host_address(g.graph, d.server_host), d.port, d.id};
    run_server = !d.external && o.process.empty() && (here || o.host == d.server_host);
  }
  if (selected.empty() && !run_server) {
    std::cerr << "hubot: nothing to launch\n";
    return 2;
  }

  // DDS Security: every identity this launch will use is checked before anything starts;
  // never an unsecured participant in its place.
  const std::string keys = o.security.empty() ? g.graph.security.keys : o.security;
  if (!keys.empty()) {
    if (sim) {
      std::cerr << o.file
                << ": a graph on the simulated clock is one closed process that no other "
                   "participant reaches; "
                << "DDS Security is for graphs on the wall clock\n";
      return 2;
    }
    if (network.discovery_server)
      if (const auto why = secure_discovery_server_unsupported(); !why.empty()) {
        std::cerr << o.file << ": " << why << "; this graph's discovery server is host '"
                  << g.graph.discovery.server_host << "'\n";
        return 2;
      }
    std::set<std::string> identities;
    for (const auto* rc : selected)
      identities.insert(identity_of(rc->entry->host, rc->entry->process));
    if (run_server) identities.insert("discovery");
    for (const auto& id : identities)
      if (!verify_security(keys, id, g.graph.domain)) {
        std::cerr << "hubot: launch stopped before anything started; 'hubot security check "
                  << o.file << " " << keys << "' checks the whole folder\n";
        return 2;
      }
  }

  pid_t server = -1;
  if (run_server) {
    const auto& s = *network.discovery_server;
    std::vector<std::string> argv = {self_path(),
                                     "discovery",
                                     "server",
                                     "--address",
                                     s.address,
                                     "--port",
                                     std::to_string(s.port),
                                     "--id",
                                     std::to_string(s.id),
                                     "--domain",
                                     std::to_string(g.graph.domain)};
    if (!keys.empty()) argv.insert(argv.end(), {"--security", keys});
    int ready_fd = -1;
    server = spawn(argv, {}, &ready_fd);
    if (server < 0) {
      std::cerr << "hubot: cannot start the discovery server: " << std::strerror(errno) << "\n";
      return 1;
    }
    // Nothing starts before the server listens: a graph whose participants cannot discover one
    // another does not run, and the launch says why.
    const auto t0 = std::chrono::steady_clock::now();
    bool up = false;
    int st = 0;
    bool ended = false;
    while (!up && !(ended = waitpid(server, &st, WNOHANG) == server) &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
      up = read_ready(ready_fd);
      if (!up) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (!up && ended) up = read_ready(ready_fd);  // it said so, then ended
    if (ready_fd >= 0) close(ready_fd);
    if (!up || ended) {
      if (!ended) {
        kill(server, SIGTERM);
        waitpid(server, &st, 0);
      }
      std::cerr << "hubot: the discovery server on host '" << g.graph.discovery.server_host << "' ("
                << s.address << ":" << s.port << ") did not start ("
                << (ended ? status_text(st) : std::string("not listening after 20 s"))
                << "): launch stopped before any component; its message is above\n";
      return 1;
    }
  }
  int status = 0;
  if (selected.empty()) {  // a host with only the discovery server
    install_stop_signals();
    std::optional<std::chrono::nanoseconds> duration;
    if (o.duration_s)
      duration = std::chrono::nanoseconds(static_cast<std::int64_t>(*o.duration_s * 1e9));
    const auto t0 = std::chrono::steady_clock::now();
    while (!stop_signal().load() &&
           (!duration || std::chrono::steady_clock::now() - t0 < *duration) &&
           waitpid(server, nullptr, WNOHANG) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } else if (o.process.empty() && (groups.size() > 1 || (!sim && restarts_any(g.graph, groups)))) {
    // Supervised: more than one process, or one that is restarted when it dies.
    status = run_children(o, g.graph, groups, keys, clock_origin);
  } else {
    status = run_here(o, g, selected, network, keys, clock_origin);
  }
  if (server > 0) {
    kill(server, SIGTERM);
    int st = 0;
    if (waitpid(server, &st, 0) == server && !(WIFEXITED(st) && WEXITSTATUS(st) == 0) &&
        !(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM)) {
      std::cerr << "hubot: the discovery server ended with status "
                << (WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st)) << "\n";
      status = std::max(status, 1);
    }
  }
  return status;
}

}  // namespace hubot::cli
