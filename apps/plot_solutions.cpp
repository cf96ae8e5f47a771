// innik plot solutions, for a model of a planar arm.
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

}  // namespace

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

}  // namespace innik::cli
