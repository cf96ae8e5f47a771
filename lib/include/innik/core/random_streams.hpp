// Named random-stream domains: every random draw in innik belongs to exactly
// one domain below, and draws of different domains never share a stream.
//
// A stream is fixed by (the user's seed, the domain, an index within the
// domain: a chunk, an epoch, a step, a pose hash). Deriving the domain first
// and the index second keeps domains apart whatever the indices: before
// these domains, streams were hand-picked offsets (1000 + epoch, 5000 +
// epoch, ...) and Adam's shuffle at epoch 4000 drew validation's stream.
//
// Adding a use of randomness means adding a domain here, never reusing one.
#pragma once

#include <cstdint>
#include <cstring>

#include "innik/core/random.hpp"

namespace innik {

enum class StreamDomain : std::uint64_t {
  kDatasetChunk = 1,    // dataset generation; index: the chunk
  kInitialWeights,      // the network's initial weights
  kPermutations,        // the fixed permutations between coupling blocks
  kAdamShuffle,         // Adam's order of the training rows; index: the epoch
  kAdamNoise,           // INN 1's training latents under Adam; index: the step
  kNloptShuffle,        // the order of NLopt's fixed chunks
  kNloptNoise,          // INN 1's training latents under NLopt; index: the round
  kValidationNoise,     // the validation loss's noise (INN 1's latents, the
                        // conditional INN's padding); index: the first row
  kValidationLatents,   // the validation RMSE's latent draws; index: the epoch
  kMixtureInit,         // k-means++ centres of a Gaussian-mixture fit
  kEvalLatents,         // evaluate_model: draws from the model's density
  kEvalStandardNormal,  // evaluate_model: draws from N(0, I)
  kReferencePosterior,  // the rejection-sampled reference posterior of a pose
  kSolveLatents,        // IkSolver::solve; index: the pose's hash
  kNewtonStarts,        // Newton–Raphson random starts; index: the pose's hash
  kPlotLatents,         // `innik plot latents`: the seeds drawn for the picture
  kLookupTable,         // the configurations of a pose-feature lookup table
  kResample,            // resample_inverse_density: the rows drawn
  kWorkspaceTargets,    // uniform_workspace_targets: planar targets by area
  kBenchTargets,        // bench_ik_targets: configurations behind the targets
  kRestartStarts,       // the restart loop's random starts; index: the pose's hash
  kRestartReference,    // restart_reference: its loop's seed; index: the draw
  kFreshData,           // conditional training's fresh rows; index: the epoch
  kNearTargets,         // near_bench: the configurations and their moves
};

// The seed of stream `index` of `domain` under the user's `seed`.
inline std::uint64_t stream_seed(std::uint64_t seed, StreamDomain domain, std::uint64_t index = 0) {
  return derive_seed(derive_seed(seed, static_cast<std::uint64_t>(domain)), index);
}

// A hash of a pose's bits (size values), so each target gets its own stream
// whatever the call order; -0.0 and 0.0 hash alike.
inline std::uint64_t pose_hash(const double* pose, int size) {
  std::uint64_t h = 0x243F6A8885A308D3ULL;
  for (int i = 0; i < size; ++i) {
    const double v = pose[i] + 0.0;  // -0.0 + 0.0 == +0.0
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = derive_seed(h, bits);
  }
  return h;
}

}  // namespace innik
