// Why a solver stopped working on one solution (refinement's minimisers and
// the baselines report it the same way: RefineSummary, Solution), and why a
// whole solve stopped (Solutions::summary).
#pragma once

namespace innik {

// Why refinement stopped (the last stage's minimiser). kNotRun is the
// sentinel of an unfilled summary and of solutions that were not refined.
enum class RefineTermination {
  kNotRun,              // no refinement ran
  kReachedTolerance,    // the pose error fell below tolerance / 1000
  kFunctionTolerance,   // the cost stopped changing (function_tolerance)
  kGradientTolerance,   // the gradient vanished: a local minimum off the target
  kParameterTolerance,  // the steps became too small (parameter_tolerance)
  kMaxIterations,       // max_iterations used up
  kFailure,             // the minimiser failed (Ceres FAILURE, non-finite)
};

// "not-run", "reached-tolerance", "function-tolerance", "gradient-tolerance",
// "parameter-tolerance", "max-iterations", "failure".
const char* refine_termination_name(RefineTermination termination);

// Why a whole solve (the restart loop, innik::Solver) stopped.
enum class SolveTermination {
  kNotRun,       // not a restart-loop solve (the planar IkSolver, NR)
  kFoundK,       // k distinct accepted solutions found
  kTimeCap,      // the wall-clock cap ran out first
  kStartBudget,  // the count of starts ran out first
  kUnreachable,  // the target lies beyond the robot's reach: one start only
};

// "not-run", "found-k", "time-cap", "start-budget", "unreachable".
const char* solve_termination_name(SolveTermination termination);

}  // namespace innik
