// The list of config sections, in file order. Add a section: declare its reader, call it here.
#include "tools/config/sections.hpp"

namespace evigrid::config {

void read_sections(ConfigNode& root, Config& cfg) {
  read_ldmrs(root.child("ldmrs"), cfg.ldmrs);
  read_record(root.child("record"), cfg.record);
  read_camera(root.child("camera"), cfg.camera);
  read_can(root.child("can"), cfg.can);
  read_stereo(root.child("stereo"), cfg.stereo);
  read_replay(root.child("replay"), cfg.replay);
  read_poses(root.child("poses"), cfg.poses);
  read_eval(root.child("eval"), cfg.eval);
  read_pipeline(root.child("pipeline"), cfg.pipeline);
  read_grid(root.child("grid"), cfg.grid);
  read_laser(root.child("laser"), cfg.laser);
  read_fusion(root.child("fusion"), cfg.fusion);
  read_temporal(root.child("temporal"), cfg.temporal);
  read_lifelong(root.child("lifelong"), cfg.lifelong);
  read_sim(root.child("sim"), cfg.sim);
  read_output(root.child("output"), cfg.output);
}

}  // namespace evigrid::config
