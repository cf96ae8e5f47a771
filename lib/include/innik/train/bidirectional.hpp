// The bidirectional training loss of Ardizzone et al. 2019 ("Analyzing
// inverse problems with invertible neural networks", ICLR, Sec. 3.3 and the
// appendix on training), the paper's "INN 1" baseline.
//
// For a batch θ (B×n) with poses x = f(θ) (B×m) and standard-normal latents
// ζ (B×d, d = n − m) drawn by the caller, g(θ) = [g_x(θ), g_z(θ)]:
//
//   L = w_y·L_y + s·(w_z·L_z + w_x·L_x) + w_rec·L_rec
//
//   L_y   = 1/B Σ_i ‖g_x(θ_i) − x_i‖²            forward fit (sum over the m
//           pose coordinates, mean over the batch)
//   L_z   = MMD²([⌊g_x(θ)⌋, g_z(θ)], [x, ζ])   latent MMD on the joint
//           samples (B×n against B×n): makes z ~ N(0, I) and independent of
//           x. ⌊·⌋ stops the gradient: the g_x columns enter the kernel but
//           receive no dL_z (Ardizzone et al. detach y here: L_z shapes the
//           latents, L_y alone fits the pose)
//   L_x   = MMD²(g⁻¹([x, ζ]), θ)                backward MMD in joint space,
//           back-propagated through the inverse pass (gradient w.r.t. the
//           generated samples only; θ is data)
//   L_rec = 1/B Σ_i ‖g⁻¹([x_i, ⌊g_z(θ_i)⌋]) − θ_i‖²  reconstruction from the
//           true pose with the sample's own (detached) latents, the authors'
//           "loss_fit(output_rev, x)" term without its noise perturbation;
//           gradient through the inverse pass only. (g⁻¹([g_x(θ), g_z(θ)]) − θ
//           would be zero up to rounding for an exact INN, hence the true
//           pose.) 0 by default.
//   s     = mmd_scale, the ramp (mmd_ramp below) applied to both MMD terms.
//
// MMD² uses the multi-scale inverse-multiquadric kernel of innik/density/mmd.hpp,
// with the authors' widths: h² = 0.2, 1.5, 3.0 on [y, z] and 0.05, 0.2, 0.9
// on x (kLatentMmdWidths, kBackwardMmdWidths; see mmd.hpp for how these read
// the authors' code). Default weights follow their toy experiments: forward
// ≈ 3–5, each MMD ≈ 300 (lambd_predict = 3, lambd_latent = 300,
// lambd_rev = 400 in their notebooks). Parts are unweighted and unscaled.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "innik/density/mmd.hpp"
#include "innik/nn/inn.hpp"
#include "innik/train/reconstruction.hpp"

namespace innik {

struct BidirectionalLossOptions {
  double w_forward = 5.0;                                    // L_y
  double w_latent = 300.0;                                   // L_z (times mmd_scale)
  double w_backward = 300.0;                                 // L_x (times mmd_scale)
  double w_reconstruction = 0.0;                             // L_rec
  std::vector<double> latent_widths = kLatentMmdWidths;      // h² for L_z
  std::vector<double> backward_widths = kBackwardMmdWidths;  // h² for L_x
  // Training uses the biased V-statistic, as the authors' code does (the mean
  // of XX + YY − 2XY over the full matrices); metrics use the unbiased one.
  MmdEstimator estimator = MmdEstimator::kBiased;

  // False, with the offending field named in *why, when a weight is negative
  // or not finite, or a width list is empty or holds a value that is not
  // positive and finite.
  bool is_valid(std::string* why) const;
};

// The MMD ramp of the authors' training scripts,
//   loss_factor = min(1, 2 · 0.002^(1 − epoch/n_epochs)),
// ("if MMD on x-space is present from the start, the model can get stuck;
// instead, ramp it up exponentially"), re-parametrised to reach 1 exactly at
// ramp_steps: r(t) = 0.004^(1 − t/ramp_steps) for t < ramp_steps, 1 after.
// The curve is theirs (log r linear in t from log 0.004 to 0) with
// ramp_steps = (1 − ln 2 / ln 500)·n_epochs ≈ 0.888·n_epochs. r(0) = 0.004;
// 1 for every step when ramp_steps == 0. Throws std::invalid_argument when
// step or ramp_steps is negative.
double mmd_ramp(std::int64_t step, std::int64_t ramp_steps);

struct BidirectionalParts {
  // total is the weighted, scaled loss; the others are the unweighted terms
  // L_y, L_z, L_x, L_rec. A term whose weight is 0 is not computed (reads 0),
  // except forward, which is always computed.
  double total = 0, forward = 0, latent = 0, backward = 0, reconstruction = 0;
};

// Scratch for one loss evaluation at one batch size; one per thread. Buffers
// are resized only when the batch size changes.
template <typename T>
struct BidirectionalWorkspace {
  typename Inn<T>::Workspace forward, inverse;  // one per direction
  MmdWorkspace<T> mmd;
  RowMat<T> out, d_out;          // g(θ) and dL/d g(θ)
  RowMat<T> target;              // [x, ζ]: L_z target and L_x input
  RowMat<T> gen, d_gen;          // g⁻¹([x, ζ]) and dL/d of it
  RowMat<T> d_mmd;               // dMMD²/d sample
  ReconstructionWorkspace<T> rec;  // reconstruction pass
};

// Evaluates the loss on a batch: theta (B×n, rad), pose (B×m) = f(θ), noise
// (B×d) standard-normal latents (drawn by the caller from its Rng, so training
// stays seeded), 0 < m < n = inn.dim(). mmd_scale (≥ 0, finite) multiplies
// w_latent and w_backward. When grad is not null, accumulates dL/d params into
// it (num_params values). Throws std::invalid_argument, naming the argument,
// on invalid options, a bad mmd_scale or mismatched sizes (B ≥ 2 for the
// unbiased estimator).
template <typename T>
BidirectionalParts bidirectional_loss(const Inn<T>& inn, const ConstRowMatRef<T>& theta,
                                      const ConstRowMatRef<T>& pose, const ConstRowMatRef<T>& noise,
                                      const BidirectionalLossOptions& options, double mmd_scale,
                                      BidirectionalWorkspace<T>& ws, T* grad);

}  // namespace innik
