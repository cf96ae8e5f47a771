// SpatialChain against KDL (an independent implementation of the same
// kinematics), against central differences, and against PlanarChain.
#include "innik/robot/spatial_chain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>
#include <thread>

#include "expect_invalid.hpp"
#include "innik/robot/urdf.hpp"
#include "robot/kdl_chain.hpp"

namespace innik {
namespace {

using innik::testing::expect_invalid;

std::string robot_path(const std::string& name) {
  return std::string(INNIK_SOURCE_DIR) + "/robots/" + name + ".urdf";
}

// Uniform within the limits; a full turn for continuous joints.
Eigen::VectorXd random_theta(const SpatialChain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd theta(chain.dof());
  for (int j = 0; j < chain.dof(); ++j) {
    double lo = chain.joints()[j].lower, hi = chain.joints()[j].upper;
    if (!std::isfinite(lo) || !std::isfinite(hi)) lo = -M_PI, hi = M_PI;
    theta[j] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return theta;
}

using RowJ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class ShippedRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedRobot, AgreesWithKdlOnTenThousandConfigurations) {
  const auto chain = load_urdf(robot_path(GetParam()));
  const KDL::Chain kdl = to_kdl_chain(*chain);
  ASSERT_EQ(static_cast<int>(kdl.getNrOfJoints()), chain->dof());
  KDL::ChainFkSolverPos_recursive fk(kdl);
  KDL::ChainJntToJacSolver jac(kdl);
  const int n = chain->dof();
  KDL::JntArray q(n);
  KDL::Frame frame;
  KDL::Jacobian J_kdl(n);
  RowJ J(6, n);
  std::mt19937_64 rng(15);
  double max_pose = 0, max_jac = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const Eigen::VectorXd theta = random_theta(*chain, rng);
    for (int j = 0; j < n; ++j) q(j) = theta[j];
    ASSERT_GE(fk.JntToCart(q, frame), 0);
    ASSERT_GE(jac.JntToJac(q, J_kdl), 0);
    Eigen::Isometry3d T;
    chain->tip_pose(theta.data(), &T, J.data());
    for (int r = 0; r < 3; ++r) {
      max_pose = std::max(max_pose, std::abs(T.translation()[r] - frame.p(r)));
      for (int c = 0; c < 3; ++c) {
        max_pose = std::max(max_pose, std::abs(T.linear()(r, c) - frame.M(r, c)));
      }
    }
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < n; ++c) max_jac = std::max(max_jac, std::abs(J(r, c) - J_kdl(r, c)));
    }
  }
  std::printf("%s: max |FK - KDL| %.3g, max |J - KDL J| %.3g over 10^4 configurations\n",
              GetParam(), max_pose, max_jac);
  EXPECT_LT(max_pose, 1e-12);
  EXPECT_LT(max_jac, 1e-12);
}

// Central differences of a vector function, column by column (h = 1e-6:
// truncation ~h² and roundoff ~1e-16/h both near 1e-10).
RowJ numeric_jacobian(int rows, const Eigen::VectorXd& theta,
                      const std::function<void(const double*, double*)>& f) {
  RowJ J(rows, theta.size());
  Eigen::VectorXd up(rows), down(rows), probe = theta;
  const double h = 1e-6;
  for (Eigen::Index c = 0; c < theta.size(); ++c) {
    probe[c] = theta[c] + h;
    f(probe.data(), up.data());
    probe[c] = theta[c] - h;
    f(probe.data(), down.data());
    probe[c] = theta[c];
    J.col(c) = (up - down) / (2 * h);
  }
  return J;
}

TEST_P(ShippedRobot, EvaluateJacobianMatchesCentralDifferences) {
  for (PoseTask task : {PoseTask::kFull, PoseTask::kPosition}) {
    UrdfOptions options;
    options.task = task;
    const auto chain = load_urdf(robot_path(GetParam()), options);
    const int m = chain->pose_dim(), n = chain->dof();
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd theta = random_theta(*chain, rng);
      Eigen::VectorXd pose(m);
      RowJ J(m, n);
      chain->evaluate(theta.data(), pose.data(), J.data());
      if (task == PoseTask::kFull) {
        EXPECT_NEAR(pose.tail(4).norm(), 1.0, 1e-14);
        EXPECT_GE(pose[3], 0.0);
        if (pose[3] < 1e-3) continue;  // the sign flip lies within the step
      }
      const RowJ Jn = numeric_jacobian(
          m, theta, [&](const double* t, double* out) { chain->evaluate(t, out, nullptr); });
      EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    }
  }
}

