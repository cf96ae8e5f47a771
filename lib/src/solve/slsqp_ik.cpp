// NLopt's SLSQP (Kraft 1988) as a local IK method: min ½‖e(θ)‖² subject to
// the joint limits as bounds (TRAC-IK's second thread uses SQP the same way).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <nlopt.hpp>

#include "innik/solve/restarts.hpp"

namespace innik {
namespace {

// NLopt's result in refinement's terms (failures come as exceptions).
RefineTermination termination_of(nlopt::result result) {
  switch (result) {
    case nlopt::STOPVAL_REACHED:
    case nlopt::SUCCESS:
      return RefineTermination::kReachedTolerance;
    case nlopt::FTOL_REACHED:
      return RefineTermination::kFunctionTolerance;
    case nlopt::XTOL_REACHED:
      return RefineTermination::kParameterTolerance;
    case nlopt::MAXEVAL_REACHED:
    case nlopt::MAXTIME_REACHED:
      return RefineTermination::kMaxIterations;
    default:
      return RefineTermination::kFailure;
  }
}

struct Context {
  const Robot* robot;
  const double* target;
  std::vector<double> e, J;
};

double objective(unsigned n, const double* theta, double* grad, void* data) {
  Context& c = *static_cast<Context*>(data);
  const int m = c.robot->error_dim();
  c.robot->pose_error(theta, c.target, c.e.data(), grad ? c.J.data() : nullptr);
  double f = 0;
  for (int i = 0; i < m; ++i) f += c.e[i] * c.e[i];
  if (grad) {
    for (unsigned j = 0; j < n; ++j) {
      double g = 0;
      for (int i = 0; i < m; ++i) g += c.J[i * n + j] * c.e[i];
      grad[j] = g;
    }
  }
  return 0.5 * f;
}

class SlsqpIk final : public LocalIk {
 public:
  SlsqpIk(std::shared_ptr<const Robot> robot, double tolerance, int max_evaluations)
      : robot_(std::move(robot)), tolerance_(tolerance), max_evaluations_(max_evaluations) {
    if (!robot_) throw std::invalid_argument("robot: null");
    if (!(tolerance > 0)) throw std::invalid_argument("tolerance: must be > 0");
    if (max_evaluations < 1) throw std::invalid_argument("max_evaluations: must be >= 1");
    const Eigen::VectorXd lo = robot_->lower_limits(), hi = robot_->upper_limits();
    lower_.assign(lo.data(), lo.data() + lo.size());
    upper_.assign(hi.data(), hi.data() + hi.size());
  }
  std::string name() const override { return "slsqp"; }
  const Robot& robot() const override { return *robot_; }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    const int n = robot_->dof();
    Context c{robot_.get(), target, std::vector<double>(robot_->error_dim()),
              std::vector<double>(static_cast<std::size_t>(robot_->error_dim()) * n)};
    std::vector<double> x(start, start + n);
    for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], lower_[j], upper_[j]);
    LocalRun run;
    run.start_error = std::sqrt(2 * objective(n, x.data(), nullptr, &c));
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
    opt.set_lower_bounds(lower_);
    opt.set_upper_bounds(upper_);
    opt.set_min_objective(objective, &c);
    const double aim = tolerance_ / 10;
    opt.set_stopval(0.5 * aim * aim);
    opt.set_maxeval(max_evaluations_);
    opt.set_xtol_abs(1e-14);
    double f = 0;
    try {
      run.termination = termination_of(opt.optimize(x, f));
    } catch (const std::exception&) {
      // Roundoff-limited or failed runs keep the best point NLopt had.
      run.termination = RefineTermination::kFailure;
    }
    for (int j = 0; j < n; ++j) theta[j] = std::clamp(x[j], lower_[j], upper_[j]);
    run.error = std::sqrt(2 * objective(n, theta, nullptr, &c));
    run.iterations = opt.get_numevals();
    return run;
  }

 private:
  std::shared_ptr<const Robot> robot_;
  double tolerance_;
  int max_evaluations_;
  std::vector<double> lower_, upper_;
};

}  // namespace

std::unique_ptr<LocalIk> make_slsqp_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                       int max_evaluations) {
  return std::make_unique<SlsqpIk>(std::move(robot), tolerance, max_evaluations);
}

}  // namespace innik
