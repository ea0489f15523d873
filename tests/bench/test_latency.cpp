// The latency bench: percentiles, report round trip through --compare, and `evigrid bench` end to
// end on a short simulated drive (fields present, frames counted, nothing dropped in replay).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "bench/alloc_counter.hpp"
#include "evigrid/global_map.hpp"
#include "evigrid/lifelong.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/files.hpp"
#include "tools/bench/latency.hpp"

namespace evigrid::bench {
namespace {

namespace fs = std::filesystem;

TEST(Percentiles, NearestRank) {
  std::vector<float> v;
  for (int i = 100; i >= 1; --i) v.push_back(static_cast<float>(i));  // 1 … 100, unsorted
  const Percentiles p = percentiles(v);
  EXPECT_EQ(p.count, 100U);
  EXPECT_DOUBLE_EQ(p.p50_ms, 50.0);
  EXPECT_DOUBLE_EQ(p.p90_ms, 90.0);
  EXPECT_DOUBLE_EQ(p.p99_ms, 99.0);
  EXPECT_DOUBLE_EQ(p.max_ms, 100.0);
  const Percentiles one = percentiles({7.0F});
  EXPECT_DOUBLE_EQ(one.p50_ms, 7.0);
  EXPECT_DOUBLE_EQ(one.p99_ms, 7.0);
  EXPECT_EQ(percentiles({}).count, 0U);
}

TEST(AllocationCounter, OutputSinkAllocationsAreCountedApart) {
  auto allocate = [] {
    void* p = ::operator new(64);
    asm volatile("" : : "r"(p) : "memory");  // keep the call
    ::operator delete(p);
  };
  const long long a0 = allocations(), s0 = sink_allocations();
  allocate();
  {
    const pipeline::OutputSinkScope scope;
    allocate();
    allocate();
    {
      const pipeline::OutputSinkScope nested;
      allocate();
    }
    allocate();  // still inside the outer scope
  }
  allocate();
  EXPECT_EQ(allocations() - a0, 6);
  EXPECT_EQ(sink_allocations() - s0, 4);
  EXPECT_FALSE(pipeline::t_in_output_sinks);
}

TEST(AllocationCounter, MapGrowthAllocationsAreCountedApartFromThePerFrameOnes) {
  const long long a0 = allocations(), g0 = map_growth_allocations(), s0 = sink_allocations();
  GlobalMapParams params;
  params.tile_cells = 64;
  GlobalMap map(params);
  LifelongLayer lifelong(params);
  const long long g_ctor = map_growth_allocations() - g0;
  EXPECT_EQ(g_ctor, 0) << "constructing allocates nothing tagged";
  map.insert_tile(TileCoord{0, 0});
  lifelong.insert_tile(TileCoord{0, 0});
  const long long grown = map_growth_allocations() - g0;
  EXPECT_GE(grown, 4) << "the map nodes and the tiles' planes";
  EXPECT_GE(allocations() - a0, grown) << "also in the process total";
  const long long g1 = map_growth_allocations();
  map.insert_tile(TileCoord{0, 0});  // already there: no growth
  (void)map.find_tile(TileCoord{1, 0});
  EXPECT_EQ(map_growth_allocations(), g1);
  {
    const pipeline::OutputSinkScope sinks;  // a map growing inside a sink is still map growth
    map.insert_tile(TileCoord{2, 0});
  }
  EXPECT_GT(map_growth_allocations(), g1);
  EXPECT_EQ(sink_allocations(), s0);
  EXPECT_FALSE(t_growing_map);
}

BenchReport sample(double scale) {
  BenchReport r;
  r.date = "2026-12-13";
  r.machine = "test";
  r.log = "/tmp/log";
  r.settings = {{"disparity", "StereoBM"}};
  RunReport run;
  run.name = "paced";
  run.wall_s = 10.0;
  run.log_duration_s = 10.0;
  run.realtime_factor = 1.0;
  run.units = 300;
  run.stages["laser_grid"] = Percentiles{300, 1.0 * scale, 1.5 * scale, 2.0 * scale, 3.0 * scale};
  run.stages["end_to_end"] = Percentiles{300, 20.0 * scale, 30.0 * scale, 40.0 * scale, 50.0 * scale};
  r.runs.push_back(run);
  return r;
}

TEST(BenchReport, CompareReadsWhatToJsonWrites) {
  const fs::path dir = fs::temp_directory_path() / ("evigrid_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "a.json") << to_json(sample(1.0));
  std::ofstream(dir / "b.json") << to_json(sample(2.0));
  const std::string cmp = compare_reports((dir / "a.json").string(), (dir / "b.json").string());
  EXPECT_NE(cmp.find("end_to_end"), std::string::npos) << cmp;
  EXPECT_NE(cmp.find("+100.0%"), std::string::npos) << cmp;  // every figure doubled
  EXPECT_NE(to_table(sample(1.0)).find("laser_grid"), std::string::npos);
  std::ofstream(dir / "c.json") << "{}";
  EXPECT_THROW(compare_reports((dir / "a.json").string(), (dir / "c.json").string()), std::runtime_error);
  fs::remove_all(dir);
}

TEST(EvigridBench, ShortSimulatedDriveReportsEveryField) {
  const fs::path dir = fs::temp_directory_path() / ("evigrid_bench_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path json = dir / "bench.json";
  const fs::path log = dir / "bench.log";
  ASSERT_EQ(evigrid::test::run_cli({"bench", "--duration", "3", "--no-paced", "--log-level", "warn", "--work",
                                    (dir / "work").string(), "--json", json.string(), "--trace-allocations", "2"},
                                   log),
            0)
      << evigrid::test::file_bytes(log);
  // --trace-allocations: what was counted after the warm-up, of the mapping path and the sinks apart.
  for (const char* part : {"allocation trace, mapping path: ", "allocation trace, output sinks: "}) {
    EXPECT_NE(evigrid::test::file_bytes(log).find(part), std::string::npos) << part << "\n" << evigrid::test::file_bytes(log);
  }
  std::ifstream in(json);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  for (const char* field : {"\"unpaced\"", "\"realtime_factor\"", "\"cpu_ms_per_unit\"", "\"allocations_per_unit\"",
                            "\"sink_allocations_per_unit\"", "\"map_growth_allocations\"", "\"peak_rss_mb\"",
                            "\"end_to_end\"", "\"laser_grid\"", "\"stereo_prep\"", "\"merge\"",
                            "\"dropped\": {\"ins\": 0, \"laser\": 0, \"stereo\": 0}"}) {
    EXPECT_NE(text.find(field), std::string::npos) << field << "\n" << text;
  }
  EXPECT_EQ(text.find("\"count\": 0,"), std::string::npos) << "a stage measured nothing:\n" << text;
  // --compare on the command line: a report against itself changes by nothing.
  const fs::path cmp = dir / "compare.txt";
  ASSERT_EQ(evigrid::test::run_cli_all_output({"bench", "--compare", json.string(), json.string()}, cmp), 0)
      << evigrid::test::file_bytes(cmp);
  EXPECT_NE(evigrid::test::file_bytes(cmp).find("end_to_end"), std::string::npos) << evigrid::test::file_bytes(cmp);
  EXPECT_NE(evigrid::test::file_bytes(cmp).find("+0.0%"), std::string::npos) << evigrid::test::file_bytes(cmp);
  // Both runs skipped: nothing to measure, said before anything is simulated.
  EXPECT_NE(evigrid::test::run_cli({"bench", "--no-paced", "--no-unpaced", "--json", (dir / "none.json").string()}, log), 0);
  EXPECT_NE(evigrid::test::file_bytes(log).find("leave nothing to measure"), std::string::npos)
      << evigrid::test::file_bytes(log);
  EXPECT_FALSE(fs::exists(dir / "none.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evigrid::bench
