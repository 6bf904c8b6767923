#include "agent/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace agent {

namespace {

// 5x7 glyphs, rows top to bottom; unknown characters draw as blanks.
struct Glyph {
  char c;
  const char* rows[7];
};
// clang-format off
const Glyph kFont[] = {
  {'0', {" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "}},
  {'1', {"  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
  {'2', {" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"}},
  {'3', {"#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "}},
  {'4', {"   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "}},
  {'5', {"#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "}},
  {'6', {"  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "}},
  {'7', {"#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "}},
  {'8', {" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "}},
  {'9', {" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "}},
  {'a', {"     ", "     ", " ### ", "    #", " ####", "#   #", " ####"}},
  {'b', {"#    ", "#    ", "# ## ", "##  #", "#   #", "#   #", "#### "}},
  {'c', {"     ", "     ", " ### ", "#    ", "#    ", "#   #", " ### "}},
  {'d', {"    #", "    #", " ## #", "#  ##", "#   #", "#   #", " ####"}},
  {'e', {"     ", "     ", " ### ", "#   #", "#####", "#    ", " ### "}},
  {'f', {"  ## ", " #  #", " #   ", "###  ", " #   ", " #   ", " #   "}},
  {'g', {"     ", " ####", "#   #", "#   #", " ####", "    #", " ### "}},
  {'h', {"#    ", "#    ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
  {'i', {"  #  ", "     ", " ##  ", "  #  ", "  #  ", "  #  ", " ### "}},
  {'j', {"   # ", "     ", "  ## ", "   # ", "   # ", "#  # ", " ##  "}},
  {'k', {"#    ", "#    ", "#  # ", "# #  ", "##   ", "# #  ", "#  # "}},
  {'l', {" ##  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
  {'m', {"     ", "     ", "## # ", "# # #", "# # #", "#   #", "#   #"}},
  {'n', {"     ", "     ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
  {'o', {"     ", "     ", " ### ", "#   #", "#   #", "#   #", " ### "}},
  {'p', {"     ", "     ", "#### ", "#   #", "#### ", "#    ", "#    "}},
  {'q', {"     ", "     ", " ## #", "#  ##", " ####", "    #", "    #"}},
  {'r', {"     ", "     ", "# ## ", "##  #", "#    ", "#    ", "#    "}},
  {'s', {"     ", "     ", " ### ", "#    ", " ### ", "    #", "#### "}},
  {'t', {" #   ", " #   ", "###  ", " #   ", " #   ", " #  #", "  ## "}},
  {'u', {"     ", "     ", "#   #", "#   #", "#   #", "#  ##", " ## #"}},
  {'v', {"     ", "     ", "#   #", "#   #", "#   #", " # # ", "  #  "}},
  {'w', {"     ", "     ", "#   #", "#   #", "# # #", "# # #", " # # "}},
  {'x', {"     ", "     ", "#   #", " # # ", "  #  ", " # # ", "#   #"}},
  {'y', {"     ", "     ", "#   #", "#   #", " ####", "    #", " ### "}},
  {'z', {"     ", "     ", "#####", "   # ", "  #  ", " #   ", "#####"}},
  {'-', {"     ", "     ", "     ", "#####", "     ", "     ", "     "}},
  {'.', {"     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "}},
  {'%', {"##   ", "##  #", "   # ", "  #  ", " #   ", "#  ##", "   ##"}},
  {'(', {"   # ", "  #  ", " #   ", " #   ", " #   ", "  #  ", "   # "}},
  {')', {" #   ", "  #  ", "   # ", "   # ", "   # ", "  #  ", " #   "}},
  {'/', {"     ", "    #", "   # ", "  #  ", " #   ", "#    ", "     "}},
  {'+', {"     ", "  #  ", "  #  ", "#####", "  #  ", "  #  ", "     "}},
  {',', {"     ", "     ", "     ", "     ", " ##  ", "  #  ", " #   "}},
};
// clang-format on

const unsigned char kColors[][3] = {
    {214, 39, 40},   {127, 127, 127}, {31, 119, 180}, {44, 160, 44},   {0, 0, 0},
    {148, 103, 189}, {255, 127, 14},  {140, 86, 75},  {227, 119, 194}, {23, 190, 207},
};
constexpr int kNumColors = sizeof kColors / sizeof kColors[0];

struct Canvas {
  int w, h;
  std::vector<std::uint8_t> px;
  void set(int x, int y, const unsigned char* c, double alpha = 1.0) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::uint8_t* p = &px[(static_cast<std::size_t>(y) * w + x) * 3];
    for (int k = 0; k < 3; ++k)
      p[k] = static_cast<std::uint8_t>(p[k] * (1.0 - alpha) + c[k] * alpha + 0.5);
  }
  void line(double x0, double y0, double x1, double y1, const unsigned char* c, int thick) {
    const int n = static_cast<int>(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
    for (int i = 0; i <= n; ++i) {
      const double t = static_cast<double>(i) / n;
      const int x = static_cast<int>(x0 + (x1 - x0) * t + 0.5);
      const int y = static_cast<int>(y0 + (y1 - y0) * t + 0.5);
      for (int dy = -(thick / 2); dy <= thick / 2; ++dy)
        for (int dx = -(thick / 2); dx <= thick / 2; ++dx) set(x + dx, y + dy, c);
    }
  }
  void text(int x, int y, const std::string& s, const unsigned char* c) {
    for (char ch : s) {
      if (ch >= 'A' && ch <= 'Z') ch = static_cast<char>(ch - 'A' + 'a');
      for (const Glyph& g : kFont) {
        if (g.c != ch) continue;
        for (int r = 0; r < 7; ++r)
          for (int k = 0; k < 5; ++k)
            if (g.rows[r][k] == '#') set(x + k, y + r, c);
      }
      x += 6;
    }
  }
};

struct Frame {
  int left = 60, right, top = 30, bottom;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  double px(double x) const { return left + (x - x_min) / (x_max - x_min) * (right - left); }
  double py(double y) const { return bottom - (y - y_min) / (y_max - y_min) * (bottom - top); }
};

Frame frame_for(const Plot& p, int width, int height) {
  Frame f;
  f.right = width - 190;
  f.bottom = height - 45;
  f.y_min = p.y_min;
  f.y_max = p.y_max;
  f.x_max = 1;
  for (const Series& s : p.series)
    for (double x : s.x) f.x_max = std::max(f.x_max, x);
  return f;
}

std::string tick_label(double x) {
  char b[32];
  if (x >= 1000)
    std::snprintf(b, sizeof b, "%gk", x / 1000.0);
  else
    std::snprintf(b, sizeof b, "%g", x);
  return b;
}

}  // namespace

std::vector<std::uint8_t> render_plot(const Plot& p, int width, int height) {
  Canvas cv{width, height,
            std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3, 255)};
  const Frame f = frame_for(p, width, height);
  const unsigned char grid[3] = {225, 225, 225}, axis[3] = {0, 0, 0};
  // grid and y ticks every 0.25 (success rates)
  for (int i = 0; i <= 4; ++i) {
    const double y = f.y_min + (f.y_max - f.y_min) * i / 4.0;
    cv.line(f.left, f.py(y), f.right, f.py(y), grid, 1);
    char b[16];
    std::snprintf(b, sizeof b, "%g", y);
    cv.text(f.left - 8 - 6 * static_cast<int>(std::string(b).size()), static_cast<int>(f.py(y)) - 3,
            b, axis);
  }
  for (int i = 0; i <= 4; ++i) {
    const double x = f.x_max * i / 4.0;
    cv.line(f.px(x), f.bottom, f.px(x), f.bottom + 4, axis, 1);
    const std::string t = tick_label(x);
    cv.text(static_cast<int>(f.px(x)) - 3 * static_cast<int>(t.size()), f.bottom + 8, t, axis);
  }
  cv.line(f.left, f.top, f.left, f.bottom, axis, 1);
  cv.line(f.left, f.bottom, f.right, f.bottom, axis, 1);
  cv.text(f.left, 10, p.title, axis);
  cv.text((f.left + f.right) / 2 - 3 * static_cast<int>(p.x_label.size()), height - 18, p.x_label,
          axis);
  cv.text(4, f.top - 14, p.y_label, axis);
  // bands, then lines, then the legend
  for (std::size_t s = 0; s < p.series.size(); ++s) {
    const Series& se = p.series[s];
    const unsigned char* c = kColors[(se.color >= 0 ? se.color : static_cast<int>(s)) % kNumColors];
    if (se.se.size() == se.y.size())
      for (std::size_t i = 0; i + 1 < se.x.size(); ++i)
        for (int x = static_cast<int>(f.px(se.x[i])); x <= static_cast<int>(f.px(se.x[i + 1]));
             ++x) {
          const double t = (x - f.px(se.x[i])) / std::max(1e-9, f.px(se.x[i + 1]) - f.px(se.x[i]));
          const double y = se.y[i] + (se.y[i + 1] - se.y[i]) * t;
          const double e = se.se[i] + (se.se[i + 1] - se.se[i]) * t;
          for (int yy = static_cast<int>(f.py(std::min(f.y_max, y + e)));
               yy <= static_cast<int>(f.py(std::max(f.y_min, y - e))); ++yy)
            cv.set(x, yy, c, 0.15);
        }
  }
  for (std::size_t s = 0; s < p.series.size(); ++s) {
    const Series& se = p.series[s];
    const unsigned char* c = kColors[(se.color >= 0 ? se.color : static_cast<int>(s)) % kNumColors];
    for (std::size_t i = 0; i + 1 < se.x.size(); ++i)
      cv.line(f.px(se.x[i]), f.py(se.y[i]), f.px(se.x[i + 1]), f.py(se.y[i + 1]), c, 3);
    if (se.x.size() == 1)
      cv.line(f.px(se.x[0]) - 2, f.py(se.y[0]), f.px(se.x[0]) + 2, f.py(se.y[0]), c, 3);
    const int ly = f.top + 14 * static_cast<int>(s);
    cv.line(f.right + 15, ly + 3, f.right + 35, ly + 3, c, 3);
    cv.text(f.right + 42, ly, se.label, axis);
  }
  return cv.px;
}

std::string plot_svg(const Plot& p, int width, int height) {
  const Frame f = frame_for(p, width, height);
  std::string o;
  char b[512];
  std::snprintf(b, sizeof b,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
                "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%%\" "
                "height=\"100%%\" fill=\"white\"/>\n",
                width, height);
  o += b;
  for (int i = 0; i <= 4; ++i) {
    const double y = f.y_min + (f.y_max - f.y_min) * i / 4.0;
    std::snprintf(b, sizeof b,
                  "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#e1e1e1\"/>"
                  "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n",
                  f.left, f.py(y), f.right, f.py(y), f.left - 6, f.py(y) + 4, y);
    o += b;
    const double x = f.x_max * i / 4.0;
    std::snprintf(b, sizeof b, "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%s</text>\n",
                  f.px(x), f.bottom + 16, tick_label(x).c_str());
    o += b;
  }
  std::snprintf(b, sizeof b,
                "<path d=\"M%d %d V%d H%d\" fill=\"none\" stroke=\"black\"/>\n"
                "<text x=\"%d\" y=\"18\" font-size=\"14\">%s</text>\n"
                "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">%s</text>\n"
                "<text x=\"4\" y=\"%d\">%s</text>\n",
                f.left, f.top, f.bottom, f.right, f.left, p.title.c_str(), (f.left + f.right) / 2,
                height - 10, p.x_label.c_str(), f.top - 8, p.y_label.c_str());
  o += b;
  for (std::size_t s = 0; s < p.series.size(); ++s) {
    const Series& se = p.series[s];
    const unsigned char* c = kColors[(se.color >= 0 ? se.color : static_cast<int>(s)) % kNumColors];
    char color[16];
    std::snprintf(color, sizeof color, "#%02x%02x%02x", c[0], c[1], c[2]);
    if (se.se.size() == se.y.size() && !se.x.empty()) {
      o += "<path fill=\"" + std::string(color) + "\" fill-opacity=\"0.15\" stroke=\"none\" d=\"";
      for (std::size_t i = 0; i < se.x.size(); ++i) {
        std::snprintf(b, sizeof b, "%s%.1f %.1f ", i == 0 ? "M" : "L", f.px(se.x[i]),
                      f.py(std::min(f.y_max, se.y[i] + se.se[i])));
        o += b;
      }
      for (std::size_t i = se.x.size(); i-- > 0;) {
        std::snprintf(b, sizeof b, "L%.1f %.1f ", f.px(se.x[i]),
                      f.py(std::max(f.y_min, se.y[i] - se.se[i])));
        o += b;
      }
      o += "Z\"/>\n";
    }
    o += "<polyline fill=\"none\" stroke-width=\"2.5\" stroke=\"" + std::string(color) +
         "\" points=\"";
    for (std::size_t i = 0; i < se.x.size(); ++i) {
      std::snprintf(b, sizeof b, "%.1f,%.1f ", f.px(se.x[i]), f.py(se.y[i]));
      o += b;
    }
    o += "\"/>\n";
    const int ly = f.top + 16 * static_cast<int>(s);
    std::snprintf(b, sizeof b,
                  "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"%s\" stroke-width=\"3\"/>"
                  "<text x=\"%d\" y=\"%d\">%s</text>\n",
                  f.right + 15, ly, f.right + 35, ly, color, f.right + 42, ly + 4,
                  se.label.c_str());
    o += b;
  }
  o += "</svg>\n";
  return o;
}

}  // namespace agent
