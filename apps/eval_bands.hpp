// innik eval's radius-band report (docs/conditional.md): the unrefined error
// under the paper's protocol and on targets uniform over the workspace, per
// band of |x|. The only report for conditional models, whose seeds do not
// come from an ex-post density.
#pragma once

#include <cstdint>
#include <memory>

#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"

namespace innik::cli {

struct BandArgs {
  int samples_per_pose = 10;
  std::int64_t poses = 0;  // of the test split (0: all)
  std::int64_t uniform_targets = 10000;
  std::int64_t support_min_count = 1;  // training poses per grid cell
  double temperature = 1.0;
  std::uint64_t seed = 0;
  bool json = false;
};

// support: the training poses, which bound the uniform targets' region.
void print_radius_bands(const std::shared_ptr<const IkModel>& model, const Dataset& test,
                        const RowMatrixXd& support, const BandArgs& a);

}  // namespace innik::cli
