// innik plot training: curves from the summaries in model files.
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "common.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/random_streams.hpp"
#include "innik/core/write_file.hpp"
#include "innik/eval/metrics.hpp"
#include "innik/solve/solver.hpp"
#include "innik/train/expost.hpp"
#include "plot_common.hpp"
#include "plot_kinds.hpp"
#include "svg.hpp"

namespace innik::cli {
namespace {

struct Curve {
  std::string label;
  std::vector<Eigen::Vector2d> train_loss, val_loss, val_rmse;
};

double positive_or_nan(double v) { return v > 0 && std::isfinite(v) ? v : std::nan(""); }

Curve curve_of(const std::string& path, const std::string& label, bool by_seconds) {
  const IkModel model = load_model(path);
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(model.provenance().summary_json);
  } catch (const std::exception& e) {
    throw FileError(path, std::string("its training summary is not JSON: ") + e.what());
  }
  if (!summary.contains("history") || !summary["history"].is_array() ||
      summary["history"].empty()) {
    throw FileError(path, "its summary holds no training history to plot");
  }
  Curve c;
  c.label = label;
  // Where training started: the baseline that the epochs improve on.
  const double initial = summary.value("initial_val_loss", -1.0);
  if (initial > 0) c.val_loss.emplace_back(0.0, initial);
  try {
    for (const auto& e : summary["history"]) {
      const double x = by_seconds ? e.at("seconds").get<double>() : e.at("epoch").get<double>();
      c.train_loss.emplace_back(x, positive_or_nan(e.at("train_loss").get<double>()));
      c.val_loss.emplace_back(x, positive_or_nan(e.at("val_loss").get<double>()));
      c.val_rmse.emplace_back(x, positive_or_nan(e.at("val_rmse").get<double>()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, std::string("its training history lacks a field: ") + e.what());
  }
  return c;
}

void draw_curves(Axes& ax, const std::vector<Curve>& curves, bool loss_panel, bool log_y,
                 const std::string& title, const std::string& x_label) {
  DataRange xr, yr;
  for (const Curve& c : curves) {
    for (const auto* series : {&c.train_loss, &c.val_loss, &c.val_rmse}) {
      const bool wanted = loss_panel ? series != &c.val_rmse : series == &c.val_rmse;
      if (!wanted) continue;
      for (const Eigen::Vector2d& p : *series) {
        xr.add(p.x());
        yr.add(p.y());
      }
    }
  }
  const auto [x0, x1] = xr.padded(0.03);
  if (log_y) {
    const double lo = yr.empty ? 1e-3 : yr.lo, hi = yr.empty ? 1 : yr.hi;
    const double pad = std::pow(hi / lo, 0.05);
    ax.set_range(x0, x1, lo / (hi > lo ? pad : 2), hi * (hi > lo ? pad : 2), true);
  } else {
    const auto [y0, y1] = yr.padded(0.05);
    ax.set_range(x0, x1, std::min(0.0, y0), y1);
  }
  ax.draw_frame(title, x_label, loss_panel ? "loss" : "RMSE (length units)");
  ax.begin_data();
  for (std::size_t i = 0; i < curves.size(); ++i) {
    SvgStyle solid = stroked(palette(static_cast<int>(i)), 2);
    solid.css_class = "curve";
    SvgStyle dashed = solid;
    dashed.dash = "6 4";
    dashed.stroke_width = 1.5;
    SvgStyle dot = filled(solid.stroke);
    dot.css_class = "point";
    const Curve& c = curves[i];
    if (loss_panel) {
      ax.plot(c.train_loss, dashed);
      ax.plot(c.val_loss, solid);
      for (const auto& p : c.val_loss) ax.marker(p, 2.5, dot);
    } else {
      ax.plot(c.val_rmse, solid);
      for (const auto& p : c.val_rmse) ax.marker(p, 2.5, dot);
    }
  }
  ax.end_data();
}

}  // namespace

void run_training(const TrainingArgs& a) {
  check_out(a.out, a.models);
  if (!a.labels.empty() && a.labels.size() != a.models.size()) {
    throw std::invalid_argument("--label: give one per --model (" +
                                std::to_string(a.models.size()) + " models, " +
                                std::to_string(a.labels.size()) + " labels)");
  }
  const bool by_seconds = a.x == "seconds";
  std::vector<Curve> curves;
  for (std::size_t i = 0; i < a.models.size(); ++i) {
    curves.push_back(
        curve_of(a.models[i], a.labels.empty() ? stem(a.models[i]) : a.labels[i], by_seconds));
  }
  Svg svg(1000, 505);
  TextStyle title;
  title.size = 15;
  title.bold = true;
  svg.text(20, 26,
           !a.title.empty()       ? a.title
           : a.models.size() == 1 ? "training of " + file_name(a.models[0])
                                  : "training of " + std::to_string(a.models.size()) + " models",
           title);
  TextStyle sub;
  sub.fill = "#555";
  svg.text(20, 44,
           std::string("from each model's stored summary; validation solid (dots), training "
                       "dashed; per ") +
               (by_seconds ? "wall time" : "epoch (NLopt: outer round)"),
           sub);
  const std::string x_label = by_seconds ? "wall time (s)" : "epoch";
  Axes loss(svg, 80, 80, 390, 340), rmse(svg, 580, 80, 390, 340);
  draw_curves(loss, curves, true, a.log_y, "loss (validation, training)", x_label);
  draw_curves(rmse, curves, false, a.log_y, "validation RMSE, unrefined", x_label);
  std::vector<Axes::LegendEntry> entries;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    entries.push_back({curves[i].label, stroked(palette(static_cast<int>(i)), 2), false});
  }
  SvgStyle val = stroked("#444", 2), train = stroked("#444", 1.5);
  train.dash = "6 4";
  entries.push_back({"validation", val, false});
  entries.push_back({"training", train, false});
  draw_row_legend(svg, 80, 480, entries);
  write_svg(a.out, svg);
}

}  // namespace innik::cli
