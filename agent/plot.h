// Line plots into an RGB buffer (for PNG) and the same plot as SVG text: one line per
// series with a shaded standard-error band, axes, ticks and a legend (5x7 bitmap font).
//
//   agent::Plot p;  p.title = "fill-cup";  p.x_label = "frames";  p.y_label = "success";
//   p.series.push_back({"load", {0, 25000}, {0.0, 0.4}, {0.0, 0.05}});
//   std::vector<std::uint8_t> rgb = agent::render_plot(p, 800, 500);   // 3 bytes / pixel
//   std::string svg = agent::plot_svg(p, 800, 500);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace agent {

struct Series {
  std::string label;
  std::vector<double> x, y, se;  // se may be empty
  int color = -1;                // palette index (-1: by position)
};

struct Plot {
  std::string title, x_label, y_label;
  double y_min = 0.0, y_max = 1.0;
  std::vector<Series> series;
};

std::vector<std::uint8_t> render_plot(const Plot& p, int width, int height);
std::string plot_svg(const Plot& p, int width, int height);

}  // namespace agent
