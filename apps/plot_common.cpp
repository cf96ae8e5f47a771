#include "plot_common.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common.hpp"
#include "innik/core/write_file.hpp"

namespace innik::cli {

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

}  // namespace innik::cli
