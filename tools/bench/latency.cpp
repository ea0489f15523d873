// LatencyProbe, percentiles, and the bench report formats.
#include "tools/bench/latency.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace evigrid::bench {

/// Without the evigrid executable's counting operator new (tools/bench/alloc_count.cpp, a strong
/// definition that replaces this one at link time) nothing counts: -1.
__attribute__((weak)) long long process_allocations() { return -1; }
__attribute__((weak)) long long process_sink_allocations() { return 0; }
__attribute__((weak)) long long process_map_growth_allocations() { return 0; }
__attribute__((weak)) void start_allocation_trace(int /*max_traces*/) {}
__attribute__((weak)) void mark_allocation_trace() {}
__attribute__((weak)) void print_allocation_trace(std::FILE* /*out*/) {}

namespace {
float ms_between(MonoTime a, MonoTime b) {
  return std::chrono::duration<float, std::milli>(b - a).count();
}
}  // namespace

LatencyProbe::LatencyProbe(std::size_t capacity, std::size_t warmup, int trace_allocations)
    : warmup_(warmup), trace_allocations_(trace_allocations) {
  for (auto& v : stage_ms_) v.reserve(capacity);
  e2e_ms_.reserve(capacity);
}

void LatencyProbe::push(std::vector<float>& v, float x) {
  if (v.size() < v.capacity()) v.push_back(x);  // never grows: no allocation per frame
  else ++overflow_;
}

void LatencyProbe::on_frame(const pipeline::FrameUnit& unit) {
  ++units_;
  const pipeline::StageStamps& st = unit.stamps;
  for (std::size_t s = 0; s < pipeline::kStageCount; ++s) {
    const pipeline::StageInterval& iv = st.stage[s];
    if (iv.ran()) push(stage_ms_[s], ms_between(iv.start, iv.end));
  }
  const MonoTime published = st.first_published();
  const pipeline::StageInterval& done = st[pipeline::Stage::kLifelong];
  if (published != MonoTime{} && done.ran()) push(e2e_ms_, ms_between(published, done.end));
  const long long a = process_allocations();
  const long long sa = process_sink_allocations();
  const long long ga = process_map_growth_allocations();
  if (units_ == warmup_) {
    allocs_at_warmup_ = a;
    sink_allocs_at_warmup_ = sa;
    growth_allocs_at_warmup_ = ga;
    units_at_warmup_ = units_;
    if (trace_allocations_ > 0) start_allocation_trace(trace_allocations_);
  }
  if (trace_allocations_ > 0) mark_allocation_trace();
  allocs_last_ = a;
  sink_allocs_last_ = sa;
  growth_allocs_last_ = ga;
}

double LatencyProbe::allocations_per_unit() const {
  if (allocs_at_warmup_ < 0 || units_ <= units_at_warmup_) return -1.0;  // too few units, or not counted
  const long long mapping = (allocs_last_ - allocs_at_warmup_) - (sink_allocs_last_ - sink_allocs_at_warmup_) -
                            (growth_allocs_last_ - growth_allocs_at_warmup_);
  return static_cast<double>(mapping) / static_cast<double>(units_ - units_at_warmup_);
}

double LatencyProbe::sink_allocations_per_unit() const {
  if (allocs_at_warmup_ < 0 || units_ <= units_at_warmup_) return -1.0;
  return static_cast<double>(sink_allocs_last_ - sink_allocs_at_warmup_) / static_cast<double>(units_ - units_at_warmup_);
}

long long LatencyProbe::map_growth_allocations() const {
  if (allocs_at_warmup_ < 0 || units_ <= units_at_warmup_) return -1;
  return growth_allocs_last_ - growth_allocs_at_warmup_;
}

Percentiles percentiles(std::vector<float> v) {
  Percentiles p;
  p.count = v.size();
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return static_cast<double>(v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)]);
  };
  p.p50_ms = rank(0.50);
  p.p90_ms = rank(0.90);
  p.p99_ms = rank(0.99);
  p.max_ms = v.back();
  return p;
}

