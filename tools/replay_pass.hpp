// The reading pass of `evigrid replay`: every message of a log through the replay driver into sinks
// that only count, with a progress display, then the counts per stream. Reusable by the mapping
// replay (tools/run) for its progress display and its final counts.
#pragma once

#include <cstdio>

#include "drivers/replay/replay_driver.hpp"
#include "drivers/replay/robotcar_reader.hpp"
#include "tools/progress.hpp"

namespace evigrid::cli {

struct ReplayPassResult {
  drivers::replay::ReplayCounts counts;
  double wall_s = 0.0;      // how long the pass took
  double log_span_s = 0.0;  // recorded time covered by the schedule
};

/// Runs `driver` on its thread to the end while showing progress on `progress_out` (nullptr: none),
/// polling about every 100 ms. `log_start` (the log's first stamp) labels the log time reached.
void run_with_progress(drivers::replay::ReplayDriver& driver, std::FILE* progress_out, bool tty,
                       const char* label = "replay");

/// Replays `log` with `options` into counting sinks (nothing kept).
ReplayPassResult run_reading_pass(drivers::replay::RobotcarLog& log, const drivers::replay::ReplayOptions& options,
                                  std::FILE* progress_out, bool tty);

/// The counts table: per stream listed / published / missing / corrupt / refused index lines, plus
/// INS gaps, and per stream each kind of fault with its count and first occurrence.
void print_replay_counts(std::FILE* out, const drivers::replay::RobotcarLog& log,
                         const drivers::replay::ReplayCounts& counts);

}  // namespace evigrid::cli
