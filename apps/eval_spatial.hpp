// innik eval for a model of a spatial robot (--robot FILE): its seeds'
// position and rotation errors unrefined (mm, degrees, IKFlow's figures) at
// the chosen temperature, and what refinement makes of them: success within
// the limits and the time per solution; and the posterior MMD of seeds and
// refined solutions against many-restart reference sets.
#pragma once

#include <cstdint>
#include <memory>

#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"

namespace innik::cli {

struct SpatialEvalArgs {
  int samples_per_pose = 10;
  std::int64_t poses = 0;  // of the test split (0: all)
  double temperature = 1.0;
  std::uint64_t seed = 0;
  bool json = false;
  // Posterior MMD against a restart reference (restart_reference.hpp) on
  // the first mmd_poses test poses (0: skipped).
  std::int64_t mmd_poses = 20;
  int reference_solutions = 200;
};

void print_spatial_eval(const std::shared_ptr<const IkModel>& model, const Dataset& test,
                        const SpatialEvalArgs& a);

}  // namespace innik::cli
