#include "convert.hpp"

#include <stdexcept>

#include <Eigen/Geometry>

#include "innik/robot/pose_target.hpp"

namespace py = pybind11;

namespace innik::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_text(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// The 4x4 at data (row-major) as x,y,z,qw,qx,qy,qz.
Eigen::VectorXd transform_pose(const double* data, const Robot& robot, const std::string& name) {
  if (robot.pose_dim() != 7) {
    throw std::invalid_argument(name + ": a transform needs a full-pose chain; this one takes " +
                                std::to_string(robot.pose_dim()) + " values");
  }
  const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(data);
  if (!(m.row(3) == Eigen::RowVector4d(0, 0, 0, 1))) {
    throw std::invalid_argument(name + ": a 4x4 transform's last row must be 0 0 0 1");
  }
  Eigen::Isometry3d t;
  t.matrix() = m;
  return pose_target(t, name).values;
}

}  // namespace

Array to_array(py::handle value, const std::string& name) {
  Array a = Array::ensure(value);  // null, the Python error cleared, when not numbers
  if (!a) throw std::invalid_argument(name + ": expected numbers");
  return a;
}

Eigen::VectorXd to_vector(py::handle value, const std::string& name) {
  const Array a = to_array(value, name);
  if (a.ndim() != 1) {
    throw std::invalid_argument(name + ": expected a vector, got shape " + shape_text(a));
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

Eigen::VectorXd to_pose(py::handle pose, const Robot& robot) {
  const Array a = to_array(pose, "pose");
  if (a.ndim() == 2 && a.shape(0) == 4 && a.shape(1) == 4) {
    return transform_pose(a.data(), robot, "pose");
  }
  if (a.ndim() != 1) {
    throw std::invalid_argument("pose: expected " + std::to_string(robot.pose_dim()) +
                                " values or a 4x4 transform, got shape " + shape_text(a));
  }
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

RowMatrixXd to_poses(py::handle poses, const Robot& robot) {
  const Array a = to_array(poses, "poses");
  if (a.ndim() == 3 && a.shape(1) == 4 && a.shape(2) == 4) {
    RowMatrixXd out(a.shape(0), robot.pose_dim());
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      out.row(i) = transform_pose(a.data(i), robot, "poses[" + std::to_string(i) + "]");
    }
    return out;
  }
  if (a.ndim() != 2) {
    throw std::invalid_argument("poses: expected (N, " + std::to_string(robot.pose_dim()) +
                                ") rows or (N, 4, 4) transforms, got shape " + shape_text(a));
  }
  return Eigen::Map<const RowMatrixXd>(a.data(), a.shape(0), a.shape(1));
}

}  // namespace innik::python
