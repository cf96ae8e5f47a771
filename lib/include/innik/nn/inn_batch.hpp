// The network run over large batches of double data: in float, in chunks
// of rows, so memory stays bounded whatever the batch.
#pragma once

#include "innik/core/matrix.hpp"
#include "innik/nn/inn.hpp"

namespace innik {

// θ̂ = g⁻¹([pose_i, z_ij]) for every target pose (P×m) and its
// samples_per_pose latents (rows i·S .. i·S+S−1 of z, P·S × d). Runs the INN
// in float, in chunks; returns P·S × n (double).
RowMatrixXd invert_poses(const Inn<float>& inn, const RowMatrixXd& poses, const RowMatrixXd& z,
                         int samples_per_pose);

// [x̂, z] = g(θ) for a batch (N×n), in float, in chunks.
RowMatrixXd forward_inn(const Inn<float>& inn, const RowMatrixXd& thetas);

}  // namespace innik
