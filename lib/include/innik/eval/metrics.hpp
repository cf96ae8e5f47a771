// The paper's evaluation protocol (Sec. 4, "Evaluation Metrics") on a
// model: for each test pose draw 10 latent vectors, invert the INN on
// [pose, z], run the forward kinematics and report the RMSE of the
// end-effector position (robot/ik_error.hpp defines the statistics).
#pragma once

#include <cstdint>
#include <string>

#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"
#include "innik/nn/inn_batch.hpp"
#include "innik/robot/ik_error.hpp"

namespace innik {

struct EvalOptions {
  int samples_per_pose = 10;   // the paper's 10
  std::uint64_t seed = 0;      // latent draws
  std::int64_t max_poses = 0;  // 0: every test pose
  bool is_valid(std::string* why) const;
};

struct EvalReport {
  std::int64_t test_poses = 0;
  int samples_per_pose = 0;
  std::string density;           // the model's own density kind
  IkErrorStats own_density;      // z ~ the model's density (the paper's protocol)
  IkErrorStats standard_normal;  // z ~ N(0, I)
  IkErrorStats oracle_z;         // z = g_z(θ_test): how good the inverse is when z is right
  double forward_rmse = -1;      // Euclidean RMSE of g_x(θ_test) against f(θ_test)
  Eigen::VectorXd latent_mean, latent_std;  // of z = g_z(θ_test)
};

// The paper's protocol on the test split. Throws std::invalid_argument when
// the data does not fit the model.
EvalReport evaluate_model(const IkModel& model, const Dataset& test, const EvalOptions& options);

}  // namespace innik
