// Output files a sink could not write (a full disk, a file-size limit, a folder removed under a
// run). A sink must not throw, so it counts each failure here and logs the first few; the run
// reports them all at its end and exits 1 (MappingSession::finish): what a run wrote is never
// silently incomplete.
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>

namespace evigrid::output {

class WriteFailures {
 public:
  /// Logged one by one up to here; later ones only counted (a full disk fails every frame).
  static constexpr std::uint64_t kLogged = 5;

  /// `what`: the file and why, e.g. "OUT/metrics.csv: write failed: No space left on device".
  void add(const std::string& what) {
    ++count_;
    if (count_ == 1) first_ = what;
    if (count_ <= kLogged) spdlog::error("{}", what);
    if (count_ == kLogged) spdlog::error("further write failures of this output are counted, not logged");
  }
  [[nodiscard]] std::uint64_t count() const { return count_; }
  [[nodiscard]] const std::string& first() const { return first_; }

  /// "FILE: write failed: <strerror(err)>".
  static std::string message(const std::string& file, int err) {
    return file + ": write failed: " + (err != 0 ? std::strerror(err) : "unknown error");
  }

 private:
  std::uint64_t count_ = 0;
  std::string first_;
};

/// An output written as lines through one stdio stream (metrics.csv, trajectory.csv): the first
/// time its stream has failed, one failure naming the file; nothing again after that.
class StreamWriteCheck {
 public:
  explicit StreamWriteCheck(std::string file) : file_(std::move(file)) {}
  /// After writes (their errno is read as it is), or with `flush` at the end (fflush first).
  void check(std::FILE* f, WriteFailures& into, bool flush = false) {
    if (failed_ || f == nullptr) return;
    int err = errno;
    if (flush) {
      errno = 0;
      if (std::fflush(f) != 0) err = errno;
    }
    if (std::ferror(f) == 0) return;
    failed_ = true;
    into.add(WriteFailures::message(file_, err) + " (the file is incomplete)");
  }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  std::string file_;
  bool failed_ = false;
};

}  // namespace evigrid::output
