// Outputs that never destroy a file: an output that is one of the command's inputs is refused,
// an existing output is refused unless the user says --overwrite, and an output is written
// under a temporary name beside it and renamed into place only once it is complete, so a
// failure never leaves half a file where a good one was.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace hubot::files {

/// Why `output` may not be written (empty if it may): it is one of `inputs` (the same file,
/// however named), or it exists and `overwrite` is false. `flag` is how the user says overwrite.
inline std::string refuse_output(const std::string& output, const std::vector<std::string>& inputs, bool overwrite,
                                 const std::string& flag = "--overwrite") {
  struct stat out {};
  if (::stat(output.c_str(), &out) != 0) return {};  // does not exist (or cannot be seen): nothing to destroy
  for (const auto& in : inputs) {
    struct stat s {};
    if (::stat(in.c_str(), &s) == 0 && s.st_dev == out.st_dev && s.st_ino == out.st_ino)
      return output + ": is also an input (" + in + "); write the output elsewhere";
  }
  if (S_ISDIR(out.st_mode)) return output + ": is a folder";
  if (!overwrite) return output + ": exists; give " + flag + " to replace it";
  return {};
}

/// A name beside `path` that no one else uses: "path.tmp-PID-N".
inline std::string temporary_beside(const std::string& path) {
  static std::atomic<unsigned> n{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(n.fetch_add(1));
}

/// Moves a finished temporary file into place; false (and `why`) if it cannot.
inline bool put_in_place(const std::string& temporary, const std::string& path, std::string* why = nullptr) {
  if (std::rename(temporary.c_str(), path.c_str()) == 0) return true;
  if (why) *why = "cannot move " + temporary + " to " + path + ": " + std::strerror(errno);
  std::remove(temporary.c_str());
  return false;
}

/// An output text file written under a temporary name; commit() puts it in place. Destroyed
/// without commit(), it leaves nothing behind (and whatever was at `path` untouched).
class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)), temporary_(temporary_beside(path_)), out_(temporary_) {}
  ~AtomicFile() {
    if (!committed_) {
      out_.close();
      std::remove(temporary_.c_str());
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  bool is_open() const { return out_.is_open(); }
  /// Flushes, closes and renames; false (and `why`) if anything failed (the temporary is removed).
  bool commit(std::string* why = nullptr) {
    out_.flush();
    const bool ok = static_cast<bool>(out_);
    out_.close();
    if (!ok) {
      if (why) *why = "cannot write " + path_;
      std::remove(temporary_.c_str());
      committed_ = true;
      return false;
    }
    committed_ = true;
    return put_in_place(temporary_, path_, why);
  }

 private:
  std::string path_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace hubot::files
