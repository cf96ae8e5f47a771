// Reachable planar IK problems and checks on refined solutions, shared by
// the refinement tests (tests/solve/refine*_test.cpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/refine.hpp"

namespace innik::testing {

// A reachable IK problem: pose = fk(truth), truth ~ prior, and a seed near
// the truth (what a trained INN hands to refinement).
struct Case {
  std::vector<double> truth, seed;
  double pose[2];
};

inline std::vector<Case> make_cases(const Robot& robot, const JointPrior& prior, int count,
                                    std::uint64_t seed, double noise = 0.3) {
  Rng rng(seed);
  std::vector<Case> cases(static_cast<std::size_t>(count));
  const int n = robot.dof();
  for (Case& c : cases) {
    c.truth.resize(n);
    c.seed.resize(n);
    prior.sample(rng, c.truth.data());
    robot.evaluate(c.truth.data(), c.pose, nullptr);
    for (int j = 0; j < n; ++j) c.seed[j] = c.truth[j] + noise * rng.normal();
  }
  return cases;
}

inline double fk_error(const Robot& robot, const std::vector<double>& theta, const double* pose) {
  double f[2];
  robot.evaluate(theta.data(), f, nullptr);
  return std::hypot(f[0] - pose[0], f[1] - pose[1]);
}

inline double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    sum += (a[j] - b[j]) * (a[j] - b[j]);
  }
  return std::sqrt(sum);
}

inline bool all_finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

inline RefineOptions with_backend(RefineBackend backend) {
  RefineOptions options;
  options.backend = backend;
  return options;
}

}  // namespace innik::testing
