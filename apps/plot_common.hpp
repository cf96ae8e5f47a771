// What the plot kinds share: file names for titles, the output check, the
// SVG write and the planar arm's drawing points.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "innik/model/model.hpp"
#include "svg.hpp"

namespace innik::cli {

// printf of one number, for labels.
std::string fmt(const char* format, double v);
std::string file_name(const std::string& path);  // without its folders
std::string stem(const std::string& path);       // and without its extension

// The output is checked before the work, so a typo does not cost a run,
// and no plot replaces one of its models.
void check_out(const std::string& out, const std::vector<std::string>& models);

// Writes the picture atomically and says so on stderr.
void write_svg(const std::string& out, const Svg& svg);

// The model's robot as a planar arm; --model is refused for other robots.
const PlanarChain& planar_arm_of(const IkModel& model);

// Base, joints and end effector of a planar arm at θ.
std::vector<Eigen::Vector2d> arm_points(const PlanarChain& arm, const Eigen::VectorXd& theta);

}  // namespace innik::cli
