// Running the hubot application from a test, as a user runs it.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

const std::string kHubot = HUBOT_BIN;

/// A fresh file name in this test run's own temporary folder.
inline std::string temp_path(const std::string& suffix) {
  static const std::string dir = [] {
    char tmpl[] = "/tmp/hubot_cli_test.XXXXXX";
    return std::string(mkdtemp(tmpl));
  }();
  static int n = 0;
  return dir + "/" + std::to_string(++n) + suffix;
}

struct Result {
  int status;
  std::string out;
};

/// `hubot ARGS`, its exit status and everything it printed (stdout and stderr).
inline Result run(const std::string& args) {
  const std::string cmd = "timeout 120 " + kHubot + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

}  // namespace
