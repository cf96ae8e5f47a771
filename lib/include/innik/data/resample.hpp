// Resampling a training set toward uniform coverage of the workspace.
//
// The paper's dataset pushes the joint prior forward, so poses near full
// reach are seen far more often than poses near the base. Drawing rows with
// probability ∝ 1/p̂(x) (p̂ a histogram of the poses) evens that out; because
// the weight depends on the pose alone, p(θ | x) is unchanged: a conditional
// model still learns the same posterior, only sees every part of the
// workspace more evenly.
#pragma once

#include <cstdint>

#include "innik/data/dataset.hpp"

namespace innik {

struct ResampleOptions {
  double cap = 100;  // largest weight ratio between any two rows (≥ 1)
  // Histogram bins per pose dimension, over the first min(pose_dim, 3)
  // columns (a spatial robot's position).
  int bins = 32;
  std::uint64_t seed = 0;
  bool is_valid(std::string* why) const;
};

// data.size() rows drawn with replacement from data, row i with probability
// ∝ min(cap, c_max / c_i), c_i the count of i's histogram cell and c_max the
// largest count. Throws std::invalid_argument naming the bad option or
// "data" (empty).
Dataset resample_inverse_density(const Dataset& data, const ResampleOptions& options);

}  // namespace innik
