#include "innik/eval/metrics.hpp"

#include "innik/core/random_streams.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace innik {
bool EvalOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (samples_per_pose < 1 || samples_per_pose > 100000) {
    msg << "samples_per_pose: must be in [1, 100000], got " << samples_per_pose;
  } else if (max_poses < 0) {
    msg << "max_poses: must be >= 0 (0 = all), got " << max_poses;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

EvalReport evaluate_model(const IkModel& model, const Dataset& test, const EvalOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  if (model.conditional()) {
    // Its figures (own density, N(0, I), oracle z) are the ex-post model's.
    throw std::invalid_argument(
        "model: evaluate_model measures ex-post models; a conditional model is measured by "
        "radius_band_errors and the solution metrics");
  }
  const Robot& robot = model.robot();
  const int m = robot.pose_dim(), d = model.latent_dim();
  if (test.theta.cols() != robot.dof() || test.pose.cols() != m) {
    throw std::invalid_argument("test: data for another robot (" +
                                std::to_string(test.theta.cols()) + " joints)");
  }
  const Eigen::Index P =
      options.max_poses > 0 ? std::min<Eigen::Index>(options.max_poses, test.size()) : test.size();
  const int S = options.samples_per_pose;
  const RowMatrixXd poses = test.pose.topRows(P);
  const RowMatrixXd thetas = test.theta.topRows(P);
  RowMatrixXd targets(P * S, m);
  for (Eigen::Index i = 0; i < P * S; ++i) targets.row(i) = poses.row(i / S);

  EvalReport r;
  r.test_poses = P;
  r.samples_per_pose = S;
  r.density = density_kind_name(model.density().kind());

  // The model's own density, per pose (conditional densities use the pose).
  Rng rng(stream_seed(options.seed, StreamDomain::kEvalLatents));
  RowMatrixXd z(P * S, d);
  for (Eigen::Index i = 0; i < P; ++i) {
    model.density().sample(rng, S, poses.row(i).data(), z.row(i * S).data());
  }
  r.own_density = ik_error_stats(robot, invert_poses(model.inn(), poses, z, S), targets);

  Rng normal_rng(stream_seed(options.seed, StreamDomain::kEvalStandardNormal));
  for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = normal_rng.normal();
  r.standard_normal = ik_error_stats(robot, invert_poses(model.inn(), poses, z, S), targets);

  const RowMatrixXd out = forward_inn(model.inn(), thetas);
  const RowMatrixXd z_true = out.rightCols(d);
  r.oracle_z = ik_error_stats(robot, invert_poses(model.inn(), poses, z_true, 1), poses);
  r.forward_rmse = std::sqrt((out.leftCols(m) - poses).squaredNorm() / double(P));
  r.latent_mean = z_true.colwise().mean().transpose();
  r.latent_std = ((z_true.rowwise() - r.latent_mean.transpose()).array().square().colwise().sum() /
                  double(std::max<Eigen::Index>(1, P - 1)))
                     .sqrt()
                     .transpose();
  return r;
}

}  // namespace innik
