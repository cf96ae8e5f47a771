// A small SVG writer for `innik plot`: a document of lines, polylines,
// circles and text, and axes that map data coordinates to the picture with
// ticks, grid, labels and a legend. Enough for the project's figures without
// a plotting dependency; the output is plain SVG 1.1 that browsers and
// rsvg-convert render.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace innik::cli {

// Presentation of one element. Colours are SVG colour strings ("#1f77b4").
struct SvgStyle {
  std::string stroke = "none";
  std::string fill = "none";
  double stroke_width = 1;
  double opacity = 1;     // of the whole element
  std::string dash;       // stroke-dasharray, e.g. "5 3"; empty: solid
  std::string css_class;  // class attribute, so tests can count elements
};

// A line in `colour`, `width` pixels wide; a shape filled with `colour`.
SvgStyle stroked(const std::string& colour, double width = 1);
SvgStyle filled(const std::string& colour);

struct TextStyle {
  double size = 12;
  std::string anchor = "start";  // start, middle or end
  std::string fill = "#222";
  bool bold = false;
  double rotate = 0;  // degrees, about the anchor point
};

class Svg {
 public:
  // The picture's size in pixels; y grows downwards, as in SVG.
  Svg(double width, double height);

  void line(double x1, double y1, double x2, double y2, const SvgStyle& style);
  void polyline(const std::vector<Eigen::Vector2d>& points, const SvgStyle& style);
  void circle(double cx, double cy, double r, const SvgStyle& style);
  void rect(double x, double y, double w, double h, const SvgStyle& style);
  void text(double x, double y, const std::string& text, const TextStyle& style = {});

  // Everything drawn until end_clip() is clipped to the rectangle.
  void begin_clip(double x, double y, double w, double h);
  void end_clip();

  double width() const { return width_; }
  double height() const { return height_; }
  // The whole document (XML declaration, <svg>, elements, </svg>).
  std::string str() const;

 private:
  void element(const std::string& tag, const std::string& geometry, const SvgStyle& style);
  double width_, height_;
  std::string body_;
  int clips_ = 0, open_clips_ = 0;
};

// A rectangle of the picture (pixel box) showing the data range
// [x0, x1] × [y0, y1], y upwards; optionally logarithmic in y.
class Axes {
 public:
  Axes(Svg& svg, double left, double top, double width, double height);

  // Throws std::invalid_argument naming the axis when a range is empty, not
  // finite, or (log_y) not positive.
  void set_range(double x0, double x1, double y0, double y1, bool log_y = false);
  // Widens one of the ranges so that a data unit has the same length on
  // both axes (arms and covariance ellipses keep their shapes).
  void equal_aspect();

  // Data -> pixel.
  Eigen::Vector2d px(double x, double y) const;
  Eigen::Vector2d px(const Eigen::Vector2d& p) const { return px(p.x(), p.y()); }

  // Frame, grid, tick labels, axis labels and the title above the box.
  void draw_frame(const std::string& title, const std::string& x_label, const std::string& y_label);
  // Data polyline; non-finite points (and, with log_y, values <= 0) break it
  // into pieces.
  void plot(const std::vector<Eigen::Vector2d>& points, const SvgStyle& style);
  // A marker (circle of r pixels) at a data point.
  void marker(const Eigen::Vector2d& p, double r, const SvgStyle& style);
  // Clip the data drawn between these to the box.
  void begin_data();
  void end_data();

  // A legend in the box's top-right corner: each entry a short line in its
  // style (or a marker when marker is true) and its label.
  struct LegendEntry {
    std::string label;
    SvgStyle style;
    bool marker = false;
  };
  void legend(const std::vector<LegendEntry>& entries);

  double left() const { return left_; }
  double top() const { return top_; }
  double width() const { return width_; }
  double height() const { return height_; }

 private:
  double ty(double y) const;  // the y value on the axis' scale (log10 when log_y)
  Svg& svg_;
  double left_, top_, width_, height_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  bool log_y_ = false;
};

// A boxed legend with its top-left corner at (x, y), one entry a row, and
// its width; a legend in one row without a box, centred vertically on y.
double legend_width(const std::vector<Axes::LegendEntry>& entries);
void draw_legend(Svg& svg, double x, double y, const std::vector<Axes::LegendEntry>& entries);
void draw_row_legend(Svg& svg, double x, double y, const std::vector<Axes::LegendEntry>& entries);

// Running minimum and maximum of data, for axis ranges.
struct DataRange {
  double lo = 0, hi = 0;
  bool empty = true;
  void add(double v);  // non-finite values are ignored
  // lo - f·span, hi + f·span (a unit range around a single value).
  std::pair<double, double> padded(double fraction) const;
};

// Tick positions: about `target` round numbers (1, 2, 5 × 10^k) in [lo, hi];
// log_ticks: powers of ten (and 2, 3, 5, 7 × 10^k over short spans).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
std::vector<double> log_ticks(double lo, double hi);

// The categorical palette of the figures (colour-blind safe).
const std::string& palette(int i);

// XML-escapes text for element content and attribute values.
std::string xml_escape(const std::string& text);

}  // namespace innik::cli
