// The restart loop's fast local method: the bounded LM of bounded_lm.cpp
// straight on the robot's pose error (no RefineOptions validation or seed
// copy per start: this is the hot path of bench-ik).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "innik/solve/restarts.hpp"
#include "solve/bounded_lm.hpp"

namespace innik {
namespace {

class PoseResidual final : public LeastSquares {
 public:
  PoseResidual(const Robot& robot, const double* target) : robot_(robot), target_(target) {}
  int num_residuals() const override { return robot_.error_dim(); }
  int num_parameters() const override { return robot_.dof(); }
  void evaluate(const double* theta, double* r, double* J) const override {
    robot_.pose_error(theta, target_, r, J);
  }

 private:
  const Robot& robot_;
  const double* target_;
};

double error_norm(const Robot& robot, const double* theta, const double* target) {
  double e[kBoundedLmMaxResiduals];
  robot.pose_error(theta, target, e, nullptr);
  double sum = 0;
  for (int i = 0; i < robot.error_dim(); ++i) sum += e[i] * e[i];
  return std::sqrt(sum);
}

class BoundedLmIk final : public LocalIk {
 public:
  BoundedLmIk(std::shared_ptr<const Robot> robot, double tolerance, int max_iterations)
      : robot_(std::move(robot)) {
    if (!robot_) throw std::invalid_argument("robot: null");
    if (!(tolerance > 0)) throw std::invalid_argument("tolerance: must be > 0");
    if (max_iterations < 0) throw std::invalid_argument("max_iterations: must be >= 0");
    lower_ = robot_->lower_limits();
    upper_ = robot_->upper_limits();
    options_.max_iterations = max_iterations;
    // Aim 10x past the tolerance so that the reported error keeps a margin.
    const double aim = tolerance / 10;
    options_.cost_threshold = 0.5 * aim * aim;
    options_.function_tolerance = 1e-12;
    options_.gradient_tolerance = 1e-14;
    options_.parameter_tolerance = 1e-12;
  }
  std::string name() const override { return "bounded-lm"; }
  const Robot& robot() const override { return *robot_; }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    const int n = robot_->dof();
    for (int j = 0; j < n; ++j) theta[j] = std::clamp(start[j], lower_[j], upper_[j]);
    LocalRun run;
    run.start_error = error_norm(*robot_, theta, target);
    const PoseResidual residual(*robot_, target);
    const BoundedLmResult lm = bounded_lm(residual, lower_.data(), upper_.data(), options_, theta);
    run.iterations = lm.iterations;
    run.termination = lm.termination;
    run.error = error_norm(*robot_, theta, target);
    return run;
  }

 private:
  std::shared_ptr<const Robot> robot_;
  Eigen::VectorXd lower_, upper_;
  BoundedLmOptions options_;
};

}  // namespace

std::unique_ptr<LocalIk> make_bounded_lm_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                            int max_iterations) {
  return std::make_unique<BoundedLmIk>(std::move(robot), tolerance, max_iterations);
}

}  // namespace innik
