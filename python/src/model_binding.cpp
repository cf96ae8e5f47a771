// innik.Model: a trained model file (it carries its robot) and its seeds.
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <pybind11/eigen.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "innik/model/model.hpp"
#include "innik/solve/solver.hpp"

namespace py = pybind11;

namespace innik::python {
namespace {

// The network's k seeds for pose, unrefined (innik solve --model
// --no-refine): rows of (k, dof).
RowMatrixXd model_seeds(const std::shared_ptr<IkModel>& model, py::handle pose, int k,
                        std::uint64_t seed, double temperature) {
  const Eigen::VectorXd target = to_pose(pose, model->robot());
  SolveOptions o;
  o.refine_seeds = false;
  o.seed = seed;
  o.temperature = temperature;
  Solutions s;
  {
    py::gil_scoped_release release;
    s = IkSolver(model, o).solve(target, k);
  }
  RowMatrixXd seeds(s.size(), model->dof());
  for (int i = 0; i < s.size(); ++i) seeds.row(i) = s.solutions[i].seed.transpose();
  if (!seeds.allFinite()) {
    throw std::runtime_error("seeds: the model gave non-finite joints for this pose");
  }
  return seeds;
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<IkModel, std::shared_ptr<IkModel>>(m, "Model",
                                                "A trained model: its robot and seeder.")
      .def_property_readonly(
          "robot",
          [](const IkModel& x) { return std::const_pointer_cast<Robot>(x.shared_robot()); },
          "The robot the model was trained for.")
      .def_property_readonly("method", &IkModel::method, "The training recipe.")
      .def_property_readonly("dof", &IkModel::dof)
      .def_property_readonly("pose_dim", &IkModel::pose_dim)
      .def_property_readonly("latent_dim", &IkModel::latent_dim)
      .def("seeds", &model_seeds, py::arg("pose"), py::arg("k"), py::kw_only(), py::arg("seed") = 0,
           py::arg("temperature") = 1.0,
           "The network's k seeds for pose, unrefined, as (k, dof) (innik solve --model "
           "--no-refine).")
      .def("__repr__", [](const IkModel& x) {
        return "<innik.Model " + x.method() + " for " + x.robot().id() + ">";
      });

  m.def(
      "load_model",
      [](const std::string& path) { return std::make_shared<IkModel>(load_model(path)); },
      py::arg("path"), "Reads an innik model file; its robot comes with it.");
}

}  // namespace innik::python
