// The stereo model on the simulator's own rendering (tools/sim, a z-buffer renderer with its own
// textures, noise and Bayer mosaic): the ground line gives the simulated camera height, the box
// scenario's box lands in its cells, the empty road gives no occupied cell.
#include <cmath>

#include <gtest/gtest.h>

#include "evigrid/stereo_processor.hpp"
#include "tests/stereo/stereo_test_scene.hpp"
#include "tools/sim/render.hpp"
#include "tools/sim/scene.hpp"

namespace evigrid {
namespace {

StereoParams params_for(const sim::Scene& s) {
  StereoParams p;
  const sim::StereoModel& m = s.calib.stereo_model;
  p.camera.width = m.width;
  p.camera.height = m.height;
  p.camera.f_px = m.fx_px;
  p.camera.cx_px = m.cx_px;
  p.camera.cy_px = m.cy_px;
  p.camera.baseline_m = m.baseline_m;
  p.camera.nominal_height_m = s.ego.camera_height_m;
  p.camera.nominal_pitch_rad = s.ego.pitch_rad;
  return p;
}

GridGeometry local_geometry() { return test::test_local_geometry(); }

struct SimRun {
  StereoFrameStats stats;
  EvidenceGrid sg{local_geometry()};
  std::vector<float> c_total;
};

SimRun run_scenario(const std::string& name, double distance_m) {
  sim::ScenarioParams sp;
  sp.distance_m = distance_m;
  const sim::Scene s = sim::make_scenario(name, 11, sp);
  sim::Rng rng(11);
  const StereoPair pair = sim::render_stereo(s, s.start + Micros(500000), rng);
  StereoProcessor proc(params_for(s));
  SimRun r;
  r.stats = proc.process(pair, r.sg);
  r.c_total.assign(proc.c_total().begin(), proc.c_total().end());
  return r;
}

TEST(StereoOnSimulator, GroundLineGivesTheSimulatedCameraHeight) {
  const SimRun r = run_scenario("empty", 0.0);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  EXPECT_EQ(r.stats.ground.source, GroundSource::kFitted);
  EXPECT_NEAR(r.stats.ground.height_m, sim::make_scenario("empty", 11).ego.camera_height_m, 0.1);
  EXPECT_NEAR(r.stats.ground.pitch_rad, 0.0, 0.01);
  EXPECT_EQ(r.stats.occupied_cells, 0);  // flat empty road
}

TEST(StereoOnSimulator, BoxAt20mLandsWithinTwoCells) {
  const SimRun r = run_scenario("box", 20.0);
  ASSERT_EQ(r.stats.status, StereoStatus::kOk);
  const GridGeometry& g = r.sg.geometry();
  const int iy = g.cell_of(0.0, 0.0)->iy;
  int best_ix = -1;
  float best = 0.0F;
  for (int ix = 0; ix < g.width; ++ix) {
    const float c = r.c_total[g.index(CellIndex{ix, iy})];
    if (c > best) {
      best = c;
      best_ix = ix;
    }
  }
  ASSERT_GE(best_ix, 0);
  EXPECT_GT(r.sg.at(CellIndex{best_ix, iy}).occ, 0.5F);
  EXPECT_LE(std::abs(best_ix - g.cell_of(20.0, 0.0)->ix), 2);
}

}  // namespace
}  // namespace evigrid
