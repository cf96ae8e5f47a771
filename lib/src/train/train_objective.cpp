#include "train/train_objective.hpp"

#include <algorithm>
#include <limits>

#include "innik/core/random_streams.hpp"
#include "innik/density/density.hpp"
#include "innik/nn/inn_batch.hpp"
#include "innik/robot/ik_error.hpp"

namespace innik::detail {

LossParts BatchLoss::operator()(const ConstRowMatRef<float>& theta,
                                const ConstRowMatRef<float>& pose, std::uint64_t noise_seed,
                                double mmd_scale, bool exact, float* grad) {
  if (o_.method == TrainMethod::kExPost) {
    ExPostLossWeights w = o_.weights;
    w.cycle_through_latents = exact;
    return expost_loss<float>(inn_, theta, pose, w, expost_ws_, grad, &robot_);
  }
  const Eigen::Index B = theta.rows();
  const int d = inn_.dim() - static_cast<int>(pose.cols());
  noise_.resize(B, d);
  Rng rng(noise_seed);
  for (Eigen::Index i = 0; i < noise_.size(); ++i) noise_.data()[i] = float(rng.normal());
  const BidirectionalParts b = bidirectional_loss<float>(
      inn_, theta, pose, noise_, o_.bidirectional, mmd_scale, bidirectional_ws_, grad);
  LossParts p;
  p.total = b.total;
  p.supervised = b.forward;
  p.latent = b.latent;
  p.backward = b.backward;
  p.reconstruction = b.reconstruction;
  return p;
}

// Mean loss over the validation samples, in batches, at full MMD strength.
LossParts validation_loss(BatchLoss& loss, const RowMat<float>& theta, const RowMat<float>& pose,
                          int batch, std::uint64_t seed) {
  LossParts sum;
  const Eigen::Index n = theta.rows();
  for (Eigen::Index start = 0; start < n; start += batch) {
    const Eigen::Index b = std::min<Eigen::Index>(batch, n - start);
    const LossParts p =
        loss(theta.middleRows(start, b), pose.middleRows(start, b),
             stream_seed(seed, StreamDomain::kValidationNoise, static_cast<std::uint64_t>(start)),
             1.0, false, nullptr);
    const double f = double(b) / double(n);
    sum.total += f * p.total;
    sum.supervised += f * p.supervised;
    sum.latent += f * p.latent;
    sum.reconstruction += f * p.reconstruction;
    sum.log_det += f * p.log_det;
    sum.cycle += f * p.cycle;
    sum.backward += f * p.backward;
  }
  return sum;
}

// The paper's metric on the validation split, 1 sample per pose: a Gaussian
// fitted ex post to the latents of (up to) 10^4 training samples.
double validation_rmse(const Inn<float>& inn, const Robot& robot, const DataSplits& data,
                       Eigen::Index rows, std::uint64_t seed, TrainMethod method) {
  const int m = robot.pose_dim(), d = inn.dim() - m;
  const RowMatrixXd poses = data.validation.pose.topRows(rows);
  if (method == TrainMethod::kBidirectional) {  // INN 1's protocol: z ~ N(0, I)
    Rng rng(seed);
    const RowMatrixXd z = StandardNormal(d).sample(rng, static_cast<int>(rows));
    return ik_error_stats(robot, invert_poses(inn, poses, z, 1), poses).rmse;
  }
  const Eigen::Index fit_rows = std::min<Eigen::Index>(10000, data.train.size());
  const RowMatrixXd z_train = forward_inn(inn, data.train.theta.topRows(fit_rows)).rightCols(d);
  if (!z_train.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Gaussian q = Gaussian::fit(z_train);
  Rng rng(seed);
  const RowMatrixXd z = q.sample(rng, static_cast<int>(rows));
  return ik_error_stats(robot, invert_poses(inn, poses, z, 1), poses).rmse;
}

}  // namespace innik::detail