namespace {
std::string string_map_json(const std::map<std::string, std::string>& m) {
  std::string s = "{";
  for (const auto& [k, v] : m) s += fmt::format("{}\"{}\": \"{}\"", s.size() > 1 ? ", " : "", k, v);
  return s + "}";
}
std::string count_map_json(const std::map<std::string, std::uint64_t>& m) {
  std::string s = "{";
  for (const auto& [k, v] : m) s += fmt::format("{}\"{}\": {}", s.size() > 1 ? ", " : "", k, v);
  return s + "}";
}
}  // namespace

std::string to_json(const BenchReport& r) {
  std::string s = fmt::format("{{\n  \"evigrid_bench\": 1,\n  \"date\": \"{}\",\n  \"machine\": \"{}\",\n  \"log\": \"{}\",\n"
                              "  \"settings\": {},\n  \"peak_rss_mb\": {:.1f},\n  \"runs\": {{\n",
                              r.date, r.machine, r.log, string_map_json(r.settings), r.peak_rss_mb);
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    const RunReport& run = r.runs[i];
    s += fmt::format(
        "    \"{}\": {{\n      \"wall_s\": {:.3f}, \"log_duration_s\": {:.3f}, \"realtime_factor\": {:.3f}, "
        "\"units\": {}, \"throughput_units_per_s\": {:.2f}, \"cpu_ms_per_unit\": {:.3f}, "
        "\"allocations_per_unit\": {:.2f}, \"sink_allocations_per_unit\": {:.2f}, \"map_growth_allocations\": {},\n"
        "      \"frames\": {}, "
        "\"dropped\": {},\n      \"stages\": {{\n",
        run.name, run.wall_s, run.log_duration_s, run.realtime_factor, run.units, run.throughput_units_per_s,
        run.cpu_ms_per_unit, run.allocations_per_unit, run.sink_allocations_per_unit, run.map_growth_allocations,
        count_map_json(run.frames),
        count_map_json(run.dropped));
    std::size_t k = 0;
    for (const auto& [name, p] : run.stages) {
      s += fmt::format("        \"{}\": {{\"count\": {}, \"p50_ms\": {:.3f}, \"p90_ms\": {:.3f}, \"p99_ms\": {:.3f}, "
                       "\"max_ms\": {:.3f}}}{}\n",
                       name, p.count, p.p50_ms, p.p90_ms, p.p99_ms, p.max_ms, ++k < run.stages.size() ? "," : "");
    }
    s += fmt::format("      }}\n    }}{}\n", i + 1 < r.runs.size() ? "," : "");
  }
  return s + "  }\n}\n";
}

std::string to_table(const BenchReport& r) {
  std::string t = fmt::format("evigrid bench — {} — {}\nlog: {}\n", r.date, r.machine, r.log);
  for (const auto& [k, v] : r.settings) t += fmt::format("  {}: {}\n", k, v);
  t += fmt::format("peak resident memory: {:.1f} MB\n", r.peak_rss_mb);
  for (const RunReport& run : r.runs) {
    t += fmt::format("\n[{}] {:.2f} s wall for {:.2f} s of log (real-time factor {:.2f}), {} units, {:.1f} units/s, "
                     "{:.2f} ms CPU per unit, {:.2f} allocations per unit after warm-up in the mapping path "
                     "(+ {:.2f} in the output sinks; {} in all on new map tiles)\n",
                     run.name, run.wall_s, run.log_duration_s, run.realtime_factor, run.units,
                     run.throughput_units_per_s, run.cpu_ms_per_unit, run.allocations_per_unit,
                     run.sink_allocations_per_unit, run.map_growth_allocations);
    t += "  frames:";
    for (const auto& [k, v] : run.frames) t += fmt::format(" {} {}", k, v);
    t += "   dropped:";
    for (const auto& [k, v] : run.dropped) t += fmt::format(" {} {}", k, v);
    t += fmt::format("\n  {:<14} {:>7} {:>9} {:>9} {:>9} {:>9}\n", "stage", "count", "p50 ms", "p90 ms", "p99 ms", "max ms");
    for (const auto& [name, p] : run.stages) {
      t += fmt::format("  {:<14} {:>7} {:>9.2f} {:>9.2f} {:>9.2f} {:>9.2f}\n", name, p.count, p.p50_ms, p.p90_ms,
                       p.p99_ms, p.max_ms);
    }
  }
  return t;
}

