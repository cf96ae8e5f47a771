#include "plot_spatial.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "innik/solve/model_free.hpp"

namespace innik::cli {
namespace {

// Axes of a view: which base coordinates go right and up.
struct View {
  int right, up;
  const char *title, *x_label, *y_label;
};

Eigen::Vector2d project(const Eigen::Vector3d& p, const View& v) {
  return Eigen::Vector2d(p[v.right], p[v.up]);
}

void draw_view(Svg& svg, double left, const View& view, const std::vector<Eigen::Matrix3Xd>& arms,
               const Eigen::Isometry3d& target, double reach) {
  const double size = 400, top = 80;
  Axes ax(svg, left, top, size, size);
  ax.set_range(-reach, reach, -reach, reach);
  ax.equal_aspect();
  ax.draw_frame(view.title, view.x_label, view.y_label);
  ax.begin_data();
  for (std::size_t i = 0; i < arms.size(); ++i) {
    SvgStyle line = stroked(palette(static_cast<int>(i)), 2.2);
    line.opacity = 0.6;
    line.css_class = "arm";
    std::vector<Eigen::Vector2d> points;
    for (int c = 0; c < arms[i].cols(); ++c) points.push_back(project(arms[i].col(c), view));
    ax.plot(points, line);
    SvgStyle joint = filled(palette(static_cast<int>(i)));
    joint.opacity = 0.8;
    for (const auto& p : points) ax.marker(p, 2.2, joint);
  }
  ax.marker(Eigen::Vector2d::Zero(), 5, filled("#222"));  // the base
  // The target frame: x red, y green, z blue, 0.1 m long.
  const char* colours[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  const Eigen::Vector2d o = project(target.translation(), view);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d tip = target.translation() + 0.1 * target.linear().col(k);
    SvgStyle axis = stroked(colours[k], 2.5);
    axis.css_class = "target";
    ax.plot({o, project(tip, view)}, axis);
  }
  SvgStyle ring = stroked("#c00000", 2);
  ring.css_class = "target";
  ax.marker(o, 6, ring);
  ax.end_data();
}

}  // namespace

Svg spatial_solutions_svg(const SolveRobotArgs& a) {
  const auto robot = load_robot(a.robot);
  if (robot->task() != PoseTask::kFull) {
    throw std::invalid_argument("--position-only: plot solutions draws the full pose task");
  }
  const Eigen::VectorXd target = parse_spatial_pose(a.pose, *robot);
  std::unique_ptr<LocalIk> local;
  try {
    local = make_model_free_ik(a.solver, robot, a.tolerance, a.time_cap_ms * 1e-3);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--solver: ") + e.what());
  }
  RestartOptions o;
  o.k = a.k;
  o.time_cap = a.time_cap_ms * 1e-3;
  o.tolerance = a.tolerance;
  o.seed = a.seed;
  const Solutions s = solve_with_restarts(*local, target, o);
  std::vector<Eigen::Matrix3Xd> arms;
  double reach = 0.3;
  for (const Solution& x : s.solutions) {
    Eigen::Matrix3Xd points;
    robot->joint_origins(x.joints.data(), &points);
    reach = std::max(reach, points.cwiseAbs().maxCoeff());
    arms.push_back(points);
  }
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.translation() = target.head<3>();
  frame.linear() =
      Eigen::Quaterniond(target[3], target[4], target[5], target[6]).toRotationMatrix();
  reach = 1.1 * std::max(reach, target.head<3>().cwiseAbs().maxCoeff());
  Svg svg(1000, 560);
  TextStyle title;
  title.size = 15;
  title.bold = true;
  char head[256];
  std::snprintf(head, sizeof head, "%s: %d of %d solutions (%s) for the target (%.3g, %.3g, %.3g)",
                a.robot.urdf.c_str(), s.num_converged(), a.k, a.solver.c_str(), target[0],
                target[1], target[2]);
  svg.text(20, 26, head, title);
  TextStyle sub;
  sub.size = 12;
  sub.fill = "#555";
  svg.text(20, 44,
           "links as polylines through the joint origins; target frame: x red, y green, z blue "
           "(0.1 m)",
           sub);
  draw_view(svg, 70, View{0, 2, "front view (x-z)", "x (m)", "z (m)"}, arms, frame, reach);
  draw_view(svg, 570, View{0, 1, "top view (x-y)", "x (m)", "y (m)"}, arms, frame, reach);
  return svg;
}

}  // namespace innik::cli
