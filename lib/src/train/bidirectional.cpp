#include "innik/train/bidirectional.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace innik {
namespace {

bool weight_ok(const char* name, double w, std::ostringstream& msg) {
  if (std::isfinite(w) && w >= 0) return true;
  msg << name << ": must be finite and >= 0, got " << w;
  return false;
}

bool widths_ok(const char* name, const std::vector<double>& widths, std::ostringstream& msg) {
  if (widths.empty()) {
    msg << name << ": needs at least one squared width";
    return false;
  }
  for (double h2 : widths) {
    if (!(std::isfinite(h2) && h2 > 0)) {
      msg << name << ": squared widths must be positive and finite, got " << h2;
      return false;
    }
  }
  return true;
}

}  // namespace

bool BidirectionalLossOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  const bool ok = weight_ok("w_forward", w_forward, msg) && weight_ok("w_latent", w_latent, msg) &&
                  weight_ok("w_backward", w_backward, msg) &&
                  weight_ok("w_reconstruction", w_reconstruction, msg) &&
                  widths_ok("latent_widths", latent_widths, msg) &&
                  widths_ok("backward_widths", backward_widths, msg);
  if (!ok && why) *why = msg.str();
  return ok;
}

double mmd_ramp(std::int64_t step, std::int64_t ramp_steps) {
  if (step < 0 || ramp_steps < 0) {
    throw std::invalid_argument("mmd_ramp: step and ramp_steps must be >= 0, got " +
                                std::to_string(step) + " and " + std::to_string(ramp_steps));
  }
  if (step >= ramp_steps) return 1.0;
  // 0.004 = 2 · 0.002, the authors' factor at epoch 0.
  const double left = 1.0 - static_cast<double>(step) / static_cast<double>(ramp_steps);
  return std::pow(0.004, left);
}

// Over 80 lines: the four loss terms and their backward pass in one pass over the batch.
template <typename T>
BidirectionalParts bidirectional_loss(const Inn<T>& inn, const ConstRowMatRef<T>& theta,
                                      const ConstRowMatRef<T>& pose, const ConstRowMatRef<T>& noise,
                                      const BidirectionalLossOptions& options, double mmd_scale,
                                      BidirectionalWorkspace<T>& ws, T* grad) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("options: " + why);
  if (!(std::isfinite(mmd_scale) && mmd_scale >= 0)) {
    throw std::invalid_argument("mmd_scale: must be finite and >= 0, got " +
                                std::to_string(mmd_scale));
  }
  const Eigen::Index B = theta.rows();
  const int n = inn.dim(), m = static_cast<int>(pose.cols()), d = n - m;
  if (theta.cols() != n || pose.rows() != B || m < 1 || m >= n) {
    throw std::invalid_argument("theta/pose: expected B×" + std::to_string(n) +
                                " joints and B×m poses with 0 < m < " + std::to_string(n));
  }
  if (noise.rows() != B || noise.cols() != d) {
    throw std::invalid_argument("noise: expected " + std::to_string(B) + "×" + std::to_string(d) +
                                " latents, got " + std::to_string(noise.rows()) + "×" +
                                std::to_string(noise.cols()));
  }
  const Eigen::Index min_rows = options.estimator == MmdEstimator::kUnbiased ? 2 : 1;
  if (B < min_rows) {
    throw std::invalid_argument("theta: the batch needs at least " + std::to_string(min_rows) +
                                " rows for the " + mmd_estimator_name(options.estimator) + " MMD");
  }
  if (ws.out.rows() != B || ws.out.cols() != n) {
    for (RowMat<T>* buf : {&ws.out, &ws.d_out, &ws.target, &ws.gen, &ws.d_gen, &ws.d_mmd}) {
      buf->resize(B, n);
    }
  }

  const T inv_b = T(1) / T(B);
  const double s_latent = options.w_latent * mmd_scale;
  const double s_backward = options.w_backward * mmd_scale;
  BidirectionalParts parts;

  // Forward pass g(θ) = [g_x, g_z]; its workspace is kept for the one
  // backward_forward at the end, which collects dL_y (g_x columns) and dL_z
  // (g_z columns).
  inn.forward(theta, ws.out, ws.forward);
  const auto err_x = ws.out.leftCols(m) - pose;
  parts.forward = double(err_x.squaredNorm() * inv_b);
  if (grad) {
    ws.d_out.leftCols(m) = T(2 * options.w_forward) * inv_b * err_x;
    ws.d_out.rightCols(d).setZero();
  }

  // [x, ζ]: the latent MMD's target and the backward pass's input.
  ws.target.leftCols(m) = pose;
  ws.target.rightCols(d) = noise;

  // L_z on the joint samples; the g_x columns are detached (Ardizzone et al.
  // feed output[:, y].data to the latent MMD), so only the g_z columns of
  // dMMD²/d out are kept.
  if (options.w_latent != 0.0) {
    const bool want = grad && s_latent != 0.0;
    RowMatRef<T> d_sample(ws.d_mmd);
    parts.latent = double(mmd2<T>(ws.out, ws.target, options.latent_widths, options.estimator,
                                  ws.mmd, want ? &d_sample : nullptr));
    if (want) ws.d_out.rightCols(d) += T(s_latent) * ws.d_mmd.rightCols(d);
  }

  // L_x: generated joint samples g⁻¹([x, ζ]) against the batch's θ, gradient
  // w.r.t. the generated samples only, back through the inverse pass. The
  // authors ramp this term because a full-strength x-space MMD from the
  // start can get the model stuck (mmd_scale).
  if (options.w_backward != 0.0) {
    const bool want = grad && s_backward != 0.0;
    inn.inverse(ws.target, ws.gen, ws.inverse);
    RowMatRef<T> d_sample(ws.d_gen);
    parts.backward = double(mmd2<T>(ws.gen, theta, options.backward_widths, options.estimator,
                                    ws.mmd, want ? &d_sample : nullptr));
    if (want) {
      ws.d_gen *= T(s_backward);
      inn.backward_inverse(ws.d_gen, ws.inverse, grad, nullptr);
    }
  }

  // L_rec: g⁻¹([x, ⌊g_z(θ)⌋]) against θ. Reuses the inverse workspace, whose
  // L_x contents have been consumed above.
  if (options.w_reconstruction != 0.0) {
    parts.reconstruction =
        reconstruction_loss<T>(inn, theta, pose, ws.out.rightCols(d), options.w_reconstruction,
                               false, ws.inverse, ws.rec, grad);
  }

  parts.total = options.w_forward * parts.forward + s_latent * parts.latent +
                s_backward * parts.backward + options.w_reconstruction * parts.reconstruction;
  if (grad) inn.backward_forward(ws.d_out, nullptr, ws.forward, grad, nullptr);
  return parts;
}

template BidirectionalParts bidirectional_loss<float>(const Inn<float>&,
                                                      const ConstRowMatRef<float>&,
                                                      const ConstRowMatRef<float>&,
                                                      const ConstRowMatRef<float>&,
                                                      const BidirectionalLossOptions&, double,
                                                      BidirectionalWorkspace<float>&, float*);
template BidirectionalParts bidirectional_loss<double>(const Inn<double>&,
                                                       const ConstRowMatRef<double>&,
                                                       const ConstRowMatRef<double>&,
                                                       const ConstRowMatRef<double>&,
                                                       const BidirectionalLossOptions&, double,
                                                       BidirectionalWorkspace<double>&, double*);

}  // namespace innik
