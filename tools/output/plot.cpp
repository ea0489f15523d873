// Line plots with OpenCV (see plot.hpp).
#include "tools/output/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace evigrid::output {

std::vector<double> nice_ticks(double lo, double hi, int count) {
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(1, count);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  const double first = std::floor(lo / step), last = std::ceil(hi / step - 1e-9);
  for (double k = first; k <= last; k += 1.0) ticks.push_back(k * step);
  return ticks;
}

namespace {

std::string tick_text(double v, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : std::min(6, static_cast<int>(std::ceil(-std::log10(step))));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

void draw_line_plot(cv::Mat& image, const cv::Rect& area, const std::string& title, const std::string& x_label,
                    std::span<const PlotSeries> series) {
  const cv::Scalar black(0, 0, 0), grid(220, 220, 220);
  cv::Mat canvas = image(area);
  canvas.setTo(cv::Scalar(255, 255, 255));
  const int left = 60, right = 15, top = 28, bottom = 42;
  const cv::Rect plot(left, top, area.width - left - right, area.height - top - bottom);

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  double x_last = 0.0;
  for (const PlotSeries& s : series) {
    for (const double v : s.y) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    if (!s.y.empty()) x_last = std::max(x_last, static_cast<double>(s.y.size() - 1) * s.x_step);
  }
  if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
  const double pad = std::max(1e-6, 0.05 * (hi - lo));
  std::vector<double> yt = nice_ticks(lo - pad, hi + pad, 5);
  const double y0 = yt.front(), y1 = std::max(yt.back(), y0 + 1e-9);
  const double x1 = std::max(1.0, x_last);
  std::vector<double> xt = nice_ticks(0.0, x1, 6);
  auto px = [&](double x, double y) {
    return cv::Point(plot.x + static_cast<int>(std::lround(x / x1 * plot.width)),
                     plot.y + plot.height - static_cast<int>(std::lround((y - y0) / (y1 - y0) * plot.height)));
  };
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double t : yt) {
    cv::line(canvas, px(0, t), px(x1, t), grid, 1);
    const std::string s = tick_text(t, ystep);
    cv::putText(canvas, s, cv::Point(4, px(0, t).y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.38, black, 1, cv::LINE_AA);
  }
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  for (const double t : xt) {
    if (t > x1 + 1e-9) continue;
    cv::line(canvas, px(t, y0), px(t, y0) + cv::Point(0, 4), black, 1);
    const std::string s = tick_text(t, xstep);
    cv::putText(canvas, s, px(t, y0) + cv::Point(-8, 16), cv::FONT_HERSHEY_SIMPLEX, 0.38, black, 1, cv::LINE_AA);
  }
  cv::rectangle(canvas, plot, black, 1);
  cv::putText(canvas, title, cv::Point(left, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  cv::putText(canvas, x_label, cv::Point(plot.x + plot.width / 2 - 20, area.height - 6), cv::FONT_HERSHEY_SIMPLEX,
              0.42, black, 1, cv::LINE_AA);

  std::vector<cv::Point> pts;
  for (const PlotSeries& s : series) {
    pts.clear();
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (std::isfinite(s.y[i])) pts.push_back(px(static_cast<double>(i) * s.x_step, s.y[i]));
    }
    if (pts.size() == 1) cv::circle(canvas, pts[0], 2, s.colour, -1);
    if (pts.size() > 1) cv::polylines(canvas, pts, false, s.colour, 2, cv::LINE_AA);
  }
  // Legend, top right inside the plot.
  int ly = plot.y + 14;
  for (const PlotSeries& s : series) {
    const int lx = plot.x + plot.width - 110;
    cv::line(canvas, cv::Point(lx, ly - 4), cv::Point(lx + 22, ly - 4), s.colour, 2);
    cv::putText(canvas, s.name, cv::Point(lx + 28, ly), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    ly += 16;
  }
}

}  // namespace evigrid::output
