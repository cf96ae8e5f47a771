#include "innik/solve/termination.hpp"

namespace innik {

const char* refine_termination_name(RefineTermination termination) {
  switch (termination) {
    case RefineTermination::kNotRun:
      return "not-run";
    case RefineTermination::kReachedTolerance:
      return "reached-tolerance";
    case RefineTermination::kFunctionTolerance:
      return "function-tolerance";
    case RefineTermination::kGradientTolerance:
      return "gradient-tolerance";
    case RefineTermination::kParameterTolerance:
      return "parameter-tolerance";
    case RefineTermination::kMaxIterations:
      return "max-iterations";
    case RefineTermination::kFailure:
      return "failure";
  }
  return "unknown";
}

const char* solve_termination_name(SolveTermination termination) {
  switch (termination) {
    case SolveTermination::kNotRun:
      return "not-run";
    case SolveTermination::kFoundK:
      return "found-k";
    case SolveTermination::kTimeCap:
      return "time-cap";
    case SolveTermination::kStartBudget:
      return "start-budget";
    case SolveTermination::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

}  // namespace innik
