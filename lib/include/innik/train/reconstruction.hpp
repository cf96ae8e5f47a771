// The reconstruction term both training methods can add (the one home of
// it): L_rec = 1/B Σ_i ‖g⁻¹([x_i, z_i]) − θ_i‖², with x_i = f(θ_i) the true
// pose and z_i = g_z(θ_i) the latents of the forward pass. It asks the
// inverse to undo the forward pass from the true pose.
//
// The gradient into z is the one difference between the recipes: the
// `expost` recipe lets it flow back through g_z (into_latents = true);
// INN 1 (Ardizzone et al. 2019) stops it, ⌊g_z(θ)⌋ (into_latents = false).
#pragma once

#include "innik/core/matrix.hpp"
#include "innik/nn/inn.hpp"

namespace innik {

template <typename T>
struct ReconstructionWorkspace {
  RowMat<T> in, out, d_out, d_in;  // [x, z], θ̂, dL/dθ̂, dL/d[x, z] (B×n each)
};

// Returns L_rec (unweighted) for theta (B×n), pose (B×m) and latents
// (B×(n − m)). With grad not null, adds weight · dL_rec/dφ into grad; and
// with into_latents, ws.d_in then holds weight · dL_rec/d[x, z], whose right
// n − m columns the caller adds to its gradient of the latents. inverse is
// the workspace of this inverse pass (callers may reuse one whose contents
// they have consumed).
template <typename T>
double reconstruction_loss(const Inn<T>& inn, const ConstRowMatRef<T>& theta,
                           const ConstRowMatRef<T>& pose, const ConstRowMatRef<T>& latents,
                           double weight, bool into_latents, typename Inn<T>::Workspace& inverse,
                           ReconstructionWorkspace<T>& ws, T* grad);

}  // namespace innik
