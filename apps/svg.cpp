#include "svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "innik/core/one_line.hpp"

namespace innik::cli {
namespace {

// Coordinates to 0.01 px: plenty for a screen, and short files.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string points_attr(const std::vector<Eigen::Vector2d>& points) {
  std::string s;
  for (const Eigen::Vector2d& p : points) {
    if (!s.empty()) s += ' ';
    s += num(p.x()) + "," + num(p.y());
  }
  return s;
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  // Control characters are not allowed in XML and bytes that are not UTF-8
  // make the file unreadable: one_line writes both as visible escapes.
  for (char c : one_line(text)) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const std::string& palette(int i) {
  // Okabe & Ito's colour-blind-safe set.
  static const std::vector<std::string> colours = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                                   "#e69f00", "#56b4e9", "#000000"};
  return colours[static_cast<std::size_t>(i) % colours.size()];
}

SvgStyle stroked(const std::string& colour, double width) {
  SvgStyle s;
  s.stroke = colour;
  s.stroke_width = width;
  return s;
}

SvgStyle filled(const std::string& colour) {
  SvgStyle s;
  s.fill = colour;
  return s;
}

Svg::Svg(double width, double height) : width_(width), height_(height) {}

void Svg::element(const std::string& tag, const std::string& geometry, const SvgStyle& s) {
  body_ += "<" + tag + " " + geometry;
  if (!s.css_class.empty()) body_ += " class=\"" + xml_escape(s.css_class) + "\"";
  body_ += " stroke=\"" + xml_escape(s.stroke) + "\" fill=\"" + xml_escape(s.fill) + "\"";
  if (s.stroke != "none") body_ += " stroke-width=\"" + num(s.stroke_width) + "\"";
  if (s.opacity < 1) body_ += " opacity=\"" + num(s.opacity) + "\"";
  if (!s.dash.empty()) body_ += " stroke-dasharray=\"" + xml_escape(s.dash) + "\"";
  if (tag == "polyline") body_ += " stroke-linejoin=\"round\" stroke-linecap=\"round\"";
  body_ += "/>\n";
}

void Svg::line(double x1, double y1, double x2, double y2, const SvgStyle& style) {
  element(
      "line",
      "x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) + "\"",
      style);
}

void Svg::polyline(const std::vector<Eigen::Vector2d>& points, const SvgStyle& style) {
  if (points.size() < 2) return;
  element("polyline", "points=\"" + points_attr(points) + "\"", style);
}

void Svg::circle(double cx, double cy, double r, const SvgStyle& style) {
  element("circle", "cx=\"" + num(cx) + "\" cy=\"" + num(cy) + "\" r=\"" + num(r) + "\"", style);
}

void Svg::rect(double x, double y, double w, double h, const SvgStyle& style) {
  element("rect",
          "x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(w) + "\" height=\"" + num(h) +
              "\"",
          style);
}

void Svg::text(double x, double y, const std::string& text, const TextStyle& t) {
  body_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(t.size) +
           "\" text-anchor=\"" + t.anchor + "\" fill=\"" + xml_escape(t.fill) + "\"";
  if (t.bold) body_ += " font-weight=\"bold\"";
  if (t.rotate != 0) {
    body_ += " transform=\"rotate(" + num(t.rotate) + " " + num(x) + " " + num(y) + ")\"";
  }
  body_ += ">" + xml_escape(text) + "</text>\n";
}

void Svg::begin_clip(double x, double y, double w, double h) {
  const std::string id = "clip" + std::to_string(clips_++);
  body_ += "<clipPath id=\"" + id + "\"><rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" +
           num(w) + "\" height=\"" + num(h) + "\"/></clipPath>\n";
  body_ += "<g clip-path=\"url(#" + id + ")\">\n";
  ++open_clips_;
}

void Svg::end_clip() {
  if (open_clips_ == 0) throw std::logic_error("Svg::end_clip without begin_clip");
  body_ += "</g>\n";
  --open_clips_;
}

std::string Svg::str() const {
  if (open_clips_ != 0) throw std::logic_error("Svg::str with an unclosed clip group");
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
         num(width_) + "\" height=\"" + num(height_) + "\" viewBox=\"0 0 " + num(width_) + " " +
         num(height_) + "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n" +
         "<rect x=\"0\" y=\"0\" width=\"" + num(width_) + "\" height=\"" + num(height_) +
         "\" fill=\"white\"/>\n" + body_ + "</svg>\n";
}

void DataRange::add(double v) {
  if (!std::isfinite(v)) return;
  if (empty) {
    lo = hi = v;
    empty = false;
  } else {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
}

std::pair<double, double> DataRange::padded(double fraction) const {
  if (empty) return {0, 1};
  const double span = hi - lo;
  if (span <= 0) {
    const double half = std::max(0.5, std::abs(lo) * 0.5);
    return {lo - half, hi + half};
  }
  return {lo - fraction * span, hi + fraction * span};
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || target < 1) return ticks;
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    step = f * mag;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(hi > lo) || !(lo > 0)) return ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(lo)));
  const int k1 = static_cast<int>(std::ceil(std::log10(hi)));
  // Within about a decade 1, 2, 3, 5, 7 of each; within two 1, 2, 5; else 1.
  const double decades = std::log10(hi / lo);
  const std::vector<double> factors = decades <= 1.2   ? std::vector<double>{1, 2, 3, 5, 7}
                                      : decades <= 2.5 ? std::vector<double>{1, 2, 5}
                                                       : std::vector<double>{1};
  for (int k = k0; k <= k1; ++k) {
    for (double f : factors) {
      const double t = f * std::pow(10.0, k);
      if (t >= lo * (1 - 1e-9) && t <= hi * (1 + 1e-9)) ticks.push_back(t);
    }
  }
  return ticks;
}

