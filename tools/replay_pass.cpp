// The reading pass of `evigrid replay` (see replay_pass.hpp).
#include "tools/replay_pass.hpp"

#include <chrono>
#include <thread>

namespace evigrid::cli {
namespace rp = drivers::replay;

namespace {

/// A publisher with one reusable slot that counts and forgets what it is given.
template <class Msg>
class CountingSink final : public Publisher<Msg> {
 public:
  Msg* acquire() override { return &slot_; }
  void publish(Msg*) override {}
  void discard(Msg*) override {}

 private:
  Msg slot_;
};

}  // namespace

void run_with_progress(rp::ReplayDriver& driver, std::FILE* out, bool tty, const char* label) {
  const std::int64_t first_us = driver.schedule().empty() ? 0 : to_micros(driver.schedule().front().stamp);
  const std::int64_t last_us = driver.schedule().empty() ? 0 : to_micros(driver.schedule().back().stamp);
  const auto log_time = [&] {
    char buf[64];
    std::snprintf(buf, sizeof buf, "log %.1f/%.1f s", 1e-6 * static_cast<double>(to_micros(driver.current_stamp()) - first_us),
                  1e-6 * static_cast<double>(last_us - first_us));
    return std::string(buf);
  };
  ProgressBar::Options po;
  po.label = label;
  po.unit = "msgs";
  po.tty = tty;
  ProgressBar bar(out != nullptr ? out : stderr, driver.total(), po);
  driver.start();
  while (!driver.finished()) {
    if (out != nullptr) bar.update(driver.processed(), log_time());
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  driver.join();
  if (out != nullptr) bar.finish(driver.processed(), log_time());
}

ReplayPassResult run_reading_pass(rp::RobotcarLog& log, const rp::ReplayOptions& options, std::FILE* progress_out,
                                  bool tty) {
  CountingSink<LaserScan> laser;
  CountingSink<StereoPair> stereo;
  CountingSink<InsPose> ins;
  rp::ReplayDriver driver(log, SensorPublishers{&laser, &stereo, &ins, nullptr}, options);
  const auto t0 = std::chrono::steady_clock::now();
  run_with_progress(driver, progress_out, tty, "replay");
  ReplayPassResult r;
  r.counts = driver.counts();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!driver.schedule().empty()) {
    r.log_span_s = to_seconds(driver.schedule().back().stamp - driver.schedule().front().stamp);
  }
  return r;
}

void print_replay_counts(std::FILE* out, const rp::RobotcarLog& log, const rp::ReplayCounts& counts) {
  std::fprintf(out, "%-8s %10s %10s %10s %10s %12s\n", "stream", "scheduled", "published", "missing", "corrupt",
               "bad_lines");
  const auto row = [&](rp::ReplayStream s, const rp::StreamStats& st) {
    const rp::ReplayStreamCounts& c = counts[s];
    std::fprintf(out, "%-8s %10llu %10llu %10llu %10llu %12llu\n", rp::to_string(s),
                 static_cast<unsigned long long>(c.scheduled), static_cast<unsigned long long>(c.published),
                 static_cast<unsigned long long>(c.skipped_missing), static_cast<unsigned long long>(c.skipped_bad),
                 static_cast<unsigned long long>(st.skipped_lines));
  };
  row(rp::ReplayStream::kIns, log.ins_stats());
  row(rp::ReplayStream::kLdmrs, log.ldmrs_stats());
  row(rp::ReplayStream::kStereo, log.stereo_stats());
  // CAN odometry: its malformed candump lines were counted and logged when the file was decoded.
  if (counts[rp::ReplayStream::kOdometry].scheduled > 0) {
    row(rp::ReplayStream::kOdometry, counts.odometry_from_can ? rp::StreamStats{} : log.vo_stats());
  }
  std::fprintf(out, "ins gaps (> replay.ins_gap_warn_s): %llu; vo rows: %zu; odometry from %s%s\n",
               static_cast<unsigned long long>(log.ins_gaps()), log.vo().size(),
               counts.odometry_from_can                              ? "can/candump.log"
               : counts[rp::ReplayStream::kOdometry].scheduled > 0 ? "vo/vo.csv"
                                                                     : "nowhere (none replayed)",
               counts.stopped_early ? "; stopped before the end" : "");
  // The log names at most 20 faults per stream: the first of each kind, and how many, are here.
  for (const rp::FaultKind& f : log.fault_summary()) {
    std::fprintf(out, "%-8s %s: %llu%s (first: %s)\n", rp::to_string(f.stream), f.kind.c_str(),
                 static_cast<unsigned long long>(f.count), f.counts_files ? " files" : "", f.first.c_str());
  }
}

}  // namespace evigrid::cli
