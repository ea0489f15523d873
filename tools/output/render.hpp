// Pictures of grids for people: the local grids (vehicle frame, forward up), the life-long map
// around the vehicle and over the whole drive (north up), in the paper's colours.
//
// Mass grids: each pixel mixes green for m(F), red for m(O) and grey for m(Ω) (BGR = 255·(m(Ω)/2,
// m(F) + m(Ω)/2, m(O) + m(Ω)/2)): unknown is mid grey, free green, occupied red, conflict m(∅) dark.
// Life-long states: black U, green CF, grey CU, red CO, blue FO; the trajectory yellow.
// Orientation: a local grid's x (forward) and the world's x (north) point up; y (right / east)
// points right. One pixel per cell unless a scale is given.
#pragma once

#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evigrid/geometry.hpp"
#include "evigrid/global_map.hpp"
#include "evigrid/grid.hpp"
#include "evigrid/lifelong.hpp"

namespace evigrid::output {

/// BGR colours of the life-long states, indexed by the stored state (0 U … 4 FO).
inline const cv::Vec3b kStateColours[5] = {
    {0, 0, 0},        // U: black
    {0, 200, 0},      // CF: green
    {128, 128, 128},  // CU: grey
    {0, 0, 255},      // CO: red
    {255, 0, 0},      // FO: blue
};
inline const cv::Vec3b kTrajectoryColour{0, 255, 255};  // yellow

/// The colour of one BBA as described above.
cv::Vec3b mass_colour(const Bba& m);

/// A local (vehicle-frame) mass grid, forward up. `out` is reused when it has the right size.
void render_local_grid(const EvidenceGrid& grid, cv::Mat& out);

/// A window of the world: `cells_x` × `cells_y` world cells from world cell `min_cell` (north up).
struct WorldWindow {
  WorldCell min_cell;
  int cells_x = 0;  // along north (image rows, upward)
  int cells_y = 0;  // along east (image columns)
};

/// The window centred on a world point [m] with the given half extent [m].
WorldWindow window_around(const GlobalMapParams& tiling, double x_m, double y_m, double half_extent_m);
/// The window covering every tile of the map.
WorldWindow window_of_map(const GlobalMap& map);

/// Life-long states over a window (timeouts applied on read).
void render_lifelong(const LifelongLayer& layer, const LifelongParams& params, const WorldWindow& w, cv::Mat& out);
/// One layer of the global map's masses over a window.
void render_global_masses(const GlobalMap& map, MapLayer layer, const WorldWindow& w, cv::Mat& out);

/// Draws a polyline of world positions [m] (x north, y east) onto an image of window `w`.
void draw_trajectory(cv::Mat& image, const GlobalMapParams& tiling, const WorldWindow& w,
                     std::span<const Pose2> trajectory, int thickness = 1);

/// Grey (or demosaiced) camera image resized to `height` rows, as BGR, for side-by-side views.
void camera_view(const cv::Mat& image_8u, int bayer_code, int height, cv::Mat& out);

}  // namespace evigrid::output
