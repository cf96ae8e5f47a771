// What the INN (inn.cpp) and the conditional INN (conditional_inn.cpp)
// share: the checks of their coupling blocks' shape, the blocks' subnets and
// initial weights, the fixed permutations between blocks and the soft clamp
// of the log-scales with its slope. The conditional blocks' subnets also see cond extra
// inputs (0 for the INN).
#pragma once

#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "innik/core/random.hpp"
#include "innik/nn/nn.hpp"

namespace innik::detail {

// The problem with a coupling network's shape, naming the field; empty when
// there is none.
inline std::string coupling_problem(int blocks, int hidden, int hidden_layers, double clamp) {
  std::ostringstream msg;
  if (blocks < 1 || blocks > 64) {
    msg << "blocks: must be in [1, 64], got " << blocks;
  } else if (hidden < 1 || hidden > 8192) {
    msg << "hidden: must be in [1, 8192], got " << hidden;
  } else if (hidden_layers < 0 || hidden_layers > 16) {
    msg << "hidden_layers: must be in [0, 16], got " << hidden_layers;
  } else if (!(clamp > 0) || !std::isfinite(clamp)) {
    msg << "clamp: must be finite and > 0, got " << clamp;
  }
  return msg.str();
}

// `blocks` coupling layouts over n entries (halves d1 = n/2 and d2 = n - d1),
// net2 then net1 of each block taking their weights from *offset on.
template <typename Layout>
std::vector<Layout> coupling_layouts(int n, int cond, int blocks, int hidden, int hidden_layers,
                                     Eigen::Index* offset) {
  std::vector<Layout> layouts;
  for (int k = 0; k < blocks; ++k) {
    Layout b;
    b.d1 = n / 2;
    b.d2 = n - b.d1;
    b.net2 = Mlp(b.d2 + cond, hidden, hidden_layers, 2 * b.d1, offset);
    b.net1 = Mlp(b.d1 + cond, hidden, hidden_layers, 2 * b.d2, offset);
    layouts.push_back(std::move(b));
  }
  return layouts;
}

// The initial weights of every subnet, in the layouts' order, from rng.
template <typename Layout, typename T>
void initialize_subnets(const std::vector<Layout>& layouts, Rng& rng, T* params) {
  for (const Layout& b : layouts) {
    b.net2.initialize(rng, params);
    b.net1.initialize(rng, params);
  }
}

// The count fixed random permutations of 0..n-1 (Fisher–Yates) from rng.
inline std::vector<std::vector<int>> random_permutations(Rng& rng, int n, int count) {
  std::vector<std::vector<int>> perms;
  for (int k = 0; k < count; ++k) {
    std::vector<int> p(n);
    std::iota(p.begin(), p.end(), 0);
    shuffle(rng, p.data(), n);
    perms.push_back(std::move(p));
  }
  return perms;
}

// Throws std::invalid_argument ("permutations: ...") unless perms holds
// blocks - 1 permutations of 0..n-1.
inline void check_permutations(const std::vector<std::vector<int>>& perms, int blocks, int n) {
  if (static_cast<int>(perms.size()) != blocks - 1) {
    throw std::invalid_argument("permutations: expected " + std::to_string(blocks - 1) + ", got " +
                                std::to_string(perms.size()));
  }
  for (const auto& p : perms) {
    if (static_cast<int>(p.size()) != n) {
      throw std::invalid_argument("permutations: each needs " + std::to_string(n) + " entries");
    }
    std::vector<bool> seen(n, false);
    for (int i : p) {
      if (i < 0 || i >= n || seen[i]) {
        throw std::invalid_argument("permutations: not a permutation of 0.." +
                                    std::to_string(n - 1));
      }
      seen[i] = true;
    }
  }
}

// The soft clamp of a raw log-scale: clamp · (2/π) · atan(s / clamp).
template <typename T>
T soft_clamp(T s_raw, double clamp) {
  const T c = T(clamp);
  return c * T(2.0 / M_PI) * std::atan(s_raw / c);
}

// Its slope d soft_clamp / d s_raw, for the backward passes.
template <typename T>
T soft_clamp_slope(T s_raw, T clamp) {
  const T q = s_raw / clamp;
  return T(2.0 / M_PI) / (T(1) + q * q);
}

}  // namespace innik::detail
