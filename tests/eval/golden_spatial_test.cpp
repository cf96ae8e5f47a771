// Regression test over the committed spatial models: their unrefined seeds
// on 200 fixed Panda targets (joints uniform within the limits, the
// training prior, pushed forward) must stay near what innik eval --robot
// measured when they were committed (docs/conditional.md). An untrained
// network misses by about 700 mm and 125°, so the bounds bind the network.
#include <gtest/gtest.h>

#include "innik/eval/spatial_errors.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/solver.hpp"

namespace innik {
namespace {

struct Case {
  const char* model;
  bool position_only;
  double position_mm;   // the mean measured on 1000 test poses x 10 seeds
  double rotation_deg;  // -1: position only
};

TEST(GoldenSpatial, CommittedPandaModelsKeepTheirSeedErrors) {
  const std::string dir = INNIK_SOURCE_DIR;
  for (const Case c : {Case{"panda-conditional.innik", false, 47.34, 21.93},
                       Case{"panda-position-conditional.innik", true, 60.36, -1},
                       Case{"panda-position-expost.innik", true, 148.63, -1}}) {
    SCOPED_TRACE(c.model);
    UrdfOptions o;
    o.task = c.position_only ? PoseTask::kPosition : PoseTask::kFull;
    const std::shared_ptr<const Robot> robot = load_urdf(dir + "/robots/panda.urdf", o);
    const auto model =
        std::make_shared<const IkModel>(load_model(dir + "/models/" + c.model, robot));
    Rng rng(20261216);
    RowMatrixXd poses(200, robot->pose_dim());
    Eigen::VectorXd theta(robot->dof());
    for (Eigen::Index i = 0; i < poses.rows(); ++i) {
      model->prior().sample(rng, theta.data());
      poses.row(i) = robot->forward(theta).transpose();
    }
    const SpatialErrorStats s = spatial_seed_errors(IkSolver(model), poses, 10);
    // Other targets than eval's: within 20 % of its mean (the mean of 2000
    // seeds moves by a few per cent between target sets).
    EXPECT_NEAR(1e3 * s.position.mean, c.position_mm, 0.2 * c.position_mm);
    if (c.rotation_deg > 0) {
      EXPECT_NEAR(s.rotation.mean * 180 / M_PI, c.rotation_deg, 0.2 * c.rotation_deg);
    }
  }
}

}  // namespace
}  // namespace innik
