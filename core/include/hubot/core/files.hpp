// Outputs that never destroy a file: an output that is one of the command's inputs is refused,
// an existing output is refused unless the user says --overwrite, and an output is written
// under a temporary name beside it and renamed into place only once it is complete, so a
// failure never leaves half a file where a good one was.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hubot::files {

/// Why `output` may not be written (empty if it may): it is one of `inputs` (the same file,
/// however named), or it exists and `overwrite` is false. `flag` is how the user says overwrite.
inline std::string refuse_output(const std::string& output, const std::vector<std::string>& inputs,
                                 bool overwrite, const std::string& flag = "--overwrite") {
  struct stat out {};
  if (::stat(output.c_str(), &out) != 0)
    return {};  // does not exist (or cannot be seen): nothing to destroy
  for (const auto& in : inputs) {
    struct stat s {};
    if (::stat(in.c_str(), &s) == 0 && s.st_dev == out.st_dev && s.st_ino == out.st_ino)
      return output + ": is also an input (" + in + "); write the output elsewhere";
  }
  if (S_ISDIR(out.st_mode)) return output + ": is a folder";
  if (!S_ISREG(out.st_mode)) return {};  // a device (/dev/null): nothing there to destroy
  if (!overwrite) return output + ": exists; give " + flag + " to replace it";
  return {};
}

/// Whether `path` is a regular file that exists (a replacement of it is written beside it).
inline bool regular_file(const std::string& path) {
  struct stat s {};
  return ::stat(path.c_str(), &s) == 0 && S_ISREG(s.st_mode);
}

/// Where to write `path`: beside it under a temporary name unless it is a device (or a
/// pipe), which is written directly.
inline std::string writing_path(const std::string& path);

/// A name beside `path` that no one else uses: "path.tmp-PID-N".
inline std::string temporary_beside(const std::string& path) {
  static std::atomic<unsigned> n{0};
  return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(n.fetch_add(1));
}

inline std::string writing_path(const std::string& path) {
  struct stat s {};
  if (::stat(path.c_str(), &s) == 0 && !S_ISREG(s.st_mode) && !S_ISDIR(s.st_mode)) return path;
  return temporary_beside(path);
}

/// Moves a finished temporary file into place; false (and `why`) if it cannot.
inline bool put_in_place(const std::string& temporary, const std::string& path,
                         std::string* why = nullptr) {
  if (std::rename(temporary.c_str(), path.c_str()) == 0) return true;
  if (why) *why = "cannot move " + temporary + " to " + path + ": " + std::strerror(errno);
  std::remove(temporary.c_str());
  return false;
}

/// An output text file written under a temporary name; commit() puts it in place. Destroyed
/// without commit(), it leaves nothing behind (and whatever was at `path` untouched).
class AtomicFile {
 public:
  explicit AtomicFile(std::string path)
      : path_(std::move(path)), temporary_(writing_path(path_)), out_(temporary_) {}
  ~AtomicFile() {
    if (!committed_) {
      out_.close();
      if (temporary_ != path_) std::remove(temporary_.c_str());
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
    return temporary_ == path_ || put_in_place(temporary_, path_, why);
  }

 private:
  std::string path_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace hubot::files

namespace hubot::files {

/// Limits on what Hubot reads: a graph, a landmarks file or a trial report is small text; a
/// model a few MB; a demonstration a few tens of MB (50 Hz, 29 columns, an hour is ~60 MB).
inline constexpr std::size_t kMaxYamlBytes = 4u << 20;
inline constexpr std::size_t kMaxModelBytes = 64u << 20;
inline constexpr std::size_t kMaxCsvBytes = 512u << 20;

/// Why `path` cannot be read as an input of at most `max_bytes` (empty if it can): it is not
/// there, not a regular file (a device such as /dev/zero, a pipe, a folder), or too large.
inline std::string refuse_input(const std::string& path, std::size_t max_bytes) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return path + ": cannot read: " + std::strerror(errno);
  if (S_ISDIR(s.st_mode)) return path + ": is a folder, not a file";
  if (!S_ISREG(s.st_mode)) return path + ": is not a regular file (a device, a pipe or a socket)";
  if (static_cast<std::uint64_t>(s.st_size) > max_bytes)
    return path + ": is " + std::to_string(s.st_size) + " bytes; at most " +
           std::to_string(max_bytes) + " are read";
  return {};
}

/// The whole text of an input checked by refuse_input; throws std::runtime_error with its reason.
inline std::string read_text(const std::string& path, std::size_t max_bytes) {
  if (const std::string why = refuse_input(path, max_bytes); !why.empty())
    throw std::runtime_error(why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read: " + std::strerror(errno));
  // In chunks, as much as the file holds: a buffer of max_bytes would be zeroed for nothing.
  std::string text;
  char chunk[65536];
  while (text.size() <= max_bytes && in.read(chunk, sizeof chunk).gcount() > 0)
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
  if (text.size() > max_bytes)
    throw std::runtime_error(path + ": grew beyond " + std::to_string(max_bytes) +
                             " bytes while read");
  return text;
}

}  // namespace hubot::files
