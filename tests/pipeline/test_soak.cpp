// Soak: one pipeline replaying a log in a loop (each loop shifted in time by the log's length, so
// the vehicle drives the same area again and again) for several minutes, printing the resident
// memory; after the first loop it must stay flat. Label `soak`; runs only with EVIGRID_SOAK=1:
//   EVIGRID_SOAK=1 [EVIGRID_SOAK_SECONDS=300] [EVIGRID_SOAK_LOG=DIR] ctest -L soak --output-on-failure
// (EVIGRID_SOAK_LOG: e.g. the default simulated drive, `evigrid sim --out DIR`; default: a small log.)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <unistd.h>

#include <gtest/gtest.h>

#include "drivers/replay/replay_driver.hpp"
#include "drivers/replay/robotcar_reader.hpp"
#include "small_log.hpp"
#include "tools/run/replay_mapping.hpp"

namespace evigrid::cli {
namespace {

using namespace test;
namespace rp = drivers::replay;

double rss_mib() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

/// Publishes the log's merged schedule once, every stamp shifted by `offset`. False on shutdown.
bool publish_loop(rp::RobotcarLog& log, const std::vector<rp::ReplayItem>& schedule, const SensorPublishers& pubs,
                  Micros offset) {
  for (const rp::ReplayItem& it : schedule) {
    switch (it.stream) {
      case rp::ReplayStream::kIns: {
        InsPose* m = pubs.ins->acquire();
        if (m == nullptr) return false;
        *m = log.ins()[it.index];
        m->stamp += offset;
        pubs.ins->publish(m);
        break;
      }
      case rp::ReplayStream::kLdmrs: {
        LaserScan* m = pubs.laser->acquire();
        if (m == nullptr) return false;
        if (log.read_ldmrs(it.index, *m) != rp::ReadStatus::kOk) {
          pubs.laser->discard(m);
          break;
        }
        m->stamp += offset;
        m->start += offset;
        m->end += offset;
        pubs.laser->publish(m);
        break;
      }
      case rp::ReplayStream::kStereo: {
        StereoPair* m = pubs.stereo->acquire();
        if (m == nullptr) return false;
        if (log.read_stereo(it.index, *m) != rp::ReadStatus::kOk) {
          pubs.stereo->discard(m);
          break;
        }
        m->stamp += offset;
        pubs.stereo->publish(m);
        break;
      }
      case rp::ReplayStream::kOdometry:
        break;  // the schedule is made without odometry
    }
  }
  return true;
}

TEST(Soak, LoopedReplayKeepsResidentMemoryFlat) {
  const char* on = std::getenv("EVIGRID_SOAK");
  if (on == nullptr || std::string(on) != "1") GTEST_SKIP() << "soak test: set EVIGRID_SOAK=1 to run it";
  const char* secs_env = std::getenv("EVIGRID_SOAK_SECONDS");
  const double seconds = secs_env != nullptr ? std::atof(secs_env) : 300.0;
  const char* log_env = std::getenv("EVIGRID_SOAK_LOG");
  config::Config cfg = log_env != nullptr ? config::default_config() : small_config();
  const fs::path log_dir = log_env != nullptr ? fs::path(log_env) : write_log(fs::temp_directory_path() / "evigrid_soak_log");
  rp::RobotcarLog::Options lo;
  lo.stereo_format = log_env != nullptr ? cfg.replay.stereo_format : PixelFormat::kMono8;
  rp::RobotcarLog log = rp::RobotcarLog::open(log_dir, lo);
  const std::vector<rp::ReplayItem> schedule = rp::merge_streams(log, {});
  ASSERT_FALSE(schedule.empty());
  const Micros length = schedule.back().stamp - schedule.front().stamp + Micros{20'000};

  const fs::path out = fs::temp_directory_path() / "evigrid_soak_out";
  MappingSession session(cfg, pipeline::Mode::kReplay, sensors_from_calibration(log.calibration(), cfg.stereo), out);
  session.start();
  pipeline::Pipeline& p = session.pipeline();
  std::atomic<int> loops{0};
  std::thread driver([&] {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
      if (!publish_loop(log, schedule, p.publishers(), length * loops.load())) break;
      ++loops;
    }
    p.end_of_input();
  });
  std::atomic<bool> done{false};
  double after_first_loop = 0.0, peak_later = 0.0;
  std::thread monitor([&] {
    const auto t0 = std::chrono::steady_clock::now();
    while (!done.load()) {
      const double rss = rss_mib();
      const int l = loops.load();
      std::printf("soak: t=%6.1f s  loops=%4d  units=%8llu  rss=%8.1f MiB\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), l,
                  static_cast<unsigned long long>(p.counters().units), rss);
      std::fflush(stdout);
      if (l >= 1 && after_first_loop == 0.0) after_first_loop = rss;
      if (l >= 2) peak_later = std::max(peak_later, rss);
      for (int i = 0; i < 100 && !done.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  p.wait();
  driver.join();
  done = true;
  monitor.join();
  session.finish();
  std::printf("soak: %d loops, rss after the first loop %.1f MiB, peak later %.1f MiB\n", loops.load(),
              after_first_loop, peak_later);
  ASSERT_GE(loops.load(), 3) << "too short to judge: raise EVIGRID_SOAK_SECONDS";
  EXPECT_LT(peak_later, after_first_loop * 1.10 + 8.0) << "resident memory grows while the same area is driven";
}

}  // namespace
}  // namespace evigrid::cli
