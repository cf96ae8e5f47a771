#include "innik/solve/kdl_ik.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "robot/kdl_chain.hpp"

namespace innik {
namespace {

// A KDL position solver's return code in refinement's terms.
RefineTermination termination_of(int rc) {
  switch (rc) {
    case KDL::SolverI::E_NOERROR:
      return RefineTermination::kReachedTolerance;
    case KDL::SolverI::E_MAX_ITERATIONS_EXCEEDED:
      return RefineTermination::kMaxIterations;
    case KDL::ChainIkSolverPos_LMA::E_GRADIENT_JOINTS_TOO_SMALL:
      return RefineTermination::kGradientTolerance;
    case KDL::ChainIkSolverPos_LMA::E_INCREMENT_JOINTS_TOO_SMALL:
      return RefineTermination::kParameterTolerance;
    default:
      return rc > 0 ? RefineTermination::kReachedTolerance : RefineTermination::kFailure;
  }
}

using Clock = std::chrono::steady_clock;

void check_full(const SpatialChain* robot) {
  if (!robot) throw std::invalid_argument("robot: null");
  if (robot->task() != PoseTask::kFull) {
    throw std::invalid_argument("robot: KDL's solvers need the full 6-D pose task");
  }
}

KDL::Frame to_frame(const double* target) {
  // [x, y, z, qw, qx, qy, qz]; KDL::Rotation::Quaternion takes x, y, z, w.
  const double norm = std::sqrt(target[3] * target[3] + target[4] * target[4] +
                                target[5] * target[5] + target[6] * target[6]);
  return KDL::Frame(KDL::Rotation::Quaternion(target[4] / norm, target[5] / norm, target[6] / norm,
                                              target[3] / norm),
                    KDL::Vector(target[0], target[1], target[2]));
}

double error_norm(const Robot& robot, const double* theta, const double* target) {
  Eigen::VectorXd e(robot.error_dim());
  robot.pose_error(theta, target, e.data(), nullptr);
  return e.norm();
}

// What both KDL methods share: the chain, limits and array conversions.
class KdlBase : public LocalIk {
 public:
  explicit KdlBase(std::shared_ptr<const SpatialChain> robot)
      : robot_((check_full(robot.get()), std::move(robot))),
        chain_(to_kdl_chain(*robot_)),
        lower_(robot_->dof()),
        upper_(robot_->dof()),
        q_(robot_->dof()),
        result_(robot_->dof()) {
    // Element by element, never an Eigen assignment that may move or
    // reallocate JntArray::data: KDL's .so allocates it with 16-byte Eigen
    // alignment, while this library may be built with -march=native
    // (AVX-512: 64-byte, Eigen's own aligned malloc), and freeing one kind
    // with the other corrupts the heap (measured: a crash in the
    // constructor when lower_.data was move-assigned).
    const Eigen::VectorXd lo = robot_->lower_limits(), hi = robot_->upper_limits();
    for (int j = 0; j < robot_->dof(); ++j) {
      lower_(j) = lo[j];
      upper_(j) = hi[j];
    }
  }
  const Robot& robot() const override { return *robot_; }

 protected:
  void clamp_into(const Eigen::VectorXd& from, double* theta) const {
    for (int j = 0; j < robot_->dof(); ++j) {
      theta[j] = std::clamp(from[j], lower_.data[j], upper_.data[j]);
    }
  }
  std::shared_ptr<const SpatialChain> robot_;
  KDL::Chain chain_;
  KDL::JntArray lower_, upper_;
  // KDL's solvers keep their work arrays inside: LocalIk promises
  // thread-safe runs, so one run at a time per instance.
  mutable std::mutex run_mutex_;
  mutable KDL::JntArray q_, result_;
};

class KdlNrJl final : public KdlBase {
 public:
  KdlNrJl(std::shared_ptr<const SpatialChain> robot, double tolerance, double time_cap)
      : KdlBase(std::move(robot)),
        time_cap_(time_cap),
        fk_(chain_),
        vel_(chain_),
        ik_(chain_, lower_, upper_, fk_, vel_, 1, tolerance / std::sqrt(6.0)) {
    if (!(tolerance > 0)) throw std::invalid_argument("tolerance: must be > 0");
    if (!(time_cap > 0)) throw std::invalid_argument("time_cap: must be > 0");
  }
  std::string name() const override { return "kdl-nr-jl"; }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    const std::lock_guard<std::mutex> lock(run_mutex_);
    const auto t0 = Clock::now();
    const KDL::Frame goal = to_frame(target);
    const int n = robot_->dof();
    Eigen::VectorXd s = Eigen::Map<const Eigen::VectorXd>(start, n);
    clamp_into(s, result_.data.data());
    LocalRun run;
    run.start_error = error_norm(*robot_, result_.data.data(), target);
    run.iterations = 0;
    int rc = -1;
    do {
      q_ = result_;
      rc = ik_.CartToJnt(q_, goal, result_);
      ++run.iterations;
    } while (rc < 0 && std::chrono::duration<double>(Clock::now() - t0).count() < time_cap_);
    run.termination = termination_of(rc);
    clamp_into(result_.data, theta);
    run.error = error_norm(*robot_, theta, target);
    return run;
  }

 private:
  double time_cap_;
  mutable KDL::ChainFkSolverPos_recursive fk_;
  mutable KDL::ChainIkSolverVel_pinv vel_;
  mutable KDL::ChainIkSolverPos_NR_JL ik_;
};

class KdlLma final : public KdlBase {
 public:
  KdlLma(std::shared_ptr<const SpatialChain> robot, double tolerance, int max_iterations)
      : KdlBase(std::move(robot)), ik_(chain_, tolerance / std::sqrt(6.0), max_iterations) {
    if (!(tolerance > 0)) throw std::invalid_argument("tolerance: must be > 0");
    if (max_iterations < 1) throw std::invalid_argument("max_iterations: must be >= 1");
  }
  std::string name() const override { return "kdl-lma"; }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    const std::lock_guard<std::mutex> lock(run_mutex_);
    const int n = robot_->dof();
    clamp_into(Eigen::Map<const Eigen::VectorXd>(start, n), q_.data.data());
    LocalRun run;
    run.start_error = error_norm(*robot_, q_.data.data(), target);
    run.termination = termination_of(ik_.CartToJnt(q_, to_frame(target), result_));
    run.iterations = ik_.lastNrOfIter;
    clamp_into(result_.data, theta);
    run.error = error_norm(*robot_, theta, target);
    return run;
  }

 private:
  mutable KDL::ChainIkSolverPos_LMA ik_;
};

}  // namespace

std::unique_ptr<LocalIk> make_kdl_nr_jl_ik(std::shared_ptr<const SpatialChain> robot,
                                           double tolerance, double time_cap) {
  return std::make_unique<KdlNrJl>(std::move(robot), tolerance, time_cap);
}

std::unique_ptr<LocalIk> make_kdl_lma_ik(std::shared_ptr<const SpatialChain> robot,
                                         double tolerance, int max_iterations) {
  return std::make_unique<KdlLma>(std::move(robot), tolerance, max_iterations);
}

}  // namespace innik
