// The conditional network's part of a model file (docs/model-format.md):
// metadata "conditional" (its config as JSON) and the tensors
//   cond.block{k}.net{j}.layer{l}.weight F32 [in, out], .bias F32 [out]
//     (net2 input [u2, c]: ceil(dim/2) + cond_dim, output 2·floor(dim/2);
//      net1 input [v1, c]: floor(dim/2) + cond_dim, output 2·ceil(dim/2))
//   cond.perm{k}  I64 [dim]       permutation after block k
//   cond.mean     F64 [cond_dim]  condition normalisation
//   cond.std      F64 [cond_dim]
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "core/safetensors.hpp"
#include "innik/nn/conditional_inn.hpp"

namespace innik::detail {

void add_conditional(TensorFile* file, const ConditionalInn<float>& net);

// The config in metadata "conditional", checked (FileError naming path).
ConditionalInnConfig read_conditional_config(const TensorFile& file, int dof,
                                             const std::string& path);

// Name, dtype and shape of every tensor the config implies.
std::vector<std::tuple<std::string, DType, std::vector<std::int64_t>>> conditional_tensors(
    const ConditionalInnConfig& config);

// The network, after the tensors have been checked against
// conditional_tensors (FileError naming path on bad values).
std::shared_ptr<const ConditionalInn<float>> read_conditional(const TensorFile& file,
                                                              const ConditionalInnConfig& config,
                                                              const std::string& path);

}  // namespace innik::detail
