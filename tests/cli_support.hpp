// What the command line's tests share beside running hubot (cli_run.hpp): the test graphs, a
// fresh domain, files written and read.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "hubot/runtime/testing/harness.hpp"

namespace {

const std::string kGraphs = HUBOT_TEST_GRAPHS;

/// Writes `text` to `dir/name` and returns the path.
inline std::string write_text(const std::string& dir, const std::string& name,
                              const std::string& text) {
  std::ofstream(dir + "/" + name) << text;
  return dir + "/" + name;
}

/// A file's whole text.
inline std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh domain of this test program, as the --domain and graph text want it.
inline std::string domain() { return std::to_string(hubot::testing::isolated_domain()); }

}  // namespace
