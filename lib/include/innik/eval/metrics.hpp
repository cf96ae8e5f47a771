// Evaluation metrics, the paper's protocol first (Sec. 4, "Evaluation
// Metrics"): for each test pose draw 10 latent vectors, invert the INN on
// [pose, z], run the forward kinematics and report the RMSE of the
// end-effector position.
//
// RMSE here is Euclidean, sqrt(mean ‖fk(θ̂) − x‖²) over all poses × samples.
// The per-coordinate figure sqrt(mean over poses, samples and coordinates of
// (fk(θ̂)_c − x_c)²) = Euclidean/√m is reported beside it: the paper's INN 1
// column matches that definition (see docs/method.md).
#pragma once

#include <cstdint>
#include <string>

#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"

namespace innik {

struct IkErrorStats {
  std::int64_t count = 0;                  // poses × samples evaluated
  double rmse = -1;                        // Euclidean
  double rmse_coordinate = -1;             // Euclidean / √m (per coordinate)
  Eigen::VectorXd rmse_per_coordinate;     // one per pose coordinate
  double median = -1, p95 = -1, max = -1;  // of the Euclidean error
};

// Errors of joint vectors thetas (N×n) against targets (N×m).
IkErrorStats ik_error_stats(const Robot& robot, const RowMatrixXd& thetas,
                            const RowMatrixXd& targets);

// θ̂ = g⁻¹([pose_i, z_ij]) for every target pose (P×m) and its
// samples_per_pose latents (rows i·S .. i·S+S−1 of z, P·S × d). Runs the INN
// in float, in chunks; returns P·S × n (double).
RowMatrixXd invert_poses(const Inn<float>& inn, const RowMatrixXd& poses, const RowMatrixXd& z,
                         int samples_per_pose);

// [x̂, z] = g(θ) for a batch (N×n), in float, in chunks.
RowMatrixXd forward_inn(const Inn<float>& inn, const RowMatrixXd& thetas);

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
