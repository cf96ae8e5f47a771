// innik.Solver, the front door (solve/robot_solver.hpp), on numpy arrays:
// every SolverOptions field is a keyword; solves run without the GIL.
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "innik/solve/robot_solver.hpp"

namespace py = pybind11;

namespace innik::python {
namespace {

// One value per solution (errors, flags, ...) as a numpy vector.
template <typename T, typename Get>
py::array_t<T> per_solution(const Solutions& s, Get get) {
  py::array_t<T> out(s.size());
  for (int i = 0; i < s.size(); ++i) out.mutable_at(i) = get(s.solutions[i]);
  return out;
}

// Joint vectors of the solutions, (k, dof).
template <typename Get>
RowMatrixXd per_solution_rows(const Solutions& s, Get get) {
  const Eigen::Index dof = s.size() ? get(s.solutions[0]).size() : 0;
  RowMatrixXd out(s.size(), dof);
  for (int i = 0; i < s.size(); ++i) out.row(i) = get(s.solutions[i]).transpose();
  return out;
}

// The Python accept predicate as the library's: it runs on solving threads,
// so it takes the GIL for each call, and the Python object is shared (never
// copied, whose reference counting would need the GIL) and freed under it.
std::function<bool(const Eigen::VectorXd&)> accept_predicate(py::object accept) {
  if (accept.is_none()) return {};
  if (!PyCallable_Check(accept.ptr())) throw std::invalid_argument("accept: must be callable");
  std::shared_ptr<py::object> fn(new py::object(std::move(accept)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [fn](const Eigen::VectorXd& joints) {
    py::gil_scoped_acquire gil;
    return py::bool_((*fn)(joints)).cast<bool>();
  };
}

struct Summary {
  SolveSummary solve;
  double seconds;
};

// A non-finite result is an error, never a solution (as the CLI treats
// one); the library's local methods do not produce them on finite input.
Solutions finite_solutions(Solutions s) {
  for (const Solution& x : s.solutions) {
    if (!x.joints.allFinite() || !std::isfinite(x.error)) {
      throw std::runtime_error("solve: non-finite joints for this pose; no solution");
    }
  }
  return s;
}

Solver make_solver(py::object robot_or_model, double time_cap, int max_starts,
                   double position_tolerance, double rotation_tolerance, double distinct,
                   std::string local_method, int max_iterations, std::int64_t lookup_rows,
                   int starts_per_k, double temperature, std::uint64_t seed, py::object accept) {
  SolverOptions o;
  o.time_cap = time_cap;
  o.max_starts = max_starts;
  o.position_tolerance = position_tolerance;
  o.rotation_tolerance = rotation_tolerance;
  o.distinct = distinct;
  o.local_method = std::move(local_method);
  o.max_iterations = max_iterations;
  o.lookup_rows = lookup_rows;
  o.starts_per_k = starts_per_k;
  o.temperature = temperature;
  o.seed = seed;
  o.accept = accept_predicate(std::move(accept));
  if (py::isinstance<IkModel>(robot_or_model)) {
    return Solver(std::shared_ptr<const IkModel>(robot_or_model.cast<std::shared_ptr<IkModel>>()),
                  o);
  }
  if (py::isinstance<Robot>(robot_or_model)) {
    return Solver(std::shared_ptr<const Robot>(robot_or_model.cast<std::shared_ptr<Robot>>()), o);
  }
  throw std::invalid_argument("robot: expected an innik.Robot or innik.Model");
}

void bind_solutions(py::module_& m) {
  // Python's summary also holds the solve's wall time (Solutions::seconds).
  py::class_<Summary>(m, "Summary", "How a solve went.")
      .def_property_readonly(
          "termination",
          [](const Summary& s) { return solve_termination_name(s.solve.termination); },
          "Why it stopped: found-k, time-cap, start-budget or unreachable.")
      .def_property_readonly(
          "starts", [](const Summary& s) { return s.solve.starts; }, "Local runs made.")
      .def_property_readonly(
          "rejected", [](const Summary& s) { return s.solve.rejected; },
          "Solutions accept refused.")
      .def_readonly("seconds", &Summary::seconds, "Wall time of the solve.")
      .def("__repr__", [](const Summary& s) {
        return std::string("<innik.Summary ") + solve_termination_name(s.solve.termination) +
               ", " + std::to_string(s.solve.starts) + " starts>";
      });

  py::class_<Solutions>(m, "Solutions", "The solutions of one solve, as numpy arrays.")
      .def_property_readonly(
          "joints",
          [](const Solutions& s) { return per_solution_rows(s, [](auto& x) { return x.joints; }); },
          "(k, dof) joint vectors, in the order found (solve_near: nearest first).")
      .def_property_readonly(
          "seeds",
          [](const Solutions& s) { return per_solution_rows(s, [](auto& x) { return x.seed; }); },
          "(k, dof): where each local run started.")
      .def_property_readonly(
          "errors",
          [](const Solutions& s) {
            return per_solution<double>(s, [](auto& x) { return x.error; });
          },
          "Pose error of each solution.")
      .def_property_readonly(
          "seed_errors",
          [](const Solutions& s) {
            return per_solution<double>(s, [](auto& x) { return x.seed_error; });
          },
          "Pose error of each seed.")
      .def_property_readonly(
          "position_errors",
          [](const Solutions& s) {
            return per_solution<double>(s, [](auto& x) { return x.position_error; });
          },
          "Position part of each error (length unit).")
      .def_property_readonly(
          "rotation_errors",
          [](const Solutions& s) {
            return per_solution<double>(s, [](auto& x) { return x.rotation_error; });
          },
          "Rotation part of each error (rad; 0 without orientation).")
      .def_property_readonly(
          "converged",
          [](const Solutions& s) {
            return per_solution<bool>(s, [](auto& x) { return x.converged; });
          },
          "Within tolerance and joint limits.")
      .def_readonly("pose", &Solutions::pose, "The target.")
      .def_readonly("seconds", &Solutions::seconds, "Wall time of the solve.")
      .def_property_readonly(
          "summary", [](const Solutions& s) { return Summary{s.summary, s.seconds}; })
      .def("__len__", &Solutions::size)
      .def("__repr__", [](const Solutions& s) {
        return "<innik.Solutions " + std::to_string(s.num_converged()) + "/" +
               std::to_string(s.size()) + " converged, " +
               solve_termination_name(s.summary.termination) + ">";
      });
}

}  // namespace

void bind_solver(py::module_& m) {
  bind_solutions(m);
  const SolverOptions d;
  py::class_<Solver>(m, "Solver",
                     "The restart loop of a local method from a robot's random starts or a "
                     "model's seeds (innik::Solver); options as in SolverOptions.")
      .def(py::init(&make_solver), py::arg("robot_or_model"), py::kw_only(),
           py::arg("time_cap") = d.time_cap, py::arg("max_starts") = d.max_starts,
           py::arg("position_tolerance") = d.position_tolerance,
           py::arg("rotation_tolerance") = d.rotation_tolerance, py::arg("distinct") = d.distinct,
           py::arg("local_method") = d.local_method, py::arg("max_iterations") = d.max_iterations,
           py::arg("lookup_rows") = d.lookup_rows, py::arg("starts_per_k") = d.starts_per_k,
           py::arg("temperature") = d.temperature, py::arg("seed") = d.seed,
           py::arg("accept") = py::none())
      .def(
          "solve",
          [](const Solver& s, py::handle pose, int k) {
            const Eigen::VectorXd target = to_pose(pose, s.robot());
            py::gil_scoped_release release;
            return finite_solutions(s.solve(target, k));
          },
          py::arg("pose"), py::arg("k") = 1,
          "Up to k distinct solutions for pose (a vector or a 4x4 transform).")
      .def(
          "solve_near",
          [](const Solver& s, py::handle pose, py::handle q, int k) {
            const Eigen::VectorXd target = to_pose(pose, s.robot());
            const Eigen::VectorXd q_current = to_vector(q, "q_current");
            py::gil_scoped_release release;
            return finite_solutions(s.solve_near(target, q_current, k));
          },
          py::arg("pose"), py::arg("q"), py::arg("k") = 1,
          "Solutions nearest q first; the first start is q.")
      .def(
          "solve_batch",
          [](const Solver& s, py::handle poses, int k, int threads) {
            const RowMatrixXd targets = to_poses(poses, s.robot());
            py::gil_scoped_release release;
            std::vector<Solutions> out = s.solve_batch(targets, k, threads);
            for (Solutions& x : out) x = finite_solutions(std::move(x));
            return out;
          },
          py::arg("poses"), py::arg("k") = 1, py::arg("threads") = 0,
          "solve() of every row of poses (N, pose_dim) or (N, 4, 4), over threads (0: all "
          "cores), as a list.")
      .def_property_readonly(
          "robot", [](const Solver& s) { return std::const_pointer_cast<Robot>(s.shared_robot()); })
      .def_property_readonly("name", &Solver::name, "What seeds the loop.")
      .def("__repr__", [](const Solver& s) { return "<innik.Solver " + s.name() + ">"; });
}

}  // namespace innik::python
