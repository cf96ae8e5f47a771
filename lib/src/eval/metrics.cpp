#include "innik/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace innik {
namespace {

constexpr Eigen::Index kChunk = 4096;  // rows per INN pass

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

IkErrorStats ik_error_stats(const Robot& robot, const RowMatrixXd& thetas,
                            const RowMatrixXd& targets) {
  const int m = robot.pose_dim();
  if (thetas.cols() != robot.dof() || targets.cols() != m || thetas.rows() != targets.rows()) {
    throw std::invalid_argument("thetas/targets: expected N×dof and N×pose_dim");
  }
  IkErrorStats s;
  s.count = thetas.rows();
  std::vector<double> err(s.count);
  Eigen::VectorXd sq = Eigen::VectorXd::Zero(m);
  std::vector<double> pose(m);
  for (Eigen::Index i = 0; i < s.count; ++i) {
    robot.evaluate(thetas.row(i).data(), pose.data(), nullptr);
    double e2 = 0;
    for (int c = 0; c < m; ++c) {
      const double d = pose[c] - targets(i, c);
      sq[c] += d * d;
      e2 += d * d;
    }
    err[i] = std::sqrt(e2);
  }
  if (s.count == 0) return s;
  s.rmse_per_coordinate = (sq / double(s.count)).cwiseSqrt();
  s.rmse = std::sqrt(sq.sum() / double(s.count));
  s.rmse_coordinate = s.rmse / std::sqrt(double(m));
  s.max = *std::max_element(err.begin(), err.end());
  s.median = quantile(err, 0.5);
  s.p95 = quantile(std::move(err), 0.95);
  return s;
}

RowMatrixXd invert_poses(const Inn<float>& inn, const RowMatrixXd& poses, const RowMatrixXd& z,
                         int samples_per_pose) {
  const int n = inn.dim(), m = static_cast<int>(poses.cols()), d = n - m;
  const Eigen::Index rows = poses.rows() * samples_per_pose;
  if (samples_per_pose < 1 || z.rows() != rows || z.cols() != d) {
    throw std::invalid_argument("z: expected " + std::to_string(rows) + "×" + std::to_string(d) +
                                " latents");
  }
  RowMatrixXd out(rows, n);
  Inn<float>::Workspace ws;
  RowMat<float> in, res;
  for (Eigen::Index start = 0; start < rows; start += kChunk) {
    const Eigen::Index b = std::min(kChunk, rows - start);
    in.resize(b, n);
    res.resize(b, n);
    for (Eigen::Index r = 0; r < b; ++r) {
      in.row(r).head(m) = poses.row((start + r) / samples_per_pose).cast<float>();
      in.row(r).tail(d) = z.row(start + r).cast<float>();
    }
    inn.inverse(in, res, ws);
    out.middleRows(start, b) = res.cast<double>();
  }
  return out;
}

RowMatrixXd forward_inn(const Inn<float>& inn, const RowMatrixXd& thetas) {
  const int n = inn.dim();
  if (thetas.cols() != n) throw std::invalid_argument("thetas: wrong number of joints");
  RowMatrixXd out(thetas.rows(), n);
  Inn<float>::Workspace ws;
  RowMat<float> in, res;
  for (Eigen::Index start = 0; start < thetas.rows(); start += kChunk) {
    const Eigen::Index b = std::min(kChunk, thetas.rows() - start);
    in = thetas.middleRows(start, b).cast<float>();
    res.resize(b, n);
    inn.forward(in, res, ws);
    out.middleRows(start, b) = res.cast<double>();
  }
  return out;
}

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
  model.validate();
  const Robot& robot = *model.robot;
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
  r.density = density_kind_name(model.density->kind());

  // The model's own density, per pose (conditional densities use the pose).
  Rng rng(derive_seed(options.seed, 0));
  RowMatrixXd z(P * S, d);
  for (Eigen::Index i = 0; i < P; ++i) {
    model.density->sample(rng, S, poses.row(i).data(), z.row(i * S).data());
  }
  r.own_density = ik_error_stats(robot, invert_poses(model.inn, poses, z, S), targets);

  Rng normal_rng(derive_seed(options.seed, 1));
  for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = normal_rng.normal();
  r.standard_normal = ik_error_stats(robot, invert_poses(model.inn, poses, z, S), targets);

  const RowMatrixXd out = forward_inn(model.inn, thetas);
  const RowMatrixXd z_true = out.rightCols(d);
  r.oracle_z = ik_error_stats(robot, invert_poses(model.inn, poses, z_true, 1), poses);
  r.forward_rmse = std::sqrt((out.leftCols(m) - poses).squaredNorm() / double(P));
  r.latent_mean = z_true.colwise().mean().transpose();
  r.latent_std = ((z_true.rowwise() - r.latent_mean.transpose()).array().square().colwise().sum() /
                  double(std::max<Eigen::Index>(1, P - 1)))
                     .sqrt()
                     .transpose();
  return r;
}

}  // namespace innik
