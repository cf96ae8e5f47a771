// innik.Robot: a URDF chain or a planar arm, its limits and batched fk.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "innik/robot/urdf.hpp"

namespace py = pybind11;

namespace innik::python {
namespace {

std::shared_ptr<Robot> load_urdf_robot(const std::string& path,
                                       const std::optional<std::string>& base,
                                       const std::optional<std::string>& tip, bool position_only) {
  UrdfOptions o;
  o.base = base.value_or("");
  o.tip = tip.value_or("");
  o.task = position_only ? PoseTask::kPosition : PoseTask::kFull;
  try {
    return load_urdf(path, o);
  } catch (const std::invalid_argument& e) {
    // The loader says every problem as invalid_argument; Python's callers
    // catch a missing file as FileNotFoundError.
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
      throw py::error_already_set();
    }
    throw;
  }
}

// fk of (dof,) -> (pose_dim,) or (N, dof) -> (N, pose_dim).
py::array_t<double> forward(const Robot& robot, py::handle q) {
  const auto a = to_array(q, "q");
  const auto dof = static_cast<py::ssize_t>(robot.dof());
  const bool single = a.ndim() == 1;
  if (!(single || a.ndim() == 2) || a.shape(a.ndim() - 1) != dof) {
    throw std::invalid_argument("q: expected (" + std::to_string(dof) + ",) or (N, " +
                                std::to_string(dof) + ") joint values");
  }
  const py::ssize_t n = single ? 1 : a.shape(0);
  const Eigen::Map<const RowMatrixXd> thetas(a.data(), n, dof);
  if (!thetas.allFinite()) throw std::invalid_argument("q: must be finite");
  RowMatrixXd poses;
  {
    py::gil_scoped_release release;
    poses = robot.forward_batch(thetas);
  }
  const py::ssize_t m = robot.pose_dim();
  py::array_t<double> out(single ? std::vector<py::ssize_t>{m} : std::vector<py::ssize_t>{n, m});
  std::copy(poses.data(), poses.data() + poses.size(), out.mutable_data());
  return out;
}

py::object joint_names(const Robot& robot) {
  const auto* chain = dynamic_cast<const SpatialChain*>(&robot);
  if (!chain) return py::none();  // a planar arm's joints have no names
  std::vector<std::string> names;
  for (const SpatialJoint& j : chain->joints()) names.push_back(j.name);
  return py::cast(names);
}

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<Robot, std::shared_ptr<Robot>>(m, "Robot",
                                            "A serial arm: a URDF chain or a planar arm.")
      .def_property_readonly("dof", &Robot::dof, "Number of joints.")
      .def_property_readonly("pose_dim", &Robot::pose_dim,
                             "Values of a pose: 7 (x,y,z,qw,qx,qy,qz), 3 (x,y,z) or 2 (x,y).")
      .def_property_readonly("id", &Robot::id, "The robot's identifier.")
      .def_property_readonly("reach", &Robot::reach, "Farthest reach from the base.")
      .def_property_readonly("joint_names", &joint_names,
                             "The URDF's joint names, base to tip (None for a planar arm).")
      .def_property_readonly("lower", &Robot::lower_limits, "Lower joint limits (-inf: none).")
      .def_property_readonly("upper", &Robot::upper_limits, "Upper joint limits (inf: none).")
      .def("fk", &forward, py::arg("q"),
           "Poses of joint vectors: (dof,) -> (pose_dim,), (N, dof) -> (N, pose_dim).")
      .def("__repr__", [](const Robot& r) {
        return "<innik.Robot " + r.id() + ", " + std::to_string(r.dof()) + " joints>";
      });

  m.def("load_urdf", &load_urdf_robot, py::arg("path"), py::arg("base") = py::none(),
        py::arg("tip") = py::none(), py::arg("position_only") = false,
        "The chain from base (default: the root link) to tip (default: the end of the only "
        "chain) of a URDF file; position_only: targets are x,y,z.");
  m.def(
      "planar_arm",
      [](int dof) -> std::shared_ptr<Robot> {
        return std::make_shared<PlanarChain>(paper_arm(dof));
      },
      py::arg("dof"), "The paper's planar arm: dof links of 0.5, the last 1.0.");
}

}  // namespace innik::python
