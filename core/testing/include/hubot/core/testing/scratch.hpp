// A test program's own scratch folder: made by mkdtemp under the system's temporary folder on
// first use, and removed with everything in it when the program ends (by the process that made
// it, not by a forked child). Every file a test writes, overwrites or deletes lives in it, so a
// test can only ever delete what it made.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace hubot::testing {

class ScratchFolder {
 public:
  ScratchFolder() : owner_(::getpid()) {
    std::string t = (std::filesystem::temp_directory_path() / "hubot_test.XXXXXX").string();
    if (!::mkdtemp(t.data())) throw std::runtime_error("cannot make a scratch folder " + t);
    path_ = t;
  }
  /// Removes what mkdtemp made, and only that; a removal that fails ends the program with
  /// status 1, so the test run fails instead of leaving the folder behind unsaid.
  ~ScratchFolder() {
    if (::getpid() != owner_ || path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    if (ec) {
      std::fprintf(stderr, "scratch folder %s: cannot remove it: %s\n", path_.c_str(),
                   ec.message().c_str());
      std::_Exit(1);
    }
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  pid_t owner_;
  std::filesystem::path path_;
};

/// This test program's scratch folder.
inline const std::filesystem::path& scratch_dir() {
  static const ScratchFolder folder;
  return folder.path();
}

/// The path `name` inside it.
inline std::string scratch_path(const std::string& name) { return (scratch_dir() / name).string(); }

}  // namespace hubot::testing
