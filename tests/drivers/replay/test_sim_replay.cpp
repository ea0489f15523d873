// The simulator's log through the replay reading pass (what `evigrid sim` then `evigrid replay` do):
// every stream complete and clean, every sensor frame has a pose inside the INS record.
#include <gtest/gtest.h>

#include "drivers/replay/replay_config.hpp"
#include "evigrid/pose_track.hpp"
#include "tests/drivers/replay/log_fixture.hpp"
#include "tools/replay_pass.hpp"
#include "tools/sim/simulate.hpp"

namespace evigrid::drivers::replay {
namespace {
using evigrid::testing::TempDir;

TEST(SimReplay, ASimulatedDriveReplaysCompletelyWithAPoseForEveryFrame) {
  TempDir dir("sim_replay");
  sim::SimOptions so;
  so.scenario = "urban";
  so.duration_s = 2.0;
  so.image_width = 320;
  so.image_height = 240;
  const sim::SimSummary sum = sim::write_simulation(sim::scene_from_options(so), dir.path, 1);

  RobotcarLog log = RobotcarLog::open(dir.path);
  EXPECT_TRUE(log.diagnostics().empty()) << log.diagnostics().front();
  const cli::ReplayPassResult r = cli::run_reading_pass(log, {}, nullptr, false);
  EXPECT_EQ(r.counts[ReplayStream::kLdmrs].published, sum.ldmrs_scans);
  EXPECT_EQ(r.counts[ReplayStream::kStereo].published, sum.stereo_pairs);
  EXPECT_EQ(r.counts[ReplayStream::kIns].published, sum.ins_rows);
  EXPECT_NEAR(static_cast<double>(sum.ldmrs_scans), 2.0 * 12.5, 2.0);
  EXPECT_NEAR(static_cast<double>(sum.stereo_pairs), 2.0 * 16.0, 2.0);
  EXPECT_NEAR(static_cast<double>(sum.ins_rows), 2.0 * 50.0, 3.0);
  for (const ReplayStream s : {ReplayStream::kIns, ReplayStream::kLdmrs, ReplayStream::kStereo}) {
    EXPECT_EQ(r.counts[s].skipped_missing + r.counts[s].skipped_bad, 0U) << to_string(s);
  }

  PoseTrack track({}, log.calibration().T_vehicle_ins);
  for (const InsPose& p : log.ins()) ASSERT_EQ(track.add(p), PoseTrack::AddResult::kAdded);
  EXPECT_EQ(track.origin()->northing_m, std::floor(log.ins().front().northing_m / 1000.0) * 1000.0);
  const Timestamp first_ins = log.ins().front().stamp;
  const Timestamp last_ins = log.ins().back().stamp;
  int with_pose = 0;
  for (const auto* stamps : {&log.ldmrs_stamps(), &log.stereo_stamps()}) {
    for (const Timestamp t : *stamps) {
      if (t < first_ins || t > last_ins) continue;
      const PoseLookup v = track.vehicle_pose(t);
      EXPECT_TRUE(v.ok()) << to_string(v.status);
      // Millimetre precision: the local coordinates stay within a few kilometres.
      EXPECT_LT(v.pose.translation().head<2>().norm(), 3000.0);
      ++with_pose;
    }
  }
  EXPECT_GT(with_pose, 50);
}

}  // namespace
}  // namespace evigrid::drivers::replay
