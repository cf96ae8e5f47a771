// Sampling the conditional INN: θ = g⁻¹(z; c(x)), z ~ N(0, τ²I).
//
// c(x) is the normalised feature vector of the target pose x
// (Robot::pose_features: the pose itself for planar arms; position and two
// rotation columns for a spatial chain, as IKFlow).
#pragma once

#include "innik/core/random.hpp"
#include "innik/nn/conditional_inn.hpp"
#include "innik/robot/kinematics.hpp"

namespace innik {

// Writes the normalised condition rows of `rows` poses into cond (rows ×
// cond_dim): features, normalised with the network's statistics, then the
// SoftFlow level (`noise_level` = s / s_max; 0 at test time) if it has one.
void fill_conditions(const ConditionalInn<float>& net, const Robot& robot, const double* poses,
                     Eigen::Index rows, float noise_level, RowMat<float>& cond);

struct ConditionalSampleWorkspace {
  RowMat<float> z, cond, cond_row, theta;
  ConditionalInn<float>::Workspace net;
};

// k samples of θ for one pose into ws.theta (k × dim; the first dof columns
// are the joints, the rest padding). temperature τ > 0 scales the latents.
// Throws std::invalid_argument naming "temperature" or "k".
void sample_conditional(const ConditionalInn<float>& net, const Robot& robot, const double* pose,
                        int k, double temperature, Rng& rng, ConditionalSampleWorkspace& ws);

// One sample per row of poses (P × pose_dim): P × dof joint vectors, the
// paper's protocol for the unrefined error.
RowMatrixXd sample_conditional_rows(const ConditionalInn<float>& net, const Robot& robot,
                                    const RowMatrixXd& poses, double temperature,
                                    std::uint64_t seed);

}  // namespace innik
