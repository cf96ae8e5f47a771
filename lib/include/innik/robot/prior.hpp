// The joint prior: where training data and Newton–Raphson seeds come from.
//
// Per-joint Gaussian N(mean_j, std_j²), independent across joints. The paper
// writes the prior as N(0, 0.5); we read 0.5 as the standard deviation, as
// Ardizzone et al. 2019 did for their arm (σ = 1/2). Optional per-joint
// limits truncate the Gaussian (sampling never leaves them) and become
// parameter bounds in refinement.
#pragma once

#include <Eigen/Core>

#include "innik/core/random.hpp"

namespace innik {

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

  int dof() const { return static_cast<int>(mean_.size()); }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& std() const { return std_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  bool has_limits() const { return has_limits_; }
  // True when theta (dof) is within the limits.
  bool within_limits(const double* theta) const;

  // Draws one joint vector into theta (dof values). Truncated joints use
  // inverse-CDF sampling, so each draw consumes a fixed number of uniforms.
  void sample(Rng& rng, double* theta) const;

 private:
  void validate() const;
  Eigen::VectorXd mean_, std_, lower_, upper_;
  // Standard-normal CDF of the limits, per joint (0 and 1 when unlimited).
  Eigen::VectorXd cdf_lower_, cdf_upper_;
  bool has_limits_ = false;
};

}  // namespace innik
