// A progress display for long CLI runs (replay, sim): on a TTY one line redrawn in place with a bar,
// the rate and the ETA; otherwise (a log file, CI) a plain line every few seconds. Writes to the
// stream it is given (stderr in the CLI), never to stdout, so stdout stays machine-readable.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace evigrid::cli {

/// True when stderr is a terminal.
bool stderr_is_tty();

class ProgressBar {
 public:
  struct Options {
    std::string label = "progress";  // first word of the line
    std::string unit = "items";      // what the rate counts
    bool tty = false;                // redraw in place (true) or print plain lines (false)
    std::chrono::milliseconds tty_interval{100};  // TTY redraw interval
    std::chrono::milliseconds line_interval{5000};  // interval between plain lines
    int bar_width = 30;
  };

  ProgressBar(std::FILE* out, std::uint64_t total, Options options);
  /// Reports `done` of total; draws when the interval has passed (always the first time).
  /// `detail` is appended (e.g. the log time reached).
  void update(std::uint64_t done, std::string_view detail = {});
  /// Draws the final state and ends the line.
  void finish(std::uint64_t done, std::string_view detail = {});

  /// One progress line (no newline, no carriage return): pure, for tests.
  static std::string format_line(const Options& o, std::uint64_t done, std::uint64_t total, double elapsed_s,
                                 std::string_view detail);

 private:
  void draw(std::uint64_t done, std::string_view detail, bool final_line);
  std::FILE* out_;
  std::uint64_t total_;
  Options options_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  bool drawn_ = false;
  bool finished_ = false;
};

}  // namespace evigrid::cli
