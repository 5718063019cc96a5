// Progress of long work, on stderr: a bar redrawn in place on a terminal; in a log or a pipe,
// a plain line at each tenth of the way (never a carriage return).
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace hubot::cli {

class Progress {
 public:
  /// `what` begins each line ("hubot bag export"), `unit` names what is counted ("messages").
  Progress(std::string what, std::string unit, std::size_t total)
      : what_(std::move(what)),
        unit_(std::move(unit)),
        total_(total),
        tty_(isatty(2) == 1),
        start_(std::chrono::steady_clock::now()) {}

  bool on_terminal() const { return tty_; }
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  /// `done` of the total; `note` follows the count (", 2 failed").
  void update(std::size_t done, const std::string& note = {}) {
    if (total_ == 0) return;
    if (done > total_) done = total_;
    if (tty_) {
      const std::size_t width = 30, filled = width * done / total_;
      const double t = elapsed_s();
      const double left =
          done ? t / static_cast<double>(done) * static_cast<double>(total_ - done) : 0;
      std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %s%s, %.0f s, about %.0f s left ", what_.c_str(),
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), done,
                   total_, unit_.c_str(), note.c_str(), t, left);
      drawn_ = done != total_;
      if (done == total_) std::fprintf(stderr, "\n");
    } else {
      const std::size_t tenth = 10 * done / total_;
      if (tenth == tenth_ && done != total_) return;
      if (done == total_ && printed_all_) return;
      tenth_ = tenth;
      printed_all_ = done == total_;
      std::fprintf(stderr, "%s: %zu/%zu %s%s (%.1f s)\n", what_.c_str(), done, total_,
                   unit_.c_str(), note.c_str(), elapsed_s());
    }
    std::fflush(stderr);
  }

  /// Ends the work short of its total: on a terminal, the bar's line is ended.
  void finish() {
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  std::string what_, unit_;
  std::size_t total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::size_t tenth_ = 0;
  bool printed_all_ = false;
  bool drawn_ = false;
};

}  // namespace hubot::cli
