// Python values to the library's Eigen arguments, checked once here: shapes
// and finiteness, each error a ValueError naming the argument.
#pragma once

#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <Eigen/Core>

#include "innik/core/matrix.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik::python {

// A C-ordered float64 copy (or view) of any array-like; ValueError naming
// `name` when it holds something that is not a number.
pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast> to_array(
    pybind11::handle value, const std::string& name);

// A vector of numbers (list, tuple, 1-D array); size and finiteness are the
// library's to check.
Eigen::VectorXd to_vector(pybind11::handle value, const std::string& name);

// One target pose for robot: a vector of pose_dim values, or a 4x4
// homogeneous transform of the tip (full-pose chains), turned into
// x,y,z,qw,qx,qy,qz by the library's pose_target.
Eigen::VectorXd to_pose(pybind11::handle pose, const Robot& robot);

// Many poses: (N, pose_dim) rows or (N, 4, 4) transforms.
RowMatrixXd to_poses(pybind11::handle poses, const Robot& robot);

}  // namespace innik::python
