// The joint prior: where training data and Newton–Raphson seeds come from.
//
// Two kinds, independent across joints. kUniform: uniform within the joint
// limits, the default for spatial chains (the convention of IKFlow and
// TRAC-IK's benchmark). kGaussian: per-joint N(mean_j, std_j²). The paper
// writes the prior as N(0, 0.5); we read 0.5 as the standard deviation, as
// Ardizzone et al. 2019 did for their arm (σ = 1/2). Optional per-joint
// limits truncate the Gaussian (sampling never leaves them) and become
// parameter bounds in refinement.
#pragma once

#include <string>
#include <utility>

#include <Eigen/Core>

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {

enum class PriorKind { kGaussian, kUniform };

// The one "uniform within the limits" rule (uniform priors, restart starts,
// bench targets): the interval a joint's draws span is [lower, upper] when
// both are finite, one turn from the finite bound of a one-sided joint, and
// [-π, π] for an unbounded one. lower < upper, neither NaN.
std::pair<double, double> uniform_interval(double lower, double upper);
// One draw of every joint of robot uniform on its uniform_interval.
void uniform_within_limits(const Robot& robot, Rng& rng, double* theta);
// One draw uniform on [lo, hi] (finite, lo <= hi), never above hi.
inline double uniform_on(double lo, double hi, Rng& rng) {
  const double t = lo + (hi - lo) * rng.uniform();
  return t < hi ? t : hi;
}

class JointPrior {
 public:
  // mean and std (rad) of each joint; lower/upper (rad) default to ±∞.
  // Throws std::invalid_argument naming the argument when sizes differ,
  // std <= 0, values are not finite, lower > upper, or a truncation interval
  // holds too little probability (< 1e-6) to sample from.
  JointPrior(Eigen::VectorXd mean, Eigen::VectorXd std);
  JointPrior(Eigen::VectorXd mean, Eigen::VectorXd std, Eigen::VectorXd lower,
             Eigen::VectorXd upper);

  // The paper's prior for an n-joint arm: mean 0, std 0.5, no limits.
  static JointPrior paper(int dof, double std = 0.5);
  // Uniform within [lower, upper] (rad or m), e.g. a robot's
  // lower_limits()/upper_limits(). An unbounded side samples one full turn
  // from the other ([−π, π] when both are unbounded; the limits stay
  // infinite). mean() and std() are those of the sampled interval. Throws
  // std::invalid_argument naming lower/upper when sizes differ, a value is
  // NaN, or lower >= upper.
  static JointPrior uniform(Eigen::VectorXd lower, Eigen::VectorXd upper);
  PriorKind kind() const { return kind_; }

  int dof() const { return static_cast<int>(mean_.size()); }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& std() const { return std_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  bool has_limits() const { return has_limits_; }
  // True when theta (dof) is within the limits.
  bool within_limits(const double* theta) const;

  // Draws one joint vector into theta (dof values). Truncated Gaussian
  // joints use inverse-CDF sampling, so each draw consumes a fixed number of
  // uniforms; uniform joints use one uniform each.
  void sample(Rng& rng, double* theta) const;

 private:
  void validate() const;
  Eigen::VectorXd mean_, std_, lower_, upper_;
  // Standard-normal CDF of the limits, per joint (0 and 1 when unlimited).
  Eigen::VectorXd cdf_lower_, cdf_upper_;
  bool has_limits_ = false;
  PriorKind kind_ = PriorKind::kGaussian;
  // kUniform: the sampled interval per joint (finite).
  Eigen::VectorXd sample_lower_, sample_upper_;
};

// The prior a robot's training data is drawn from, by name: "uniform"
// (within the limits; URDF chains only), "gaussian" (the paper's N(0, 0.5²),
// truncated to a chain's limits) or "" for the robot's default: the paper's
// Gaussian for a planar arm, uniform within the limits for any other chain
// (IKFlow's and TRAC-IK's convention). Throws std::invalid_argument naming
// "prior" for another name or "uniform" on a planar arm.
JointPrior prior_for(const std::string& kind, const Robot& robot);
// prior_for("", robot).
JointPrior default_prior(const Robot& robot);

}  // namespace innik
