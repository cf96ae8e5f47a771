// innik plot: SVG pictures of a model's solutions, training curves and
// latent space (svg.hpp draws them; every file is written atomically).
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "commands.hpp"
#include "common.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/random_streams.hpp"
#include "innik/core/write_file.hpp"
#include "innik/eval/metrics.hpp"
#include "innik/solve/solver.hpp"
#include "innik/train/expost.hpp"
#include "plot_spatial.hpp"
#include "svg.hpp"

namespace innik::cli {
namespace {

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string file_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string stem(const std::string& path) {
  std::string name = file_name(path);
  const auto dot = name.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

// The output is checked before the work, so a typo does not cost a run,
// and no plot replaces one of its models.
void check_out(const std::string& out, const std::vector<std::string>& models) {
  if (out.empty()) throw std::invalid_argument("--out: no file name given");
  std::vector<NamedPath> inputs;
  for (const std::string& m : models) inputs.emplace_back("--model", m);
  check_output_path("--out", out, inputs);
}

void write_svg(const std::string& out, const Svg& svg) {
  write_file_atomically(out, svg.str());
  std::fprintf(stderr, "wrote %s\n", out.c_str());
}

const PlanarChain& planar_arm_of(const IkModel& model) {
  const auto* arm = dynamic_cast<const PlanarChain*>(&model.robot());
  if (!arm) {
    throw std::invalid_argument("--model: plot draws planar arms; this model's robot is " +
                                model.robot().id());
  }
  return *arm;
}

// Base, joints and end effector of a planar arm at θ.
std::vector<Eigen::Vector2d> arm_points(const PlanarChain& arm, const Eigen::VectorXd& theta) {
  std::vector<Eigen::Vector2d> points{Eigen::Vector2d::Zero()};
  double angle = 0;
  for (int i = 0; i < arm.dof(); ++i) {
    angle += theta[i];
    points.push_back(points.back() +
                     arm.link_lengths()[i] * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  return points;
}

// ---- solutions --------------------------------------------------------------

struct SolutionsArgs {
  std::string model, pose, out;
  int k = 10;
  std::uint64_t seed = 0;
};

void draw_arm_panel(Svg& svg, double left, const PlanarChain& arm, const Eigen::VectorXd& target,
                    const std::vector<Eigen::VectorXd>& configs, const std::string& colour,
                    const std::string& css_class, const std::string& title) {
  const double size = 400, top = 90;
  Axes ax(svg, left, top, size, size);
  const double r = arm.reach() * 1.08;
  ax.set_range(-r, r, -r, r);
  ax.equal_aspect();
  ax.draw_frame(title, "x", "y");
  ax.begin_data();
  // The workspace: every point within reach of the base.
  std::vector<Eigen::Vector2d> circle;
  for (int i = 0; i <= 180; ++i) {
    const double t = 2 * M_PI * i / 180;
    circle.emplace_back(arm.reach() * std::cos(t), arm.reach() * std::sin(t));
  }
  SvgStyle workspace = stroked("#888", 1);
  workspace.dash = "5 4";
  ax.plot(circle, workspace);
  SvgStyle line = stroked(colour, 2.2);
  line.opacity = 0.45;
  line.css_class = "arm " + css_class;
  SvgStyle end = filled(colour);
  end.opacity = 0.8;
  for (const Eigen::VectorXd& theta : configs) {
    const std::vector<Eigen::Vector2d> points = arm_points(arm, theta);
    ax.plot(points, line);
    ax.marker(points.back(), 2.5, end);
  }
  ax.marker(Eigen::Vector2d::Zero(), 5, filled("#222"));  // the base
  SvgStyle ring = stroked("#c00000", 2);
  ring.css_class = "target";
  ax.marker(target, 7, ring);
  const Eigen::Vector2d t = ax.px(target);
  svg.line(t.x() - 11, t.y(), t.x() + 11, t.y(), stroked("#c00000", 1.5));
  svg.line(t.x(), t.y() - 11, t.x(), t.y() + 11, stroked("#c00000", 1.5));
  ax.end_data();
  draw_row_legend(svg, left + 10, top + size + 58,
                  {{css_class == "seed" ? "INN seed (unrefined)" : "refined solution", line, false},
                   {"target", ring, true},
                   {"workspace (reach)", workspace, false}});
}

void run_solutions(const SolutionsArgs& a) {
  check_out(a.out, {a.model});
  if (a.k < 1 || a.k > kMaxSolutions) {
    throw std::invalid_argument("-k: must be in 1.." + std::to_string(kMaxSolutions) + ", got " +
                                std::to_string(a.k));
  }
  auto model = std::make_shared<IkModel>(load_model(a.model));
  const PlanarChain& arm = planar_arm_of(*model);
  const Eigen::VectorXd pose = parse_pose(a.pose, model->pose_dim());
  SolveOptions o;
  o.seed = a.seed;
  const IkSolver solver(model, o);
  const Solutions s = solver.solve(pose, a.k);
  std::vector<Eigen::VectorXd> seeds, refined;
  double max_error = 0;
  for (const Solution& x : s.solutions) {
    seeds.push_back(x.seed);
    refined.push_back(x.joints);
    max_error = std::max(max_error, x.error);
  }
  Svg svg(1000, 575);
  TextStyle title;
  title.size = 15;
  title.bold = true;
  svg.text(20, 26,
           file_name(a.model) + ": " + std::to_string(a.k) + " solutions for the target (" +
               fmt("%g", pose[0]) + ", " + fmt("%g", pose[1]) + ")",
           title);
  TextStyle sub;
  sub.size = 12;
  sub.fill = "#555";
  svg.text(20, 44,
           "left: the INN's seeds g⁻¹([target, z]), z ~ " +
               std::string(density_kind_name(model->density().kind())) +
               " ex-post density; right: the same seeds after Ceres refinement",
           sub);
  draw_arm_panel(svg, 70, arm, pose, seeds, palette(1), "seed",
                 "INN seeds: RMSE " + fmt("%.3g", s.rmse_unrefined()));
  draw_arm_panel(svg, 570, arm, pose, refined, palette(0), "refined",
                 "refined: " + std::to_string(s.num_converged()) + "/" + std::to_string(s.size()) +
                     " converged, max error " + fmt("%.1e", max_error));
  write_svg(a.out, svg);
}

// ---- training ---------------------------------------------------------------

struct TrainingArgs {
  std::vector<std::string> models, labels;
  std::string x = "epoch", out, title;
  bool log_y = false;
};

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

// ---- latents ----------------------------------------------------------------

struct LatentsArgs {
  std::string model, pose = "1.5,0.8", out;
  int k = 100, points = 2000;
  std::int64_t fit_samples = 0;
  double near = 0.05;
  std::uint64_t seed = 0;
};

// The s-sigma contour of N(mean, cov) in the first two coordinates.
std::vector<Eigen::Vector2d> ellipse(const Eigen::VectorXd& mean, const Eigen::MatrixXd& cov,
                                     double s) {
  const Eigen::Matrix2d c = cov.topLeftCorner(2, 2);
  const Eigen::Matrix2d l = c.llt().matrixL();
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i <= 120; ++i) {
    const double t = 2 * M_PI * i / 120;
    points.push_back(mean.head(2) + s * l * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  return points;
}

void run_latents(const LatentsArgs& a) {
  check_out(a.out, {a.model});
  if (a.k < 1 || a.k > kMaxSolutions) {
    throw std::invalid_argument("-k: must be in 1.." + std::to_string(kMaxSolutions) + ", got " +
                                std::to_string(a.k));
  }
  if (a.points < 1) throw std::invalid_argument("--points: must be >= 1");
  if (a.fit_samples < 0) throw std::invalid_argument("--fit-samples: must be >= 0");
  if (!(a.near > 0) || !std::isfinite(a.near)) {
    throw std::invalid_argument("--near: must be a finite radius > 0");
  }
  const IkModel model = load_model(a.model);
  require_expost(model, "--model", "plot latents draws the latents of an ex-post model");
  const int m = model.pose_dim(), d = model.latent_dim();
  if (d < 2) throw std::invalid_argument("--model: plot latents needs >= 2 latent dimensions");
  const Eigen::VectorXd pose = parse_pose(a.pose, m);
  // The training set the densities were fitted to, regenerated from the
  // model's recipe (as eval --refit-density does).
  const DataSplits data = dataset_of(model);
  Dataset subset;
  const Dataset* fit_set = &data.train;
  if (a.fit_samples > 0 && a.fit_samples < data.train.size()) {
    subset.theta = data.train.theta.topRows(a.fit_samples);
    subset.pose = data.train.pose.topRows(a.fit_samples);
    fit_set = &subset;
  }
  const auto marginal = fit_expost_density(DensityKind::kGaussian, model.inn(), *fit_set);
  const auto conditional =
      fit_expost_density(DensityKind::kConditionalGaussian, model.inn(), *fit_set);
  const auto& g = dynamic_cast<const Gaussian&>(*marginal);
  const auto& cg = dynamic_cast<const ConditionalGaussian&>(*conditional);

  const Eigen::Index shown = std::min<Eigen::Index>(a.points, data.train.size());
  const RowMatrixXd z = forward_inn(model.inn(), data.train.theta.topRows(shown)).rightCols(d);
  // The true conditional: training latents whose pose is near the target.
  std::vector<Eigen::Index> near_rows;
  for (Eigen::Index i = 0; i < data.train.size() && near_rows.size() < 500; ++i) {
    if ((data.train.pose.row(i).transpose() - pose).norm() < a.near) near_rows.push_back(i);
  }
  RowMatrixXd near_theta(static_cast<Eigen::Index>(near_rows.size()), model.dof());
  for (std::size_t i = 0; i < near_rows.size(); ++i) {
    near_theta.row(static_cast<Eigen::Index>(i)) = data.train.theta.row(near_rows[i]);
  }
  const RowMatrixXd z_near = near_rows.empty()
                                 ? RowMatrixXd(0, d)
                                 : RowMatrixXd(forward_inn(model.inn(), near_theta).rightCols(d));
  Rng rng(stream_seed(a.seed, StreamDomain::kPlotLatents));
  const RowMatrixXd seeds_marginal = marginal->sample(rng, a.k);
  const RowMatrixXd seeds_conditional = conditional->sample(rng, a.k, pose);

  Svg svg(1000, 720);
  Axes ax(svg, 90, 90, 560, 560);
  // The range shows the bulk of the latents (1st to 99th percentile) and
  // both 2σ ellipses; outliers and far seeds are clipped.
  DataRange xr, yr;
  auto percentile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  for (int c = 0; c < 2; ++c) {
    std::vector<double> values;
    for (Eigen::Index i = 0; i < z.rows(); ++i) values.push_back(z(i, c));
    DataRange& r = c == 0 ? xr : yr;
    r.add(percentile(values, 0.01));
    r.add(percentile(values, 0.99));
  }
  const Eigen::VectorXd cmean = cg.conditional_mean(pose);
  for (const auto& contour :
       {ellipse(g.mean(), g.covariance(), 2), ellipse(cmean, cg.conditional_covariance(), 2)}) {
    for (const Eigen::Vector2d& p : contour) {
      xr.add(p.x());
      yr.add(p.y());
    }
  }
  const auto [x0, x1] = xr.padded(0.05);
  const auto [y0, y1] = yr.padded(0.05);
  ax.set_range(x0, x1, y0, y1);
  ax.equal_aspect();
  TextStyle title;
  title.size = 15;
  title.bold = true;
  svg.text(20, 26, file_name(a.model) + ": latents z = g_z(θ) and the ex-post Gaussians", title);
  TextStyle sub;
  sub.fill = "#555";
  svg.text(
      20, 44,
      (d > 2 ? "first two of " + std::to_string(d) + " latent dimensions; " : std::string()) +
          std::to_string(shown) + " of " + std::to_string(data.train.size()) +
          " training latents; Gaussians fitted to " + std::to_string(fit_set->size()) +
          "; the model samples from: " + std::string(density_kind_name(model.density().kind())),
      sub);
  svg.text(20, 60,
           std::to_string(a.k) + " seeds each for the target (" + fmt("%g", pose[0]) + ", " +
               fmt("%g", pose[1]) + "): marginal q(z) vs conditional q(z | x); " +
               std::to_string(near_rows.size()) + " training latents with pose within " +
               fmt("%g", a.near) + " of it",
           sub);
  ax.draw_frame("", "z1", "z2");
  ax.begin_data();
  // Back to front: the training latents, the seeds, the latents near the
  // target (the conditional the seeds should follow), the ellipses.
  SvgStyle latent = filled("#777");
  latent.opacity = 0.35;
  latent.css_class = "latent";
  for (Eigen::Index i = 0; i < z.rows(); ++i) {
    ax.marker(Eigen::Vector2d(z(i, 0), z(i, 1)), 1.6, latent);
  }
  SvgStyle seed_m = filled(palette(0)), seed_c = filled(palette(1));
  seed_m.opacity = seed_c.opacity = 0.6;
  seed_m.css_class = "seed-marginal";
  seed_c.css_class = "seed-conditional";
  for (Eigen::Index i = 0; i < a.k; ++i) {
    ax.marker(Eigen::Vector2d(seeds_marginal(i, 0), seeds_marginal(i, 1)), 2.4, seed_m);
    ax.marker(Eigen::Vector2d(seeds_conditional(i, 0), seeds_conditional(i, 1)), 2.4, seed_c);
  }
  SvgStyle near_style = filled(palette(2));
  near_style.stroke = "white";
  near_style.stroke_width = 0.6;
  near_style.css_class = "near";
  for (Eigen::Index i = 0; i < z_near.rows(); ++i) {
    ax.marker(Eigen::Vector2d(z_near(i, 0), z_near(i, 1)), 2.8, near_style);
  }
  SvgStyle marg = stroked(palette(0), 2.2), marg2 = marg;
  marg2.dash = "6 4";
  marg.css_class = marg2.css_class = "ellipse";
  ax.plot(ellipse(g.mean(), g.covariance(), 1), marg);
  ax.plot(ellipse(g.mean(), g.covariance(), 2), marg2);
  SvgStyle cond = stroked(palette(1), 2.2), cond2 = cond;
  cond2.dash = "6 4";
  cond.css_class = cond2.css_class = "ellipse";
  ax.plot(ellipse(cmean, cg.conditional_covariance(), 1), cond);
  ax.plot(ellipse(cmean, cg.conditional_covariance(), 2), cond2);
  ax.end_data();
  draw_legend(svg, 670, 90,
              {{"training latents", latent, true},
               {"training latents with pose near the target", near_style, true},
               {"marginal q(z): 1σ, 2σ (dashed)", marg, false},
               {"conditional q(z | x) at the target: 1σ, 2σ", cond, false},
               {"seeds from q(z)", seed_m, true},
               {"seeds from q(z | x)", seed_c, true}});
  write_svg(a.out, svg);
}

}  // namespace

void add_plot_command(CLI::App& app) {
  CLI::App* plot = app.add_subcommand("plot", "SVG pictures: solutions, training curves, latents");
  auto s = std::make_shared<SolutionsArgs>();
  auto r = std::make_shared<SolveRobotArgs>();
  CLI::App* sol = plot->add_subcommand(
      "solutions", "The arm in each of k solutions for one target: INN seeds beside refined");
  sol->add_option("--model", s->model, "Model file");
  // A URDF arm's model-free solutions in two views (plot_spatial.cpp).
  add_robot_options(sol, &r->robot, false);
  sol->add_option("--solver", r->solver, "With --robot: the model-free solver");
  sol->add_option("--pose", s->pose, "Target pose x,y (planar) or x,y,z,qw,qx,qy,qz")->required();
  sol->add_option("-k", s->k, "Number of solutions (default 10)");
  sol->add_option("--seed", s->seed, "Seed of the latent draws");
  sol->add_option("--out", s->out, "SVG file to write")->required();
  sol->callback([s, r] {
    if (r->robot.urdf.empty() == s->model.empty()) {
      throw std::invalid_argument("plot solutions: give exactly one of --model and --robot");
    }
    if (s->model.size()) return run_solutions(*s);
    check_out(s->out, {});
    r->pose = s->pose;
    r->k = s->k;
    r->seed = s->seed;
    r->time_cap_ms = 50;
    write_svg(s->out, spatial_solutions_svg(*r));
  });

  auto t = std::make_shared<TrainingArgs>();
  CLI::App* tr = plot->add_subcommand(
      "training", "Loss and validation RMSE per epoch (or wall time) from models' summaries");
  tr->add_option("--model", t->models, "Model file; repeat to overlay several")->required();
  tr->add_option("--label", t->labels, "Legend label per --model (default: file names)");
  tr->add_option("--x", t->x, "Horizontal axis: epoch or seconds")
      ->check(CLI::IsMember({"epoch", "seconds"}));
  tr->add_flag("--log-y", t->log_y, "Logarithmic vertical axes");
  tr->add_option("--title", t->title, "Title of the picture");
  tr->add_option("--out", t->out, "SVG file to write")->required();
  tr->callback([t] { run_training(*t); });

  auto l = std::make_shared<LatentsArgs>();
  CLI::App* lat = plot->add_subcommand(
      "latents", "Training latents with the ex-post Gaussians; seeds from marginal vs conditional");
  lat->add_option("--model", l->model, "Model file")->required();
  lat->add_option("--pose", l->pose, "Target pose x,y of the seeds (default 1.5,0.8)");
  lat->add_option("-k", l->k, "Seeds per density (default 100)");
  lat->add_option("--points", l->points, "Training latents drawn (default 2000)");
  lat->add_option("--fit-samples", l->fit_samples,
                  "Fit the Gaussians to the first N training samples (0: all, as training did)");
  lat->add_option("--near", l->near, "Radius around the target for the 'near' latents");
  lat->add_option("--seed", l->seed, "Seed of the latent draws");
  lat->add_option("--out", l->out, "SVG file to write")->required();
  lat->callback([l] { run_latents(*l); });

  // An unknown kind is kept as an extra argument, so the error can name it
  // (set after the kinds were added: subcommands inherit allow_extras).
  plot->require_subcommand(0, 1);
  plot->allow_extras();
  plot->callback([plot] {
    if (!plot->get_subcommands().empty()) return;
    const std::vector<std::string> rest = plot->remaining();
    const std::string what = rest.empty() ? "no kind given" : "unknown kind '" + rest[0] + "'";
    throw std::invalid_argument("plot: " + what + " (expected solutions, training or latents)");
  });
}

}  // namespace innik::cli
