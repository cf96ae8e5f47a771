#include "innik/eval/seed_samples.hpp"

#include <stdexcept>
#include <string>

namespace innik {

RowMatrixXd unrefined_seeds(const IkSolver& solver, const RowMatrixXd& poses, int k) {
  if (k < 1) throw std::invalid_argument("k: must be >= 1, got " + std::to_string(k));
  const IkModel& model = solver.model();
  if (poses.cols() != model.pose_dim()) {
    throw std::invalid_argument("poses: expected " + std::to_string(model.pose_dim()) +
                                " columns, got " + std::to_string(poses.cols()));
  }
  SolveOptions o = solver.options();
  o.refine_seeds = false;
  // The caller's model, not a copy: the solver only borrows it here.
  const IkSolver seeds_only(std::shared_ptr<const IkModel>(&model, [](const IkModel*) {}), o);
  RowMatrixXd thetas(poses.rows() * k, model.dof());
  Solutions s;
  SolveWorkspace ws;
  for (Eigen::Index i = 0; i < poses.rows(); ++i) {
    seeds_only.solve(poses.row(i).transpose(), k, s, ws);
    for (int j = 0; j < k; ++j) thetas.row(i * k + j) = s.solutions[j].seed.transpose();
  }
  return thetas;
}

RowMatrixXd repeat_rows(const RowMatrixXd& poses, int k) {
  if (k < 1) throw std::invalid_argument("k: must be >= 1, got " + std::to_string(k));
  RowMatrixXd out(poses.rows() * k, poses.cols());
  for (Eigen::Index i = 0; i < poses.rows(); ++i) {
    for (int j = 0; j < k; ++j) out.row(i * k + j) = poses.row(i);
  }
  return out;
}

}  // namespace innik
