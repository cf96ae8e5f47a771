#include "innik/train/recipe.hpp"

#include <stdexcept>

namespace innik {

TrainOptions recipe_train_options(const std::string& recipe) {
  TrainOptions o;  // the weights of the paper's literal recipe: L_s + L_r
  if (recipe == "expost-literal" || recipe == "conditional") return o;
  if (recipe == "expost") {
    // The variant that works (docs/method.md): + reconstruction from the
    // true pose and + inverse consistency with borrowed latents.
    o.weights.reconstruction = 1.0;
    o.weights.cycle = 1.0;
    return o;
  }
  if (recipe == "bidirectional") {
    o.method = TrainMethod::kBidirectional;
    return o;
  }
  throw std::invalid_argument("recipe: unknown '" + recipe +
                              "' (expected expost, expost-literal, bidirectional or conditional)");
}

std::string recipe_default_density(const std::string& recipe) {
  return recipe == "bidirectional" ? "standard-normal" : "gaussian";
}

void set_optimizer_spec(const std::string& spec, TrainOptions& o) {
  if (spec == "adam") {
    o.optimizer = TrainOptimizer::kAdam;
    return;
  }
  std::string alg;
  if (spec.rfind("nlopt:", 0) == 0) {
    o.optimizer = TrainOptimizer::kNlopt;
    alg = spec.substr(6);
  } else if (spec.rfind("adam+nlopt:", 0) == 0) {
    o.optimizer = TrainOptimizer::kAdamThenNlopt;
    alg = spec.substr(11);
  } else {
    throw std::invalid_argument("optimizer: unknown '" + spec +
                                "' (expected adam, nlopt:ALGORITHM or adam+nlopt:ALGORITHM)");
  }
  o.nlopt.algorithm = nlopt_algorithm_from_name(alg);
}

}  // namespace innik
