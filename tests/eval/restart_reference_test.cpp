#include "innik/eval/restart_reference.hpp"

#include <gtest/gtest.h>

#include "expect_invalid.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {
namespace {

using testing::expect_invalid;

std::shared_ptr<const Robot> panda() {
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf", UrdfOptions{});
}

Eigen::VectorXd target_of(const Robot& robot, std::initializer_list<double> theta) {
  Eigen::VectorXd t(7);
  int i = 0;
  for (double v : theta) t[i++] = v;
  return robot.forward(t);
}

RestartReferenceOptions small() {
  RestartReferenceOptions o;
  o.solutions = 60;
  return o;
}

TEST(RestartReference, RowsAreDistinctExactSolutionsWithinTheLimits) {
  const auto robot = panda();
  const Eigen::VectorXd target = target_of(*robot, {0.2, -0.4, 0.3, -1.9, 0.1, 1.6, -0.5});
  const RestartReferenceOptions o = small();
  const RowMatrixXd ref = restart_reference(robot, target, o);
  ASSERT_EQ(ref.rows(), o.solutions);
  for (Eigen::Index i = 0; i < ref.rows(); ++i) {
    const Eigen::VectorXd theta = ref.row(i).transpose();
    EXPECT_TRUE(within_robot_limits(*robot, theta.data())) << "row " << i;
    Eigen::VectorXd e(robot->error_dim());
    robot->pose_error(theta.data(), target.data(), e.data(), nullptr);
    EXPECT_LE(e.norm(), o.tolerance) << "row " << i;
    for (Eigen::Index j = 0; j < i; ++j) {
      EXPECT_GT((ref.row(i) - ref.row(j)).cwiseAbs().maxCoeff(), o.distinct) << i << ", " << j;
    }
  }
  // The draws are independent: the second sample is not the first again.
  const RowMatrixXd other = restart_reference(robot, target, o, 1);
  EXPECT_GT((other.row(0) - ref.row(0)).norm(), o.distinct);
}

// A second restart sample of the same target scores near zero against the
// reference (the floor; slightly negative, as each sample is spread more
// evenly than i.i.d. draws by the distinctness rule); the solutions of
// another target score far above it. Three seeds, so the margin is no luck.
TEST(RestartReference, MmdSeparatesTheSolutionSetFromAnotherTargets) {
  const auto robot = panda();
  const Eigen::VectorXd a = target_of(*robot, {0.2, -0.4, 0.3, -1.9, 0.1, 1.6, -0.5});
  const Eigen::VectorXd b = target_of(*robot, {-1.2, 0.5, -0.8, -2.4, 1.0, 2.5, 1.2});
  for (std::uint64_t seed : {0, 1, 2}) {
    RestartReferenceOptions o;
    o.solutions = 150;  // the floor's spread over seeds is about 0.02 here (0.04 at 60)
    o.seed = seed;
    const std::vector<PosteriorTarget> refs{PosteriorTarget(restart_reference(robot, a, o))};
    const RestartMmd floor = restart_mmd(refs, restart_reference(robot, a, o, 1));
    const RestartMmd far = restart_mmd(refs, restart_reference(robot, b, o, 1));
    EXPECT_EQ(floor.targets, 1);
    EXPECT_LT(std::abs(floor.mmd), 0.06) << "seed " << seed;
    EXPECT_GT(far.mmd, 0.3) << "seed " << seed;
  }
}

TEST(RestartReference, UnreachableTargetGivesNoRows) {
  const auto robot = panda();
  Eigen::VectorXd far(7);
  far << 3.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0;  // 3 m out; Panda reaches about 0.86 m
  RestartReferenceOptions o = small();
  o.time_cap = 0.05;
  EXPECT_EQ(restart_reference(robot, far, o).rows(), 0);
}

TEST(RestartReference, BadInputNamesWhatIsWrong) {
  const auto robot = panda();
  const Eigen::VectorXd target = target_of(*robot, {0.2, -0.4, 0.3, -1.9, 0.1, 1.6, -0.5});
  RestartReferenceOptions o = small();
  o.solutions = 5;
  expect_invalid([&] { restart_reference(robot, target, o); }, "solutions");
  o = small();
  o.time_cap = 0;
  expect_invalid([&] { restart_reference(robot, target, o); }, "time_cap");
  expect_invalid([&] { restart_reference(nullptr, target, small()); }, "robot");
  expect_invalid([&] { restart_reference(robot, Eigen::VectorXd::Zero(3), small()); }, "target");
  const std::vector<PosteriorTarget> refs{PosteriorTarget(restart_reference(robot, target, small()))};
  expect_invalid([&] { restart_mmd({}, RowMatrixXd::Zero(4, 7)); }, "references");
  expect_invalid([&] { restart_mmd(refs, RowMatrixXd::Zero(0, 7)); }, "samples");
  expect_invalid([&] { restart_mmd(refs, RowMatrixXd::Zero(4, 6)); }, "solutions");
}

}  // namespace
}  // namespace innik
