// The training recipes by name (docs/method.md explains each) and the
// optimiser by its spec: what `innik train --method` and `--optimizer` name.
#pragma once

#include <string>

#include "innik/train/train.hpp"

namespace innik {

// The training options of a recipe (the rest at TrainOptions' defaults):
//   expost          L_s + L_r + reconstruction + inverse consistency (the
//                   variant that works)
//   expost-literal  the paper's INN 2: L_s + L_r
//   bidirectional   Ardizzone et al.'s MMD training, the paper's INN 1
//   conditional     a conditional INN by maximum likelihood (Adam)
// Throws std::invalid_argument naming "recipe" for another name.
TrainOptions recipe_train_options(const std::string& recipe);

// The latent density a recipe's ex-post model stores by default: N(0, I)
// for bidirectional (INN 1's protocol), the fitted Gaussian otherwise.
std::string recipe_default_density(const std::string& recipe);

// Sets options.optimizer (and options.nlopt.algorithm) from "adam",
// "nlopt:ALGORITHM" or "adam+nlopt:ALGORITHM" (nlopt_optimizer.hpp names the
// algorithms). Throws std::invalid_argument naming "optimizer" or "nlopt".
void set_optimizer_spec(const std::string& spec, TrainOptions& options);

}  // namespace innik