Axes::Axes(Svg& svg, double left, double top, double width, double height)
    : svg_(svg), left_(left), top_(top), width_(width), height_(height) {}

void Axes::set_range(double x0, double x1, double y0, double y1, bool log_y) {
  if (!std::isfinite(x0) || !std::isfinite(x1) || !(x1 > x0)) {
    throw std::invalid_argument("x range: expected finite x0 < x1");
  }
  if (!std::isfinite(y0) || !std::isfinite(y1) || !(y1 > y0)) {
    throw std::invalid_argument("y range: expected finite y0 < y1");
  }
  if (log_y && !(y0 > 0)) throw std::invalid_argument("y range: a log axis needs y > 0");
  x0_ = x0;
  x1_ = x1;
  y0_ = y0;
  y1_ = y1;
  log_y_ = log_y;
}

void Axes::equal_aspect() {
  const double sx = width_ / (x1_ - x0_), sy = height_ / (ty(y1_) - ty(y0_));
  if (sx > sy) {  // x has room to spare: widen x
    const double mid = 0.5 * (x0_ + x1_), half = 0.5 * width_ / sy;
    x0_ = mid - half;
    x1_ = mid + half;
  } else {
    const double mid = 0.5 * (y0_ + y1_), half = 0.5 * height_ / sx;
    y0_ = mid - half;
    y1_ = mid + half;
  }
}

double Axes::ty(double y) const { return log_y_ ? std::log10(y) : y; }

Eigen::Vector2d Axes::px(double x, double y) const {
  const double u = (x - x0_) / (x1_ - x0_);
  const double v = (ty(y) - ty(y0_)) / (ty(y1_) - ty(y0_));
  return {left_ + u * width_, top_ + (1 - v) * height_};
}

