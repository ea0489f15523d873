// Line plots drawn with OpenCV alone (axes, ticks, labels, legend): the metric figures of a run
// (the seed's Figures 7–8, mean entropy and specificity per frame). White background, one colour
// per series; the y range is the data's range padded to "nice" tick steps.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace evigrid::output {

struct PlotSeries {
  std::string name;
  cv::Scalar colour;  // BGR
  std::vector<double> y;
  double x_step = 1.0;  // frames between consecutive values (y[i] is at x = i * x_step)
};

/// Draws one plot into the rectangle `area` of `image` (CV_8UC3): x = index of the value × x_step (frame).
void draw_line_plot(cv::Mat& image, const cv::Rect& area, const std::string& title, const std::string& x_label,
                    std::span<const PlotSeries> series);

/// "Nice" tick positions covering [lo, hi] (about `count` of them; 1, 2, 5 × 10^k steps).
std::vector<double> nice_ticks(double lo, double hi, int count);

}  // namespace evigrid::output
