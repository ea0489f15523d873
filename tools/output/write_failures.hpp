// Output files a sink could not write (a full disk, a file-size limit, a folder removed under a
// run). A sink must not throw, so it counts each failure here and logs the first few; the run
// reports them all at its end and exits 1 (MappingSession::finish): what a run wrote is never
// silently incomplete.
#pragma once

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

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

/// An output written line by line (metrics.csv, trajectory.csv), buffered here and written with
/// write(2), so the errno said is that of the write that failed. The first failure is said once,
/// naming the file and the line, and nothing is written after it, not even what was buffered: the
/// file is then a prefix of what it should hold (its last line may be cut), never a file with
/// lines missing in the middle (a disk with room again later).
class LineFile {
 public:
  /// Written out whenever this much is buffered (a page: a live run's file follows within a
  /// second or so, as with stdio's buffer).
  static constexpr std::size_t kBuffer = 4096;

  /// Creates (or empties) `file`; throws "FILE: cannot open for writing: <why>".
  explicit LineFile(std::string file) : file_(std::move(file)) {
    fd_ = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(file_ + ": cannot open for writing: " + std::strerror(errno));
    buffer_.reserve(2 * kBuffer);
  }
  /// Without close() (a run ended by an exception): what is buffered is still written out, as
  /// stdio's fclose would; a failure then is only logged.
  ~LineFile() {
    if (fd_ < 0) return;
    WriteFailures unsaid;
    flush(unsaid);
    ::close(fd_);
  }
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  /// Writes `text` (whole lines, each with its newline). After a failure, nothing more.
  void write(std::string_view text, WriteFailures& into) {
    if (failed_ || fd_ < 0) return;
    buffer_.append(text);
    lines_ += static_cast<std::uint64_t>(std::count(text.begin(), text.end(), '\n'));
    if (buffer_.size() >= kBuffer) flush(into);
  }
  /// Writes out what is buffered and closes (at the end of the run).
  void close(WriteFailures& into) {
    if (fd_ < 0) return;
    flush(into);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0 && !failed_) fail(errno, into);
  }

 private:
  void flush(WriteFailures& into) {
    if (failed_) return;
    std::size_t done = 0;
    while (done < buffer_.size()) {
      const ::ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        // The line the failed byte belongs to: the lines written out before it, plus one.
        const std::uint64_t buffered_lines =
            static_cast<std::uint64_t>(std::count(buffer_.begin() + static_cast<std::ptrdiff_t>(done), buffer_.end(), '\n'));
        fail(n < 0 ? errno : 0, into, lines_ - buffered_lines + 1);  // 0 bytes written: no errno to say
        break;
      }
    }
    buffer_.clear();
  }
  void fail(int err, WriteFailures& into, std::uint64_t line = 0) {
    failed_ = true;
    into.add(WriteFailures::message(file_, err) + " (the file is incomplete" +
             (line > 0 ? " from line " + std::to_string(line) : std::string()) + "; nothing more is written to it)");
  }

  std::string file_;
  int fd_ = -1;
  std::string buffer_;
  std::uint64_t lines_ = 0;
  bool failed_ = false;
};

/// printf-style append to `out` (a line being built; keeps its capacity between lines).
[[gnu::format(printf, 2, 3)]] inline void append_printf(std::string& out, const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  if (n > 0) {
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(out.data() + at, static_cast<std::size_t>(n) + 1, format, again);
    out.resize(at + static_cast<std::size_t>(n));
  }
  va_end(again);
}

}  // namespace evigrid::output
