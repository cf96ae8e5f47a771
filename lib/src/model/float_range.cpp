#include "model/float_range.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "innik/core/random.hpp"
#include "innik/nn/conditional_sampling.hpp"

namespace innik::detail {
namespace {

// Inputs this large leave no headroom: one affine coupling multiplies by up
// to e^clamp and adds a bias, and float ends at 3.4e38.
constexpr double kMaxInput = 1e30;
constexpr int kProbes = 32;
constexpr std::uint64_t kProbeSeed = 0x5eedf10a7;

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void check_input(const char* part, const char* what, double v) {
  if (!std::isfinite(v) || std::abs(v) > kMaxInput) {
    throw std::invalid_argument(
        std::string(part) + ": " + what + " " + text(v) +
        " is beyond the float network's range (|value| <= " + text(kMaxInput) + ")");
  }
}

// A conditional model: its inverse on N(0, I) draws for the poses of prior
// draws must stay finite.
void check_conditional_range(const IkModel& model) {
  const int n = model.robot().dof(), m = model.robot().pose_dim();
  Rng rng(kProbeSeed);
  RowMatrixXd poses(kProbes, m);
  Eigen::VectorXd t(n);
  for (int i = 0; i < kProbes; ++i) {
    model.prior().sample(rng, t.data());
    model.robot().evaluate(t.data(), poses.row(i).data(), nullptr);
    for (int c = 0; c < m; ++c) {
      check_input("robot", "the pose of a prior draw has a value", poses(i, c));
    }
  }
  const RowMatrixXd theta =
      sample_conditional_rows(*model.conditional(), model.robot(), poses, 1.0, kProbeSeed);
  if (!theta.allFinite()) {
    throw std::invalid_argument(
        "conditional: the network's inverse overflows float on prior poses (weights or biases "
        "too large)");
  }
}

}  // namespace

void check_float_range(const IkModel& model) {
  if (model.conditional()) return check_conditional_range(model);
  // θ padded with zeros to the network's width, and [features, z] back
  // (robot/feature_view.hpp).
  const Robot& robot = model.robot();
  const int n = robot.dof(), w = model.network_width(), f = robot.pose_feature_dim(),
            d = w - f;
  Rng rng(kProbeSeed);
  RowMat<float> theta = RowMat<float>::Zero(kProbes, w), x(kProbes, w), out(kProbes, w);
  Eigen::VectorXd t(n), features(f), z(d);
  for (int i = 0; i < kProbes; ++i) {
    model.prior().sample(rng, t.data());
    robot.evaluate_features(t.data(), features.data(), nullptr);
    for (int c = 0; c < f; ++c)
      check_input("robot", "the pose of a prior draw has a value", features[c]);
    model.density().sample(rng, 1, features.data(), z.data());
    for (int c = 0; c < d; ++c) check_input("density", "a latent draw has a value", z[c]);
    theta.row(i).head(n) = t.transpose().cast<float>();
    x.row(i).head(f) = features.transpose().cast<float>();
    x.row(i).tail(d) = z.transpose().cast<float>();
  }
  Inn<float>::Workspace ws;
  model.inn().forward(theta, out, ws);
  if (!out.allFinite()) {
    throw std::invalid_argument(
        "inn: the network's forward pass overflows float on prior draws (weights or biases too "
        "large)");
  }
  model.inn().inverse(x, out, ws);
  if (!out.allFinite()) {
    throw std::invalid_argument(
        "inn: the network's inverse overflows float on draws of its density (weights or biases "
        "too large)");
  }
}

}  // namespace innik::detail