TEST_P(ShippedRobot, PoseErrorJacobianMatchesCentralDifferences) {
  for (PoseTask task : {PoseTask::kFull, PoseTask::kPosition}) {
    UrdfOptions options;
    options.task = task;
    options.weights.position = 2.0;
    options.weights.rotation = 0.5;
    const auto chain = load_urdf(robot_path(GetParam()), options);
    const int d = chain->error_dim(), n = chain->dof();
    std::mt19937_64 rng(4);
    double worst = 0;
    for (int trial = 0; trial < 60; ++trial) {
      const Eigen::VectorXd theta = random_theta(*chain, rng);
      // Targets near (small errors, the series branch of Jr⁻¹) and far.
      Eigen::VectorXd near = theta + (trial % 2 ? 1e-3 : 0.3) * Eigen::VectorXd::Ones(n);
      if (trial % 3 == 0) near = random_theta(*chain, rng);
      Eigen::VectorXd target(chain->pose_dim());
      chain->evaluate(near.data(), target.data(), nullptr);
      Eigen::VectorXd e(d);
      RowJ J(d, n);
      chain->pose_error(theta.data(), target.data(), e.data(), J.data());
      if (task == PoseTask::kFull && e.tail(3).norm() / options.weights.rotation > 3.1) continue;
      const RowJ Jn = numeric_jacobian(d, theta, [&](const double* t, double* out) {
        chain->pose_error(t, target.data(), out, nullptr);
      });
      worst = std::max(worst, (J - Jn).cwiseAbs().maxCoeff());
      EXPECT_LT((J - Jn).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    }
    std::printf("%s %s: max |de/dθ - central differences| %.3g\n", GetParam(),
                task == PoseTask::kFull ? "full" : "position", worst);
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, ShippedRobot,
                         ::testing::Values("panda", "iiwa7", "ur5", "planar4"));

TEST(SpatialChain, ConcurrentCallsGiveTheSerialResults) {
  const auto chain = load_urdf(robot_path("iiwa7"));
  const int n = chain->dof(), count = 2000;
  std::mt19937_64 rng(8);
  RowMatrixXd thetas(count, n);
  for (int i = 0; i < count; ++i) thetas.row(i) = random_theta(*chain, rng).transpose();
  const double target[7] = {0.3, 0.2, 0.6, 0.5, 0.5, 0.5, 0.5};
  RowMatrixXd serial(count, 6), parallel(count, 6);
  for (int i = 0; i < count; ++i) {
    chain->pose_error(thetas.row(i).data(), target, serial.row(i).data(), nullptr);
  }
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = t; i < count; i += 4) {
        chain->pose_error(thetas.row(i).data(), target, parallel.row(i).data(), nullptr);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(serial, parallel);
}

TEST(SpatialChain, PoseErrorIsPositionAndRotationVector) {
  const auto chain = load_urdf(robot_path("panda"));
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(7);
  theta[3] = -1.5;
  const Eigen::Isometry3d T = chain->tip_pose(theta);
  // Target: the tip moved by (0.01, -0.02, 0.03) and turned 0.2 rad about
  // a unit axis u in the base frame: R* = exp(0.2 u) R, so
  // log(R*ᵀR) = −0.2 Rᵀu.
  const Eigen::Vector3d u = Eigen::Vector3d(1, 2, 2) / 3.0;
  const Eigen::Matrix3d R_target = Eigen::AngleAxisd(0.2, u).toRotationMatrix() * T.linear();
  const Eigen::Quaterniond q(R_target);
  const Eigen::Vector3d p = T.translation() + Eigen::Vector3d(0.01, -0.02, 0.03);
  const double target[7] = {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
  double e[6];
  chain->pose_error(theta.data(), target, e, nullptr);
  EXPECT_NEAR(e[0], -0.01, 1e-15);
  EXPECT_NEAR(e[1], 0.02, 1e-15);
  EXPECT_NEAR(e[2], -0.03, 1e-15);
  const Eigen::Vector3d expected = -0.2 * (T.linear().transpose() * u);
  for (int r = 0; r < 3; ++r) EXPECT_NEAR(e[3 + r], expected[r], 1e-14);
  // An unnormalised target quaternion gives the same error.
  const double scaled[7] = {p.x(),          p.y(),          p.z(),         1.0005 * q.w(),
                            1.0005 * q.x(), 1.0005 * q.y(), 1.0005 * q.z()};
  double e2[6];
  chain->pose_error(theta.data(), scaled, e2, nullptr);
  for (int r = 0; r < 6; ++r) EXPECT_NEAR(e2[r], e[r], 1e-15);
}

TEST(SpatialChain, PoseFeaturesArePositionAndTwoRotationColumnsWithoutTheSignJump) {
  const auto chain = load_urdf(robot_path("panda"));
  ASSERT_EQ(chain->pose_feature_dim(), 9);
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::VectorXd theta(7);
    for (int j = 0; j < 7; ++j) theta[j] = u(gen);
    const Eigen::Isometry3d T = chain->tip_pose(theta);
    const Eigen::VectorXd pose = chain->forward(theta);
    double f[9];
    chain->pose_features(pose.data(), f);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(f[r], T.translation()[r], 1e-15);
      EXPECT_NEAR(f[3 + r], T.linear()(r, 0), 1e-14);
      EXPECT_NEAR(f[6 + r], T.linear()(r, 1), 1e-14);
    }
    // q and −q are one rotation: the features agree, the pose vectors do not.
    Eigen::VectorXd flipped = pose;
    flipped.tail(4) *= -1.0;
    double g[9];
    chain->pose_features(flipped.data(), g);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(g[i], f[i], 1e-15);
  }
  UrdfOptions position_only;
  position_only.task = PoseTask::kPosition;
  const auto position_chain = load_urdf(robot_path("panda"), position_only);
  EXPECT_EQ(position_chain->pose_feature_dim(), 3);
}

TEST(SpatialChain, So3LogInvertsExpAndJrInverseIsSmoothAtTheSeriesSwitch) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3d axis(g(rng), g(rng), g(rng));
    axis.normalize();
    const double angle = (trial < 20 ? 1e-9 * trial : 3.1 * (trial % 50) / 50.0);
    const Eigen::Vector3d phi = angle * axis;
    const Eigen::Vector3d back = so3_log(Eigen::AngleAxisd(angle, axis).toRotationMatrix());
    EXPECT_LT((back - phi).norm(), 1e-14) << "angle " << angle;
  }
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Matrix3d below = so3_right_jacobian_inverse((0.05 - 1e-12) * axis);
  const Eigen::Matrix3d above = so3_right_jacobian_inverse((0.05 + 1e-12) * axis);
  // The ½[φ]× term alone moves by 1.41e-12 across the 2e-12 step; a wrong
  // series coefficient would show as a jump of 1e-9 or more.
  EXPECT_LT((below - above).norm(), 2e-12);
  // The inverse of the closed-form right Jacobian
  // Jr = I − (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×².
  for (double t : {0.01, 0.049, 0.051, 0.3, 1.3, 2.5, 3.1}) {
    const Eigen::Vector3d p = t * axis;
    Eigen::Matrix3d S;
    S << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
    const Eigen::Matrix3d Jr = Eigen::Matrix3d::Identity() - (1 - std::cos(t)) / (t * t) * S +
                               (t - std::sin(t)) / (t * t * t) * S * S;
    EXPECT_LT((so3_right_jacobian_inverse(p) * Jr - Eigen::Matrix3d::Identity()).norm(), 1e-12)
        << "angle " << t;
  }
  // Jr⁻¹(φ) φ = φ, and Jr⁻¹(0) = I.
  const Eigen::Vector3d phi = 1.3 * axis;
  EXPECT_LT((so3_right_jacobian_inverse(phi) * phi - phi).norm(), 1e-15);
  EXPECT_EQ(so3_right_jacobian_inverse(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
}

TEST(SpatialChain, PlanarArmUrdfGivesPlanarChainPoses) {
  UrdfOptions options;
  options.task = PoseTask::kPosition;
  const auto chain = load_urdf(robot_path("planar4"), options);
  const PlanarChain arm = paper_arm(4);
  ASSERT_EQ(chain->dof(), 4);
  EXPECT_TRUE(std::isinf(chain->lower_limits()[0]));
  EXPECT_DOUBLE_EQ(chain->reach(), arm.reach());
  std::mt19937_64 rng(6);
  std::normal_distribution<double> g(0.0, 0.5);
  for (int trial = 0; trial < 1000; ++trial) {
    Eigen::VectorXd theta(4);
    for (int j = 0; j < 4; ++j) theta[j] = g(rng);
    const Eigen::VectorXd p = chain->forward(theta), planar = arm.forward(theta);
    const Eigen::MatrixXd J = chain->jacobian(theta), J_planar = arm.jacobian(theta);
    EXPECT_NEAR(p[0], planar[0], 1e-14);
    EXPECT_NEAR(p[1], planar[1], 1e-14);
    EXPECT_EQ(p[2], 0.0);
    EXPECT_LT((J.topRows(2) - J_planar).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(SpatialChain, JointOriginsTraceTheLinks) {
  const auto chain = load_urdf(robot_path("planar4"));
  const double theta[4] = {M_PI / 2, 0, 0, 0};
  Eigen::Matrix3Xd points;
  chain->joint_origins(theta, &points);
  ASSERT_EQ(points.cols(), 6);
  // Straight up the y axis: base, joints at 0, 0.5, 1, 1.5 and the tip at 2.5.
  const double ys[6] = {0, 0, 0.5, 1.0, 1.5, 2.5};
  for (int c = 0; c < 6; ++c) {
    EXPECT_NEAR(points(0, c), 0.0, 1e-15);
    EXPECT_NEAR(points(1, c), ys[c], 1e-15);
  }
  Eigen::Isometry3d T;
  chain->tip_pose(theta, &T, nullptr);
  EXPECT_LT((points.col(5) - T.translation()).norm(), 1e-15);
}

TEST(SpatialChain, ConstructorRefusesBadJoints) {
  SpatialJoint ok;
  ok.name = "j";
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto make = [&](SpatialJoint j) { SpatialChain({j}, I, PoseTask::kFull, PoseWeights{}, "test"); };
  SpatialJoint zero = ok;
  zero.axis.setZero();
  expect_invalid([&] { make(zero); }, "'j': axis");
  SpatialJoint swapped = ok;
  swapped.lower = 1, swapped.upper = -1;
  expect_invalid([&] { make(swapped); }, "lower limit");
  SpatialJoint skewed = ok;
  skewed.origin.linear() << 1, 0.1, 0, 0, 1, 0, 0, 0, 1;
  expect_invalid([&] { make(skewed); }, "origin");
  expect_invalid([&] { SpatialChain({}, I, PoseTask::kFull, PoseWeights{}, "test"); }, "joints");
  expect_invalid(
      [&] {
        SpatialChain({ok}, I, PoseTask::kFull, PoseWeights{0.0, 1.0}, "test");
      },
      "weights");
  // Axes are normalised.
  SpatialJoint scaled = ok;
  scaled.axis = Eigen::Vector3d(0, 0, 5);
  const SpatialChain chain({scaled}, I, PoseTask::kFull, PoseWeights{}, "test");
  EXPECT_EQ(chain.joints()[0].axis, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(chain.id(), "test:full");
}

TEST(SpatialChain, DefaultPoseErrorOfPlanarChainIsPoseMinusTarget) {
  const PlanarChain arm = paper_arm(4);
  const double theta[4] = {0.1, -0.2, 0.3, 0.4}, target[2] = {1.0, 0.5};
  double pose[2], e[2], J[8], J_pose[8];
  arm.evaluate(theta, pose, J_pose);
  arm.pose_error(theta, target, e, J);
  EXPECT_EQ(arm.error_dim(), 2);
  EXPECT_EQ(e[0], pose[0] - 1.0);
  EXPECT_EQ(e[1], pose[1] - 0.5);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(J[k], J_pose[k]);
  EXPECT_TRUE(std::isinf(arm.lower_limits()[2]));
  EXPECT_TRUE(std::isinf(arm.upper_limits()[3]));
}

}  // namespace
}  // namespace innik
