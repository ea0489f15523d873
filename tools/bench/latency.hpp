// The latency bench (evigrid bench): a probe at the serial end of the pipeline that keeps, per
// frame unit, the duration of every stage and the end-to-end latency (from the first member's
// publish by its driver — in paced replay its release time — to the moment the global map and the
// life-long layer include it), plus the statistics and the JSON/table/compare outputs.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "pipeline/sink.hpp"

namespace evigrid::bench {

/// Heap allocations of the whole process so far (a counting operator new in the evigrid binary).
long long process_allocations();
/// Of those, the ones made inside the pipeline's output sinks (pipeline/alloc_scope.hpp).
long long process_sink_allocations();
/// Of those, the ones made while a map grew by a tile (evigrid/alloc_tag.hpp), counted apart.
long long process_map_growth_allocations();
/// From now on, record the call stacks of the next `max_traces` counted allocations (no-op without
/// the counting operator new); print_allocation_trace() stops and prints them.
void start_allocation_trace(int max_traces);
/// Marks the end of a unit: print_allocation_trace() shows only allocations made before the last
/// mark (not those of the run's shutdown: final map and trajectory files, thread joins).
void mark_allocation_trace();
void print_allocation_trace(std::FILE* out);

class LatencyProbe final : public pipeline::FrameSink {
 public:
  /// `capacity`: frame units to expect (storage is reserved once: the probe allocates nothing per
  /// frame); `warmup`: units before the allocation count starts.
  LatencyProbe(std::size_t capacity, std::size_t warmup, int trace_allocations = 0);
  void on_frame(const pipeline::FrameUnit& unit) override;

  [[nodiscard]] const std::vector<float>& stage_ms(pipeline::Stage s) const {
    return stage_ms_[static_cast<std::size_t>(s)];
  }
  [[nodiscard]] const std::vector<float>& end_to_end_ms() const { return e2e_ms_; }
  [[nodiscard]] std::uint64_t units() const { return units_; }
  [[nodiscard]] std::uint64_t overflow() const { return overflow_; }
  /// Allocations per unit between the end of the warm-up and the last unit (-1: too few units),
  /// of the mapping path (everything but the output sinks and the map's growth by new tiles) and of
  /// the output sinks; and the map's growth allocations in that span, in total (-1: not counted).
  [[nodiscard]] double allocations_per_unit() const;
  [[nodiscard]] double sink_allocations_per_unit() const;
  [[nodiscard]] long long map_growth_allocations() const;

 private:
  void push(std::vector<float>& v, float x);
  std::array<std::vector<float>, pipeline::kStageCount> stage_ms_;
  std::vector<float> e2e_ms_;
  std::size_t warmup_;
  int trace_allocations_ = 0;
  std::uint64_t units_ = 0;
  std::uint64_t overflow_ = 0;
  long long allocs_at_warmup_ = -1;
  long long allocs_last_ = 0;
  long long sink_allocs_at_warmup_ = 0;
  long long sink_allocs_last_ = 0;
  long long growth_allocs_at_warmup_ = 0;
  long long growth_allocs_last_ = 0;
  std::uint64_t units_at_warmup_ = 0;
};

struct Percentiles {
  std::uint64_t count = 0;
  double p50_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0;
};
/// Nearest-rank percentiles of a sample.
Percentiles percentiles(std::vector<float> v);

struct RunReport {
  std::string name;  // "paced" or "unpaced"
  double wall_s = 0.0;
  double log_duration_s = 0.0;
  double realtime_factor = 0.0;  // log duration / wall time
  std::uint64_t units = 0;
  std::map<std::string, std::uint64_t> frames;   // per stream: published into the pipeline
  std::map<std::string, std::uint64_t> dropped;  // per stream: dropped (oldest or no slot) + skipped
  double throughput_units_per_s = 0.0;
  double cpu_ms_per_unit = 0.0;
  double allocations_per_unit = -1.0;       // mapping path: all but the output sinks and map growth
  double sink_allocations_per_unit = -1.0;  // output sinks (frame images, metrics, plots)
  long long map_growth_allocations = -1;    // after warm-up, in total: new map tiles (not per frame)
  std::map<std::string, Percentiles> stages;  // stage name -> percentiles; plus "end_to_end"
};

struct BenchReport {
  std::string date;
  std::string machine;
  std::string log;
  std::map<std::string, std::string> settings;
  double peak_rss_mb = 0.0;
  std::vector<RunReport> runs;
};

std::string to_json(const BenchReport& r);
std::string to_table(const BenchReport& r);
/// Per-stage differences of two JSON reports written by to_json (B − A, and B/A).
/// Throws std::runtime_error naming the file when one cannot be read.
std::string compare_reports(const std::string& file_a, const std::string& file_b);

}  // namespace evigrid::bench
