// The innik model file's layout: what its writer (model_encode.cpp) puts in
// and its reader (model_decode.cpp) checks for.
//
// File layout (format "innik-model", format_version 1 or 2). All tensor data is
// little-endian and row-major; n is the robot's dof, m its pose_dim and
// d = n - m the latent dimension.
//
//   Tensors
//     block{k}.net{j}.layer{l}.weight  F32 [in, out]  subnet j of coupling
//     block{k}.net{j}.layer{l}.bias    F32 [out]      block k, dense layer l:
//                                                     y = x W + b
//       k = 0..blocks-1, j = 1, 2 (CouplingLayout::net1, net2), l =
//       0..hidden_layers; net2 maps u2 (ceil(n/2)) to 2*floor(n/2) values,
//       net1 maps v1 (floor(n/2)) to 2*ceil(n/2) values; hidden layers have
//       `hidden` units.
//     perm{k}        I64 [n]   permutation after block k, k = 0..blocks-2:
//                              out[:, i] = in[:, perm[i]]
//     prior.mean     F64 [n]   joint prior N(mean, std²) (rad)
//     prior.std      F64 [n]
//     prior.lower    F64 [n]   joint limits (rad); -inf / +inf = no limit
//     prior.upper    F64 [n]
//     density "gaussian":             density.mean [d], density.covariance
//                                     [d, d] (F64)
//     density "conditional-gaussian": density.joint_mean [m+d],
//                                     density.joint_covariance [m+d, m+d]
//                                     (F64; pose first, then latent)
//     density "gmm":                  density.weights [K], density.means
//                                     [K, d], density.covariances [K, d, d]
//                                     (F64; K from the weights' shape,
//                                     1 <= K <= kMaxMixtureComponents;
//                                     weights > 0 summing to 1 within 1e-9)
//     density "conditional-gmm":      density.weights [K],
//                                     density.joint_means [K, m+d],
//                                     density.joint_covariances
//                                     [K, m+d, m+d] (F64; pose first)
//     density "standard-normal":      no tensors
//   No other tensors are allowed.
//
//   __metadata__ (every value a string)
//     format          "innik-model"
//     format_version  "1" (decimal; files of a later version are refused)
//     robot           Robot::id(), e.g. "planar[0.5,0.5,0.5,1]"
//     urdf, urdf_options  optional: a URDF chain's text and options, from
//                     which loading rebuilds it (model/stored_robot.hpp)
//     dof, pose_dim   decimal integers, must agree with the robot
//     inn             JSON {"dim", "blocks", "hidden", "hidden_layers",
//                     "clamp", "seed"} (InnConfig)
//     density         "standard-normal", "gaussian", "conditional-gaussian",
//                     "gmm" or "conditional-gmm"
//     method          how the INN was trained, e.g. "expost"
//     recipe          JSON text: training options and dataset settings
//     summary         JSON text: the training summary
//     innik_version   the innik that wrote the file (informational)
//     conditional     a conditional model's network config (JSON), with its
//                     cond.* tensors (model/conditional_model.hpp)
//   An ex-post model has every key but conditional (format_version 1). A
//   conditional model (format_version 2) has conditional and neither inn nor
//   density, nor their tensors; version-1 conditional files also carry an
//   identity ex-post network and N(0, I), which are checked and dropped.
//   Other keys are ignored, so tools may add notes.
//
// Loading treats the file as untrusted: every check happens before anything
// is sized from the file's contents, and every problem is a FileError.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/json_text.hpp"
#include "core/safetensors.hpp"
#include "innik/density/density.hpp"
#include "innik/nn/inn.hpp"

namespace innik::detail {

inline constexpr const char* kModelFormatName = "innik-model";
// Recipes and summaries nest a few levels; the cap keeps a corrupted
// "[[[[..." string from costing far more than its bytes to parse.
inline constexpr std::size_t kMaxModelJsonDepth = 128;

inline bool is_valid_model_json(const std::string& text) {
  return json_problem(text, kMaxModelJsonDepth).empty();
}
// Every key save_model writes for every model; load_model requires them
// all, and "inn" and "density" too unless the model is conditional.
inline constexpr const char* kRequiredModelKeys[] = {"format", "format_version", "robot",
                                                     "dof",    "pose_dim",       "method",
                                                     "recipe", "summary",        "innik_version"};

inline std::string layer_name(int block, int net, int layer, const char* part) {
  return "block" + std::to_string(block) + ".net" + std::to_string(net) + ".layer" +
         std::to_string(layer) + "." + part;
}

inline std::string perm_name(int k) { return "perm" + std::to_string(k); }

// Calls fn(block, net, layer, dense) for every dense layer of the coupling
// blocks, in the file's naming: net 1 and 2 (CouplingLayout::net1, net2).
template <typename Layout, typename Fn>
void for_each_layer(const std::vector<Layout>& blocks, Fn fn) {
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    for (const int j : {1, 2}) {
      const auto& layers = (j == 1 ? blocks[k].net1 : blocks[k].net2).layers();
      for (std::size_t l = 0; l < layers.size(); ++l) {
        fn(static_cast<int>(k), j, static_cast<int>(l), layers[l]);
      }
    }
  }
}

// What a tensor of the model must look like.
struct TensorSpec {
  std::string name;
  DType dtype;
  std::vector<std::int64_t> shape;
};

// The prior's four tensors (every model has them).
std::vector<TensorSpec> prior_tensors(int n);

// Every tensor an ex-post model of this configuration holds (the prior's
// included): the INN config.dim wide, the prior dof, densities over
// config.dim - m latents given m pose features; k: the mixture's component
// count (ignored for the other kinds).
std::vector<TensorSpec> expected_tensors(const InnConfig& config, int dof, int m, DensityKind kind,
                                         int k);

}  // namespace innik::detail