void Axes::draw_frame(const std::string& title, const std::string& x_label,
                      const std::string& y_label) {
  const SvgStyle grid = stroked("#e3e3e3", 1);
  const SvgStyle tick = stroked("#444", 1);
  TextStyle small;
  small.size = 11;
  small.fill = "#444";
  for (double t : nice_ticks(x0_, x1_)) {
    const double x = px(t, y0_).x();
    svg_.line(x, top_, x, top_ + height_, grid);
    svg_.line(x, top_ + height_, x, top_ + height_ + 4, tick);
    TextStyle s = small;
    s.anchor = "middle";
    svg_.text(x, top_ + height_ + 16, tick_label(t), s);
  }
  const std::vector<double> yt = log_y_ ? log_ticks(y0_, y1_) : nice_ticks(y0_, y1_);
  for (double t : yt) {
    const double y = px(x0_, t).y();
    svg_.line(left_, y, left_ + width_, y, grid);
    svg_.line(left_ - 4, y, left_, y, tick);
    TextStyle s = small;
    s.anchor = "end";
    svg_.text(left_ - 6, y + 4, tick_label(t), s);
  }
  svg_.rect(left_, top_, width_, height_, stroked("#444", 1));
  TextStyle t;
  t.size = 13;
  t.bold = true;
  t.anchor = "middle";
  svg_.text(left_ + width_ / 2, top_ - 10, title, t);
  TextStyle l;
  l.anchor = "middle";
  svg_.text(left_ + width_ / 2, top_ + height_ + 34, x_label, l);
  l.rotate = -90;
  svg_.text(left_ - 46, top_ + height_ / 2, y_label, l);
}

void Axes::plot(const std::vector<Eigen::Vector2d>& points, const SvgStyle& style) {
  std::vector<Eigen::Vector2d> piece;
  auto flush = [&] {
    if (piece.size() >= 2) svg_.polyline(piece, style);
    piece.clear();
  };
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite() || (log_y_ && !(p.y() > 0))) {
      flush();
      continue;
    }
    piece.push_back(px(p));
  }
  flush();
}

void Axes::marker(const Eigen::Vector2d& p, double r, const SvgStyle& style) {
  if (!p.allFinite() || (log_y_ && !(p.y() > 0))) return;
  const Eigen::Vector2d q = px(p);
  svg_.circle(q.x(), q.y(), r, style);
}

void Axes::begin_data() { svg_.begin_clip(left_, top_, width_, height_); }
void Axes::end_data() { svg_.end_clip(); }

void Axes::legend(const std::vector<LegendEntry>& entries) {
  const double w = legend_width(entries);
  draw_legend(svg_, left_ + width_ - w - 8, top_ + 8, entries);
}

namespace {

constexpr double kLegendRow = 17;

// Text width estimate for 11 px sans-serif: ~0.6 em per character.
double label_width(const std::string& label) {
  std::size_t chars = 0;
  for (unsigned char c : label) chars += (c & 0xC0) != 0x80;  // UTF-8 code points
  return 6.6 * static_cast<double>(chars);
}

void legend_key(Svg& svg, double x, double cy, const Axes::LegendEntry& e) {
  SvgStyle s = e.style;
  s.css_class.clear();
  s.opacity = std::max(s.opacity, 0.8);
  if (e.marker) {
    svg.circle(x + 11, cy, 3.5, s);
  } else {
    svg.line(x, cy, x + 22, cy, s);
  }
  TextStyle t;
  t.size = 11;
  svg.text(x + 28, cy + 4, e.label, t);
}

}  // namespace

double legend_width(const std::vector<Axes::LegendEntry>& entries) {
  double longest = 0;
  for (const auto& e : entries) longest = std::max(longest, label_width(e.label));
  return 40 + longest;
}

void draw_legend(Svg& svg, double x, double y, const std::vector<Axes::LegendEntry>& entries) {
  if (entries.empty()) return;
  const double w = legend_width(entries), h = kLegendRow * entries.size() + 8;
  SvgStyle box = stroked("#bbb");
  box.fill = "white";
  box.opacity = 0.9;
  svg.rect(x, y, w, h, box);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    legend_key(svg, x + 6, y + 4 + kLegendRow * (static_cast<double>(i) + 0.5), entries[i]);
  }
}

void draw_row_legend(Svg& svg, double x, double y, const std::vector<Axes::LegendEntry>& entries) {
  for (const auto& e : entries) {
    legend_key(svg, x, y, e);
    x += 28 + label_width(e.label) + 24;
  }
}

}  // namespace innik::cli
