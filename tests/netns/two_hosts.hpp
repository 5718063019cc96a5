// Two machines for a test, on one: two network namespaces joined by a link of the test's own
// (hubot_test_link between two TAP devices, with delay, loss and cuts), each with an address
// only inside it. Everything is removed when the object goes, also when the test fails; names
// carry the test process's id, so tests in parallel never meet, and leftovers of a killed run
// are removed first.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace hubot::testing {

struct LinkStats {
  unsigned long long frames[2] = {0, 0}, bytes[2] = {0, 0},
                     dropped[2] = {0, 0};  ///< [0]: a → b, [1]: b → a
};

class TwoHosts {
 public:
  /// Why namespaces cannot be made here (not root, no `ip`, no TAP device); empty if they can.
  static std::string unavailable() {
    if (geteuid() != 0) return "network namespaces need root (CI runs as root)";
    if (std::system("command -v ip >/dev/null 2>&1") != 0)
      return "no 'ip' command (Debian package iproute2)";
    if (!std::filesystem::exists("/dev/net/tun"))
      return "no /dev/net/tun (TAP devices for the link)";
    const std::string probe = "hubot_probe_" + std::to_string(getpid());
    if (std::system(("ip netns add " + probe + " >/dev/null 2>&1").c_str()) != 0)
      return "'ip netns add' fails here (a container without CAP_SYS_ADMIN?)";
    std::system(("ip netns del " + probe + " >/dev/null 2>&1").c_str());
    return "";
  }

  TwoHosts() : tag_(std::to_string(getpid())) {
    remove_leftovers();
    // 10.X.Y.0/24 from the process id: the test's own addresses, inside its namespaces only.
    const int x = 100 + (getpid() / 250) % 150, y = getpid() % 250;
    subnet_ = "10." + std::to_string(x) + "." + std::to_string(y);
    try {
      for (int h = 0; h < 2; ++h) must("ip netns add " + ns(h));
      start_link();
      for (int h = 0; h < 2; ++h) {
        must("ip link set " + tap(h) + " netns " + ns(h));
        must("ip -n " + ns(h) + " addr add " + address(h) + "/24 dev " + tap(h));
        must("ip -n " + ns(h) + " link set " + tap(h) + " up");
        must("ip -n " + ns(h) + " link set lo up");
      }
    } catch (...) {
      remove();
      throw;
    }
  }
  ~TwoHosts() { remove(); }

  void remove() {
    if (link_in_) std::fclose(link_in_);  // end of stdin ends the link and its devices
    if (link_out_) std::fclose(link_out_);
    if (link_pid_ > 0) {
      kill(link_pid_, SIGTERM);
      waitpid(link_pid_, nullptr, 0);
    }
    link_in_ = link_out_ = nullptr;
    link_pid_ = -1;
    for (int h = 0; h < 2; ++h) std::system(("ip netns del " + ns(h) + " >/dev/null 2>&1").c_str());
  }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  std::string ns(int host) const { return "hubot_" + tag_ + (host == 0 ? "_a" : "_b"); }
  std::string address(int host) const { return subnet_ + (host == 0 ? ".1" : ".2"); }
  /// The link's process (to pin it to a CPU in a benchmark, as a real link takes none).
  pid_t link_pid() const { return link_pid_; }
  /// The prefix that runs a command on a host.
  std::string on(int host) const { return "ip netns exec " + ns(host); }

  /// A command to the link: "delay 50", "loss 5", "cut", "restore".
  void link(const std::string& command) {
    std::fprintf(link_in_, "%s\n", command.c_str());
    std::fflush(link_in_);
    char line[256];
    if (!std::fgets(line, sizeof line, link_out_) || std::string(line) != "ok\n")
      throw std::runtime_error("the test link refused '" + command + "': " + line);
  }
  LinkStats stats() {
    std::fprintf(link_in_, "stats\n");
    std::fflush(link_in_);
    LinkStats s;
    if (std::fscanf(link_out_, " a>b %llu %llu %llu b>a %llu %llu %llu", &s.frames[0], &s.bytes[0],
                    &s.dropped[0], &s.frames[1], &s.bytes[1], &s.dropped[1]) != 6)
      throw std::runtime_error("the test link's statistics do not read");
    return s;
  }

 private:
  std::string tap(int host) const { return "hbt" + tag_ + (host == 0 ? "a" : "b"); }

  static void must(const std::string& cmd) {
    if (std::system((cmd + " 2>&1").c_str()) != 0) throw std::runtime_error("failed: " + cmd);
  }

  /// Namespaces of this name, and those of test processes that are gone (killed before they
  /// could remove theirs).
  void remove_leftovers() {
    for (int h = 0; h < 2; ++h) std::system(("ip netns del " + ns(h) + " >/dev/null 2>&1").c_str());
    FILE* p = popen("ip netns list 2>/dev/null", "r");
    if (!p) return;
    char line[256];
    while (std::fgets(line, sizeof line, p)) {
      int pid = 0;
      char side = 0;
      if (std::sscanf(line, "hubot_%d_%c", &pid, &side) == 2 && pid > 0 && kill(pid, 0) != 0 &&
          errno == ESRCH)
        std::system(("ip netns del hubot_" + std::to_string(pid) + "_" + side + " >/dev/null 2>&1")
                        .c_str());
    }
    pclose(p);
  }

  void start_link() {
    int in[2], out[2];
    if (pipe(in) != 0 || pipe(out) != 0) throw std::runtime_error("pipe");
    link_pid_ = fork();
    if (link_pid_ == 0) {
      dup2(in[0], 0);
      dup2(out[1], 1);
      close(in[1]);
      close(out[0]);
      execl(HUBOT_TEST_LINK, HUBOT_TEST_LINK, tap(0).c_str(), tap(1).c_str(), nullptr);
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    link_in_ = fdopen(in[1], "w");
    link_out_ = fdopen(out[0], "r");
    char line[64];
    if (!std::fgets(line, sizeof line, link_out_) || std::string(line) != "ready\n")
      throw std::runtime_error("the test link did not start (" HUBOT_TEST_LINK ")");
  }

  std::string tag_, subnet_;
  pid_t link_pid_ = -1;
  FILE* link_in_ = nullptr;
  FILE* link_out_ = nullptr;
};

}  // namespace hubot::testing
