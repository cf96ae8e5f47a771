// A learned model's unrefined seeds for many targets: what every figure of
// its sampling quality (radius bands, spatial errors) is measured on.
#pragma once

#include "innik/core/matrix.hpp"
#include "innik/solve/solver.hpp"

namespace innik {

// The solver's seeds, k per pose, unrefined (its options' refine_seeds is
// ignored): (P·k) × dof, the k rows of pose i at i·k .. i·k + k − 1. Throws
// std::invalid_argument naming "k" (< 1) or "poses" (wrong width).
RowMatrixXd unrefined_seeds(const IkSolver& solver, const RowMatrixXd& poses, int k);

// The targets of those rows: pose i repeated k times.
RowMatrixXd repeat_rows(const RowMatrixXd& poses, int k);

}  // namespace innik
