#include "innik/nn/conditional_sampling.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace innik {

void fill_conditions(const ConditionalInn<float>& net, const Robot& robot, const double* poses,
                     Eigen::Index rows, float noise_level, RowMat<float>& cond) {
  const int m = robot.pose_dim(), f = robot.pose_feature_dim();
  const int c = net.cond_dim();
  if (f + (net.config().softflow ? 1 : 0) != c) {
    throw std::invalid_argument("net: conditioned on " + std::to_string(c) +
                                " features, the robot gives " + std::to_string(f));
  }
  if (cond.rows() != rows || cond.cols() != c) cond.resize(rows, c);
  constexpr int kStack = 32;
  double stack[kStack];
  std::vector<double> heap(f > kStack ? f : 0);
  double* feat = f > kStack ? heap.data() : stack;
  const Eigen::VectorXd& mean = net.cond_mean();
  const Eigen::VectorXd& std = net.cond_std();
  for (Eigen::Index r = 0; r < rows; ++r) {
    robot.pose_features(poses + r * m, feat);
    for (int i = 0; i < f; ++i) cond(r, i) = static_cast<float>((feat[i] - mean[i]) / std[i]);
    if (net.config().softflow) cond(r, f) = noise_level;
  }
}

void sample_conditional(const ConditionalInn<float>& net, const Robot& robot, const double* pose,
                        int k, double temperature, Rng& rng, ConditionalSampleWorkspace& ws) {
  if (!(temperature > 0) || !std::isfinite(temperature)) {
    throw std::invalid_argument("temperature: must be finite and > 0, got " +
                                std::to_string(temperature));
  }
  if (k < 1) throw std::invalid_argument("k: must be >= 1, got " + std::to_string(k));
  const int n = net.dim();
  if (ws.cond.rows() != k || ws.cond.cols() != net.cond_dim()) ws.cond.resize(k, net.cond_dim());
  fill_conditions(net, robot, pose, 1, 0.0f, ws.cond_row);
  for (Eigen::Index r = 0; r < k; ++r) ws.cond.row(r) = ws.cond_row.row(0);
  if (ws.z.rows() != k || ws.z.cols() != n) ws.z.resize(k, n);
  if (ws.theta.rows() != k || ws.theta.cols() != n) ws.theta.resize(k, n);
  for (Eigen::Index i = 0; i < ws.z.size(); ++i) {
    ws.z.data()[i] = static_cast<float>(temperature * rng.normal());
  }
  net.inverse(ws.z, ws.cond, ws.theta, ws.net);
}

RowMatrixXd sample_conditional_rows(const ConditionalInn<float>& net, const Robot& robot,
                                    const RowMatrixXd& poses, double temperature,
                                    std::uint64_t seed) {
  if (poses.cols() != robot.pose_dim()) {
    throw std::invalid_argument("poses: expected " + std::to_string(robot.pose_dim()) +
                                " columns, got " + std::to_string(poses.cols()));
  }
  if (!(temperature > 0) || !std::isfinite(temperature)) {
    throw std::invalid_argument("temperature: must be finite and > 0, got " +
                                std::to_string(temperature));
  }
  const Eigen::Index P = poses.rows();
  RowMat<float> cond, z(P, net.dim()), theta(P, net.dim());
  fill_conditions(net, robot, poses.data(), P, 0.0f, cond);
  Rng rng(seed);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    z.data()[i] = static_cast<float>(temperature * rng.normal());
  }
  ConditionalInn<float>::Workspace ws;
  net.inverse(z, cond, theta, ws);
  return theta.leftCols(net.dof()).cast<double>();
}

}  // namespace innik
