// The bounded Levenberg–Marquardt: hand-worked box-constrained problems,
// planar arms with joint limits through refine(), and the restart solvers.
#include "solve/bounded_lm.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "innik/core/random.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"
#include "innik/solve/refine.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {
namespace {

// r = A θ − b, a linear least-squares problem.
class Linear final : public LeastSquares {
 public:
  Linear(Eigen::MatrixXd A, Eigen::VectorXd b) : A_(std::move(A)), b_(std::move(b)) {}
  int num_residuals() const override { return static_cast<int>(A_.rows()); }
  int num_parameters() const override { return static_cast<int>(A_.cols()); }
  void evaluate(const double* theta, double* r, double* J) const override {
    const Eigen::Map<const Eigen::VectorXd> t(theta, A_.cols());
    Eigen::Map<Eigen::VectorXd>(r, A_.rows()) = A_ * t - b_;
    if (J) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          J, A_.rows(), A_.cols()) = A_;
    }
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

// Worked by hand: r = [θ0 + θ1 − 2; θ0 − θ1] has its minimum at (1, 1);
// with θ0 <= 0.5 the minimum is on the bound, θ0 = 0.5, and
// d/dθ1 [(θ1 − 1.5)² + (0.5 − θ1)²] = 0 gives θ1 = 1. The cost there is
// 0.25, not 0: a change δ of θ1 changes it by δ², invisible in double below
// δ ≈ √ε · 0.5 ≈ 1e-8, so the free joint is checked to 1e-8 and the bound
// exactly (measured: 1.1e-10 off after 3 steps, then no step can descend).
TEST(BoundedLm, LinearProblemWithActiveBound) {
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, 1, -1;
  const Linear problem(A, Eigen::Vector2d(2, 0));
  const double inf = std::numeric_limits<double>::infinity();
  const double lower[2] = {-inf, -inf}, upper[2] = {0.5, inf};
  double theta[2] = {-3, 4};
  BoundedLmOptions options;
  const BoundedLmResult r = bounded_lm(problem, lower, upper, options, theta);
  EXPECT_DOUBLE_EQ(theta[0], 0.5) << refine_termination_name(r.termination);
  EXPECT_NEAR(theta[1], 1.0, 1e-8) << refine_termination_name(r.termination);
  // Unbounded: the unconstrained minimum.
  double free_theta[2] = {-3, 4};
  bounded_lm(problem, nullptr, nullptr, options, free_theta);
  EXPECT_NEAR(free_theta[0], 1.0, 1e-12);
  EXPECT_NEAR(free_theta[1], 1.0, 1e-12);
}

// ½‖θ − c‖² in a box: the answer is c clamped into the box, and a start
// outside the box is moved in first. The cost at the answer is 8.5, so the
// free coordinate resolves to about √ε (see above).
TEST(BoundedLm, NearestPointOfABox) {
  const Eigen::Vector3d c(2, -5, 0.25);
  const Linear problem(Eigen::Matrix3d::Identity(), c);
  const double lower[3] = {-1, -1, -1}, upper[3] = {1, 1, 1};
  double theta[3] = {7, 7, -7};
  bounded_lm(problem, lower, upper, BoundedLmOptions(), theta);
  EXPECT_DOUBLE_EQ(theta[0], 1.0);
  EXPECT_DOUBLE_EQ(theta[1], -1.0);
  EXPECT_NEAR(theta[2], 0.25, 1e-7);
}

TEST(BoundedLm, TooLargeProblemThrowsNamingIt) {
  const Linear problem(
      Eigen::MatrixXd::Identity(kBoundedLmMaxParameters + 1, kBoundedLmMaxParameters + 1),
      Eigen::VectorXd::Zero(kBoundedLmMaxParameters + 1));
  std::vector<double> theta(kBoundedLmMaxParameters + 1, 0.0);
  EXPECT_THROW(bounded_lm(problem, nullptr, nullptr, BoundedLmOptions(), theta.data()),
               std::invalid_argument);
}

struct Case {
  std::vector<double> truth, seed;
  double pose[2];
};

std::vector<Case> make_cases(const Robot& robot, const JointPrior& prior, int count,
                             std::uint64_t seed, double noise) {
  Rng rng(seed);
  std::vector<Case> cases(static_cast<std::size_t>(count));
  for (Case& c : cases) {
    c.truth.resize(robot.dof());
    c.seed.resize(robot.dof());
    prior.sample(rng, c.truth.data());
    robot.evaluate(c.truth.data(), c.pose, nullptr);
    for (int j = 0; j < robot.dof(); ++j) c.seed[j] = c.truth[j] + noise * rng.normal();
  }
  return cases;
}

double fk_error(const Robot& robot, const std::vector<double>& theta, const double* pose) {
  double f[2];
  robot.evaluate(theta.data(), f, nullptr);
  return std::hypot(f[0] - pose[0], f[1] - pose[1]);
}

// Without limits the bounded LM converges like TinySolver on the paper arms
// (the statistical test of refine_test, with the hard guard).
TEST(RefineBounded, ConvergesOnReachablePosesWithoutLimits) {
  for (int dof : {4, 6}) {
    const PlanarChain arm = paper_arm(dof);
    RefineOptions options;
    options.backend = RefineBackend::kBoundedLM;
    int converged = 0;
    for (const Case& c : make_cases(arm, JointPrior::paper(dof), 1000, 100 + dof, 0.3)) {
      std::vector<double> out(dof);
      const RefineSummary s = refine(arm, nullptr, c.pose, c.seed.data(), out.data(), options);
      EXPECT_EQ(s.backend, RefineBackend::kBoundedLM);
      EXPECT_LE(s.iterations, options.max_iterations);
      if (s.converged) {
        ++converged;
        EXPECT_LE(fk_error(arm, out, c.pose), options.tolerance) << s.brief_report();
      }
    }
    EXPECT_GE(converged, 999) << dof << " joints";
  }
}

// With limits the bounded LM runs as asked (not replaced by ceres::Solve),
// never leaves the box, and converges at least as often as ceres::Solve on
// the same 500 cases of refine_test's LimitsAreRespected.
TEST(RefineBounded, LimitsAreRespectedAndConvergeLikeCeres) {
  for (int n : {4, 5, 6}) {
    const PlanarChain arm = paper_arm(n);
    const JointPrior limits(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 0.5),
                            Eigen::VectorXd::Constant(n, -0.6), Eigen::VectorXd::Constant(n, 0.8));
    RefineOptions bounded, ceres;
    bounded.backend = RefineBackend::kBoundedLM;
    ceres.backend = RefineBackend::kCeresSolve;
    int ours = 0, theirs = 0;
    for (const Case& c : make_cases(arm, limits, 500, 77, 0.3)) {
      std::vector<double> out(n), ref(n);
      const RefineSummary s = refine(arm, &limits, c.pose, c.seed.data(), out.data(), bounded);
      const RefineSummary t = refine(arm, &limits, c.pose, c.seed.data(), ref.data(), ceres);
      EXPECT_EQ(s.backend, RefineBackend::kBoundedLM);
      for (int j = 0; j < n; ++j) {
        ASSERT_GE(out[j], -0.6);
        ASSERT_LE(out[j], 0.8);
      }
      EXPECT_TRUE(s.within_limits);
      EXPECT_LE(s.final_error, s.initial_error + 1e-15);
      if (s.converged) {
        ++ours;
        ASSERT_LE(fk_error(arm, out, c.pose), bounded.tolerance) << s.brief_report();
      }
      theirs += t.converged;
    }
    EXPECT_GE(ours, theirs - 5) << n << " joints: bounded " << ours << ", ceres " << theirs;
    EXPECT_GE(ours, 450) << n << " joints";
  }
}

TEST(RefineBounded, UnreachableTargetIsNotConvergedWithItsBestError) {
  const PlanarChain arm = paper_arm(4);
  const JointPrior limits(Eigen::VectorXd::Zero(4), Eigen::VectorXd::Constant(4, 0.5),
                          Eigen::VectorXd::Constant(4, -0.6), Eigen::VectorXd::Constant(4, 0.8));
  RefineOptions options;
  options.backend = RefineBackend::kBoundedLM;
  const double pose[2] = {0.0, -2.4};  // within reach, but only with θ0 < -0.6
  const double seed[4] = {0.1, 0.1, 0.1, 0.1};
  double out[4];
  const RefineSummary s = refine(arm, &limits, pose, seed, out, options);
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.within_limits);
  EXPECT_TRUE(std::isfinite(s.final_error));
  EXPECT_LT(s.final_error, s.initial_error);
}

TEST(RefineBounded, NameRoundTrips) {
  EXPECT_STREQ(refine_backend_name(RefineBackend::kBoundedLM), "bounded");
  EXPECT_EQ(refine_backend_from_name("bounded"), RefineBackend::kBoundedLM);
}

}  // namespace
}  // namespace innik