namespace {
struct ParsedRun {
  std::map<std::string, Percentiles> stages;
  std::map<std::string, double> scalars;
};
std::map<std::string, ParsedRun> parse_report(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find("\"evigrid_bench\": 1") == std::string::npos) {
    throw std::runtime_error(file + ": not an evigrid bench report");
  }
  std::map<std::string, ParsedRun> runs;
  static const std::regex run_re(R"re("(paced|unpaced)": \{)re");
  static const std::regex scalar_re(R"re("(wall_s|realtime_factor|throughput_units_per_s|cpu_ms_per_unit|allocations_per_unit|sink_allocations_per_unit|map_growth_allocations)": ([-0-9.eE+]+))re");
  static const std::regex stage_re(
      R"re("(\w+)": \{"count": (\d+), "p50_ms": ([-0-9.eE+]+), "p90_ms": ([-0-9.eE+]+), "p99_ms": ([-0-9.eE+]+), "max_ms": ([-0-9.eE+]+)\})re");
  std::vector<std::pair<std::size_t, std::string>> starts;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), run_re); it != std::sregex_iterator(); ++it) {
    starts.emplace_back(static_cast<std::size_t>(it->position()), (*it)[1].str());
  }
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const std::size_t end = i + 1 < starts.size() ? starts[i + 1].first : text.size();
    const std::string body = text.substr(starts[i].first, end - starts[i].first);
    ParsedRun& run = runs[starts[i].second];
    for (auto it = std::sregex_iterator(body.begin(), body.end(), scalar_re); it != std::sregex_iterator(); ++it) {
      run.scalars[(*it)[1].str()] = std::stod((*it)[2].str());
    }
    for (auto it = std::sregex_iterator(body.begin(), body.end(), stage_re); it != std::sregex_iterator(); ++it) {
      Percentiles p;
      p.count = std::stoull((*it)[2].str());
      p.p50_ms = std::stod((*it)[3].str());
      p.p90_ms = std::stod((*it)[4].str());
      p.p99_ms = std::stod((*it)[5].str());
      p.max_ms = std::stod((*it)[6].str());
      run.stages[(*it)[1].str()] = p;
    }
  }
  if (runs.empty()) throw std::runtime_error(file + ": holds no runs");
  return runs;
}
std::string delta(double a, double b) {
  const double pct = a != 0.0 ? 100.0 * (b - a) / a : 0.0;
  return fmt::format("{:>8.2f} → {:>8.2f} ({:+6.1f}%)", a, b, pct);
}
}  // namespace

std::string compare_reports(const std::string& file_a, const std::string& file_b) {
  const auto a = parse_report(file_a);
  const auto b = parse_report(file_b);
  std::string t = fmt::format("A = {}\nB = {}\n", file_a, file_b);
  for (const auto& [name, ra] : a) {
    const auto it = b.find(name);
    if (it == b.end()) continue;
    const ParsedRun& rb = it->second;
    t += fmt::format("\n[{}]\n", name);
    for (const auto& [k, va] : ra.scalars) {
      if (auto s = rb.scalars.find(k); s != rb.scalars.end()) t += fmt::format("  {:<24} {}\n", k, delta(va, s->second));
    }
    t += fmt::format("  {:<14} {:>36} {:>36}\n", "stage", "p50 ms (A → B)", "p99 ms (A → B)");
    for (const auto& [stage, pa] : ra.stages) {
      if (auto s = rb.stages.find(stage); s != rb.stages.end()) {
        t += fmt::format("  {:<14} {:>36} {:>36}\n", stage, delta(pa.p50_ms, s->second.p50_ms),
                         delta(pa.p99_ms, s->second.p99_ms));
      }
    }
  }
  return t;
}

}  // namespace evigrid::bench
