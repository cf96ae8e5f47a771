// The same chain as a KDL::Chain, for KDL as a test oracle and as a baseline
// solver. Private: KDL is a private dependency of the library.
#pragma once

#include <kdl/chain.hpp>

#include "innik/robot/spatial_chain.hpp"

namespace innik {

// One fixed segment per joint origin followed by the joint's own segment
// (axis in the joint frame), then a fixed segment to the tip: KDL's joint
// j is the chain's joint j, and its tip frame is the chain's tip.
KDL::Chain to_kdl_chain(const SpatialChain& chain);

}  // namespace innik
