// Progress display: see progress.hpp.
#include "tools/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace evigrid::cli {

bool stderr_is_tty() { return ::isatty(::fileno(stderr)) != 0; }

ProgressBar::ProgressBar(std::FILE* out, std::uint64_t total, Options options)
    : out_(out), total_(total), options_(std::move(options)), start_(std::chrono::steady_clock::now()) {}

namespace {
std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0.0) return "?";
  char buf[32];
  const auto total = static_cast<long long>(std::llround(s));
  if (total >= 3600) {
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", total / 3600, (total / 60) % 60);
  } else if (total >= 60) {
    std::snprintf(buf, sizeof buf, "%lldm%02llds", total / 60, total % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%llds", total);
  }
  return buf;
}
}  // namespace

std::string ProgressBar::format_line(const Options& o, std::uint64_t done, std::uint64_t total, double elapsed_s,
                                     std::string_view detail) {
  const double fraction = total == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
  const double rate = elapsed_s > 0.0 ? static_cast<double>(done) / elapsed_s : 0.0;
  const double eta = rate > 0.0 ? static_cast<double>(total > done ? total - done : 0) / rate : -1.0;
  std::string line = o.label + " ";
  if (o.tty) {
    const int filled = static_cast<int>(std::floor(fraction * o.bar_width));
    line += "[" + std::string(static_cast<std::size_t>(filled), '#') +
            std::string(static_cast<std::size_t>(o.bar_width - filled), '.') + "] ";
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "%5.1f%% %llu/%llu %s, %.1f %s/s, ETA %s", 100.0 * fraction,
                static_cast<unsigned long long>(done), static_cast<unsigned long long>(total), o.unit.c_str(), rate,
                o.unit.c_str(), done >= total ? "0s" : duration_text(eta).c_str());
  line += buf;
  if (!detail.empty()) {
    line += ", ";
    line += detail;
  }
  return line;
}

void ProgressBar::draw(std::uint64_t done, std::string_view detail, bool final_line) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string line = format_line(options_, done, total_, elapsed, detail);
  if (options_.tty) {
    // \033[K clears what a longer previous line left.
    std::fprintf(out_, "\r%s\033[K%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
  last_draw_ = now;
  drawn_ = true;
}

void ProgressBar::update(std::uint64_t done, std::string_view detail) {
  if (finished_) return;
  const auto interval = options_.tty ? options_.tty_interval : options_.line_interval;
  if (drawn_ && std::chrono::steady_clock::now() - last_draw_ < interval) return;
  draw(done, detail, false);
}

void ProgressBar::finish(std::uint64_t done, std::string_view detail) {
  if (finished_) return;
  draw(done, detail, true);
  finished_ = true;
}

}  // namespace evigrid::cli
