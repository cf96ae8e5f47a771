// The small training setting shared by the train and NLopt tests: the
// paper's 4-joint planar arm and 2·10^4 samples of it (2000 validation,
// 2000 test, 16000 to train on), generated once per test binary.
#pragma once

#include "innik/data/dataset.hpp"

namespace innik::testing {

inline const PlanarChain& tiny_robot() {
  static const PlanarChain r = paper_arm(4);
  return r;
}

inline const DataSplits& tiny_data() {
  static const DataSplits d = [] {
    DatasetOptions o;
    o.samples = 20000;
    o.validation = 2000;
    o.test = 2000;
    o.seed = 11;
    o.threads = 1;
    return generate_dataset(tiny_robot(), JointPrior::paper(4), o);
  }();
  return d;
}

}  // namespace innik::testing
