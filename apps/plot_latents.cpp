// innik plot latents: where the training latents lie and what the
// marginal and the conditional ex-post Gaussians draw for one target.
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

void check_latents_args(const LatentsArgs& a) {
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
}

// Training latents whose pose lies within radius of the target (at most
// 500): the true conditional the seeds should follow.
RowMatrixXd latents_near(const IkModel& model, const DataSplits& data, const Eigen::VectorXd& pose,
                         double radius) {
  const int d = model.latent_dim();
  std::vector<Eigen::Index> near_rows;
  for (Eigen::Index i = 0; i < data.train.size() && near_rows.size() < 500; ++i) {
    if ((data.train.pose.row(i).transpose() - pose).norm() < radius) near_rows.push_back(i);
  }
  RowMatrixXd near_theta(static_cast<Eigen::Index>(near_rows.size()), model.dof());
  for (std::size_t i = 0; i < near_rows.size(); ++i) {
    near_theta.row(static_cast<Eigen::Index>(i)) = data.train.theta.row(near_rows[i]);
  }
  return near_rows.empty() ? RowMatrixXd(0, d)
                           : RowMatrixXd(forward_inn(model.inn(), near_theta).rightCols(d));
}

// The range shows the bulk of the latents (1st to 99th percentile) and
// both 2σ ellipses; outliers and far seeds are clipped.
void set_latent_range(Axes& ax, const RowMatrixXd& z, const Gaussian& g,
                      const ConditionalGaussian& cg, const Eigen::VectorXd& cmean) {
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
}

}  // namespace

// Over 80 lines: one picture drawn back to front; its styles feed the legend.
void run_latents(const LatentsArgs& a) {
  check_latents_args(a);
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
  const RowMatrixXd z_near = latents_near(model, data, pose, a.near);
  Rng rng(stream_seed(a.seed, StreamDomain::kPlotLatents));
  const RowMatrixXd seeds_marginal = marginal->sample(rng, a.k);
  const RowMatrixXd seeds_conditional = conditional->sample(rng, a.k, pose);

  Svg svg(1000, 720);
  Axes ax(svg, 90, 90, 560, 560);
  const Eigen::VectorXd cmean = cg.conditional_mean(pose);
  set_latent_range(ax, z, g, cg, cmean);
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
               std::to_string(z_near.rows()) + " training latents with pose within " +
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

}  // namespace innik::cli
