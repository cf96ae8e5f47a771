// A learned model as a seeder of the restart loop (restarts.hpp): its
// unrefined seeds for the target (IkSolver with refinement off) are the
// preferred starts of the bounded LM, before the loop's random starts. So
// in compare --robot and bench-ik a model's row differs from "lookup"'s
// only in where the starts come from, the comparison issue 16 asks for
// (learned seeds against a table lookup at equal memory).
#pragma once

#include <cstdint>
#include <memory>

#include "innik/model/model.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {

struct ModelSeedOptions {
  // Seeds drawn per solve: starts_per_k·k, >= 1 (lookup's default too).
  int starts_per_k = 4;
  // Conditional models: latents z ~ N(0, τ²I), τ > 0 and finite.
  double temperature = 1.0;
  std::uint64_t seed = 0;
  bool is_valid(std::string* why) const;
};

// "model:<method>": bounded LM (max_iterations per start, as "bounded-lm"
// in compare) from the model's seeds. Throws std::invalid_argument naming
// "model" (null) or the invalid option.
std::unique_ptr<LocalIk> make_model_seeded_ik(std::shared_ptr<const IkModel> model,
                                              double tolerance,
                                              const ModelSeedOptions& options = {},
                                              int max_iterations = 25);

}  // namespace innik
