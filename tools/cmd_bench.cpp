// `evigrid bench [--log DIR] --json OUT`: replays a log paced at its recorded sensor rates (by
// default a simulated drive it generates) and then unpaced, and reports per stage and end to end
// count, p50, p90, p99 and max latency, drops per stream, throughput, the real-time factor of the
// unpaced run, CPU time per frame unit, peak resident memory and heap allocations per unit after
// warm-up; as JSON (fields in the README) and a table. `--compare A.json B.json` prints the
// per-stage differences of two reports.
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <spdlog/spdlog.h>

#include "tools/bench/latency.hpp"
#include "tools/cli_common.hpp"
#include "tools/output/npy.hpp"
#include "tools/run/replay_mapping.hpp"
#include "tools/sim/simulate.hpp"

namespace evigrid::cli {

namespace {

struct BenchOptions {
  std::string log;
  std::string json;
  std::vector<std::string> compare;
  std::string work;
  double duration_s = 20.0;
  bool skip_paced = false;
  bool skip_unpaced = false;
  int trace_allocations = 0;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

std::string machine_description() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  std::string model = "unknown CPU";
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return fmt::format("{} core(s), {}", std::thread::hardware_concurrency(), model);
}

std::string today() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

bench::RunReport run_once(const config::Config& cfg, const std::filesystem::path& log, const std::filesystem::path& out,
                          bool paced, int trace_allocations) {
  bench::LatencyProbe probe(200000, 20, trace_allocations);
  ReplayMapOptions o;
  o.log_dir = log;
  o.out_dir = out;
  o.realtime = paced;
  o.speed = 1.0;
  o.extra_sinks.push_back(&probe);
  ReplayRunStats stats;
  const double cpu0 = cpu_seconds();
  spdlog::info("bench: {} replay of {}", paced ? "paced" : "unpaced", log.string());
  map_replay(cfg, o, nullptr, false, &stats);
  const double cpu = cpu_seconds() - cpu0;
  if (trace_allocations > 0) bench::print_allocation_trace(stderr);

  bench::RunReport r;
  r.name = paced ? "paced" : "unpaced";
  r.wall_s = stats.wall_s;
  r.log_duration_s = stats.log_duration_s;
  r.realtime_factor = stats.wall_s > 0 ? stats.log_duration_s / stats.wall_s : 0.0;
  r.units = probe.units();
  const auto& s = stats.pipeline.streams;
  r.frames = {{"laser", s.laser.published}, {"stereo", s.stereo.published}, {"ins", s.ins.published}};
  auto lost = [](const pipeline::ChannelCounters& c) { return c.dropped_oldest + c.dropped_no_slot + c.skipped; };
  r.dropped = {{"laser", lost(s.laser)}, {"stereo", lost(s.stereo)}, {"ins", lost(s.ins)}};
  r.throughput_units_per_s = stats.wall_s > 0 ? static_cast<double>(r.units) / stats.wall_s : 0.0;
  r.cpu_ms_per_unit = r.units > 0 ? 1000.0 * cpu / static_cast<double>(r.units) : 0.0;
  r.allocations_per_unit = probe.allocations_per_unit();
  r.sink_allocations_per_unit = probe.sink_allocations_per_unit();
  r.map_growth_allocations = probe.map_growth_allocations();
  for (std::size_t i = 0; i < pipeline::kStageCount; ++i) {
    const auto stage = static_cast<pipeline::Stage>(i);
    if (stage == pipeline::Stage::kSinks) continue;  // still open when the probe runs
    r.stages[std::string(pipeline::stage_name(stage))] = bench::percentiles(probe.stage_ms(stage));
  }
  r.stages["end_to_end"] = bench::percentiles(probe.end_to_end_ms());
  if (probe.overflow() > 0) spdlog::warn("bench: {} samples beyond the probe's capacity were not kept", probe.overflow());
  return r;
}

}  // namespace

void register_bench(CLI::App& app, Context& ctx) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* sub = app.add_subcommand("bench", "measures latency per stage and end to end");
  add_common_options(sub, ctx.common);
  sub->add_option("--log", opts->log, "RobotCar-format log to replay (default: a simulated drive made for the bench)")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--json", opts->json, "where to write the JSON report");
  sub->add_option("--compare", opts->compare, "compare two reports: --compare A.json B.json")->expected(2);
  sub->add_option("--duration", opts->duration_s, "length of the simulated drive [s] when no --log is given")
      ->check(CLI::Range(1.0, 600.0));
  sub->add_option("--work", opts->work, "folder for the simulated drive and the runs' outputs (default: a temp folder)");
  sub->add_flag("--no-paced", opts->skip_paced, "skip the paced run");
  sub->add_flag("--no-unpaced", opts->skip_unpaced, "skip the unpaced run");
  sub->add_option("--trace-allocations", opts->trace_allocations,
                  "print to stderr the call stacks of the first N heap allocations after the warm-up of each run, of the mapping path and of the output sinks apart")
      ->check(CLI::Range(0, 256));
  sub->callback([&ctx, opts] {
    if (opts->compare.empty() && opts->json.empty()) throw CLI::RequiredError("--json (or --compare A B)");
    if (opts->compare.empty() && opts->skip_paced && opts->skip_unpaced) {
      throw CLI::ValidationError("--no-paced --no-unpaced", "leave nothing to measure: give at most one of them");
    }
    ctx.run = [opts](const config::Config& cfg) {
      if (!opts->compare.empty()) {
        std::cout << bench::compare_reports(opts->compare[0], opts->compare[1]);
        return 0;
      }
      namespace fs = std::filesystem;
      const fs::path work = opts->work.empty()
                                ? fs::temp_directory_path() / ("evigrid-bench-" + std::to_string(::getpid()))
                                : fs::path(opts->work);
      fs::create_directories(work);
      fs::path log = opts->log;
      if (log.empty()) {
        sim::SimOptions so = cfg.sim;
        so.duration_s = opts->duration_s;
        log = work / "sim";
        spdlog::info("bench: simulating a {:.0f} s drive into {}", so.duration_s, log.string());
        const sim::SimSummary summary = sim::write_simulation(sim::scene_from_options(so), log, so.png_compression);
        spdlog::info("bench: {} scans, {} stereo pairs in {:.1f} s", summary.ldmrs_scans, summary.stereo_pairs,
                     summary.seconds);
      }
      bench::BenchReport report;
      report.date = today();
      report.machine = machine_description();
      report.log = log.string();
      const StereoParams& st = cfg.stereo;
      report.settings = {
          {"threads", cfg.general.threads == 0 ? "all cores" : std::to_string(cfg.general.threads)},
          {"stereo_scale", fmt::format("{}", st.image.scale)},
          {"disparity", st.disparity.matcher == MatcherKind::kBlockMatching          ? "evigrid BM"
                        : st.disparity.matcher == MatcherKind::kOpenCvBlockMatching ? "StereoBM"
                                                                                    : "StereoSGBM"},
          {"num_disparities", std::to_string(st.disparity.num_disparities)},
          {"block_size", std::to_string(st.disparity.matcher == MatcherKind::kSemiGlobal
                                            ? st.disparity.sgbm_block_size
                                            : st.disparity.block_size)},
          {"config", cfg.source},
      };
      if (!opts->skip_paced) report.runs.push_back(run_once(cfg, log, work / "out-paced", true, opts->trace_allocations));
      if (!opts->skip_unpaced) report.runs.push_back(run_once(cfg, log, work / "out-unpaced", false, opts->trace_allocations));
      report.peak_rss_mb = peak_rss_mb();
      const std::string json = bench::to_json(report);
      output::write_file_atomic(opts->json, std::span<const char>(json.data(), json.size()));
      std::cout << bench::to_table(report);
      spdlog::info("bench: wrote {}", opts->json);
      if (opts->work.empty()) fs::remove_all(work);
      return 0;
    };
  });
}

}  // namespace evigrid::cli
