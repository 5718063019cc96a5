// Running the hubot application from a test, as a user runs it.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>

#include "hubot/core/testing/scratch.hpp"

namespace {

const std::string kHubot = HUBOT_BIN;

/// This test run's own temporary folder (hubot/core/testing/scratch.hpp: made once by mkdtemp,
/// removed at exit).
inline const std::string& scratch_dir() {
  static const std::string dir = hubot::testing::scratch_dir().string();
  return dir;
}

/// A fresh file name in this test run's own temporary folder.
inline std::string temp_path(const std::string& suffix) {
  static int n = 0;
  return scratch_dir() + "/" + std::to_string(++n) + suffix;
}

/// Removes `path`, which must lie inside this run's temporary folder (a test never removes
/// anything else); a refusal or a failed removal throws, so the test fails.
inline void remove_scratch(const std::string& path) {
  const std::string root = scratch_dir() + "/";
  if (path.compare(0, root.size(), root) != 0 || path.find("/..") != std::string::npos)
    throw std::logic_error("remove_scratch: " + path + " is not inside " + root);
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
  if (ec) throw std::runtime_error("remove_scratch: " + path + ": " + ec.message());
}

struct Result {
  int status;
  std::string out;
};

/// A shell command's exit status and what it wrote to stdout (add "2>&1" for stderr too).
inline Result shell(const std::string& cmd) {
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

/// `hubot ARGS`, its exit status and everything it printed (stdout and stderr); `prefix` runs
/// it through another command (`ip netns exec NS`).
inline Result run(const std::string& args, const std::string& prefix = "") {
  return shell("timeout 120 " + prefix + (prefix.empty() ? "" : " ") + kHubot + " " + args +
               " 2>&1");
}

/// `hubot ARGS` running in the background, its output in a file; stopped with SIGINT.
class Background {
 public:
  /// `prefix` runs it through another command (`ip netns exec NS`).
  explicit Background(const std::string& args, const std::string& prefix = "")
      : file_(temp_path(".log")) {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      const std::string cmd = "exec " + prefix + (prefix.empty() ? "" : " ") + kHubot + " " + args +
                              " > " + file_ + " 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
      _exit(127);
    }
  }
  ~Background() { stop(); }
  int stop() {
    if (pid_ > 0) {
      kill(pid_, SIGINT);
      int st = 0;
      waitpid(pid_, &st, 0);
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      pid_ = -1;
    }
    return status_;
  }
  /// As a crash or `kill -9` would: no chance to clean up.
  void kill_hard() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  int wait() {
    if (pid_ > 0) {
      int st = 0;
      waitpid(pid_, &st, 0);
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
      pid_ = -1;
    }
    return status_;
  }
  pid_t pid() const { return pid_; }
  std::string output() const {
    std::ifstream in(file_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string file_;
  pid_t pid_ = -1;
  int status_ = -1;
};

/// The pid of the child of `parent` that runs process group `group` (HOST/PROCESS) of a launch;
/// -1: none.
inline pid_t child_running(pid_t parent, const std::string& group) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    std::ifstream cmd(e.path() / "cmdline");
    const std::string args((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    if (args.find(std::string("--process") + '\0' + group + '\0') != std::string::npos)
      return std::stoi(name);
  }
  return -1;
}

}  // namespace
