// refine() (refine.hpp) as the restart loop's local method, for the
// settings the fast bounded-LM path does not take: another backend (Ceres
// Solve with bounds) or a pull towards the seed (innik solve --robot
// --backend / --seed-pull).
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "innik/solve/refine.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {
namespace {

// A prior that only carries the robot's limits (refine() reads no more).
JointPrior limits_of(const Robot& robot) {
  const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
  Eigen::VectorXd std(robot.dof());
  for (int j = 0; j < robot.dof(); ++j) {
    std[j] = std::isfinite(hi[j] - lo[j]) ? std::max(hi[j] - lo[j], 1e-3) : 1.0;
  }
  return JointPrior(mid_limits(robot), std, lo, hi);
}

class RefineIk final : public LocalIk {
 public:
  RefineIk(std::shared_ptr<const Robot> robot, RefineOptions options)
      : robot_(std::move(robot)), limits_(limits_of(*robot_)), options_(options) {}
  std::string name() const override {
    return std::string("refine-") + refine_backend_name(options_.backend);
  }
  const Robot& robot() const override { return *robot_; }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    const RefineSummary s = refine(*robot_, &limits_, target, start, theta, options_);
    return LocalRun{s.initial_error, s.final_error, s.iterations};
  }

 private:
  std::shared_ptr<const Robot> robot_;
  JointPrior limits_;
  RefineOptions options_;
};

}  // namespace

std::unique_ptr<LocalIk> make_refine_ik(std::shared_ptr<const Robot> robot,
                                        const RefineOptions& options) {
  if (!robot) throw std::invalid_argument("robot: null");
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  return std::make_unique<RefineIk>(std::move(robot), options);
}

}  // namespace innik
