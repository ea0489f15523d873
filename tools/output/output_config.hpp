// The `output` config section: what a mapping run writes for people besides OUT/map/ and
// trajectory.csv (frame images, the video, metrics, the persistent map file). README "Outputs".
#pragma once

namespace evigrid::output {

struct OutputConfig {
  int every_n_frames = 5;             // a frame image (and video frame) every N frame units; 0: none
  bool side_by_side = true;           // the left camera image beside the grids in frame images
  bool video = true;                  // OUT/drive.avi (MJPG) of the frame images
  double video_fps = 10.0;            // [frames/s] of the video
  double window_half_extent_m = 30.0; // [m] half side of the life-long window around the vehicle
  int panel_px = 240;                 // [px] side of each grid panel in a frame image
  bool metrics = true;                // OUT/metrics.csv and the plots
  double map_save_interval_s = 60.0;  // [s of log time] between saves of OUT/map.evigmap; 0: only at the end
};

}  // namespace evigrid::output
