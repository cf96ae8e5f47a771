// The least-squares problem a refinement solves and the three backends that
// solve it (RefineBackend): TinySolver, ceres::Solve and the bounded
// Levenberg–Marquardt of bounded_lm.hpp, with the stopping rules of
// RefineOptions.
#pragma once

#include <algorithm>

#include "innik/solve/refine.hpp"
#include "solve/bounded_lm.hpp"

namespace innik::detail {

// Residuals of the refinement problem at theta (n values):
//   r[0..m)    = e(θ; pose), the robot's pose error (fk(θ) − pose for a
//                planar arm; m = error_dim)
//   r[m..m+n)  = w (θ − seed)          only when w > 0 (the seed pull)
// and their Jacobian, row-major (m [+ n]) × n. Shared by both backends so
// that they minimise exactly the same function.
class Residuals final : public LeastSquares {
 public:
  Residuals(const Robot& robot, const double* pose, const double* anchor, double pull)
      : robot_(robot),
        pose_(pose),
        anchor_(anchor),
        pull_(pull),
        m_(robot.error_dim()),
        n_(robot.dof()) {}

  int num_residuals() const override { return m_ + (pull_ > 0 ? n_ : 0); }
  int pose_dim() const { return m_; }
  int num_parameters() const override { return n_; }

  void evaluate(const double* theta, double* r, double* J_row_major) const override {
    // pose_error() writes the m × n error Jacobian as the first m rows.
    robot_.pose_error(theta, pose_, r, J_row_major);
    if (pull_ > 0) {
      for (int j = 0; j < n_; ++j) r[m_ + j] = pull_ * (theta[j] - anchor_[j]);
      if (J_row_major) {
        double* J_pull = J_row_major + m_ * n_;
        std::fill(J_pull, J_pull + n_ * n_, 0.0);
        for (int j = 0; j < n_; ++j) J_pull[j * n_ + j] = pull_;
      }
    }
  }

 private:
  const Robot& robot_;
  const double* pose_;
  const double* anchor_;
  double pull_;
  int m_, n_;
};

// One Levenberg–Marquardt run in place on theta; each returns the iterations
// taken and sets termination to why it stopped. stop_at_margin: the polish
// stage, which stops once the pose error is below options.tolerance / 1000;
// otherwise the seed-pull stage. bounds: joint limits to respect, or null.
int run_tiny(const Residuals& residuals, bool stop_at_margin, const RefineOptions& options,
             double* theta, RefineTermination* termination);
int run_ceres(const Residuals& residuals, const JointPrior* bounds, bool stop_at_margin,
              const RefineOptions& options, double* theta, RefineTermination* termination);
int run_bounded(const Residuals& residuals, const JointPrior* bounds, bool stop_at_margin,
                const RefineOptions& options, double* theta, RefineTermination* termination);

}  // namespace innik::detail
