// KDL's own position IK solvers, the ones robot users know, as local
// methods of the restart loop (restarts.hpp). KDL stays behind kdl_ik.cpp.
//
// Their solver objects keep state between calls, so these LocalIk are NOT
// thread-safe: one per thread.
#pragma once

#include <memory>

#include "innik/robot/spatial_chain.hpp"
#include "innik/solve/restarts.hpp"

namespace innik {

// ChainIkSolverPos_NR_JL (Newton–Raphson on ChainIkSolverVel_pinv, joints
// clamped to the limits), run as TRAC-IK's benchmark runs it: one
// iteration per call, each call continuing from the last, until it reports
// success or time_cap (s) has passed. KDL's test is per twist component
// |Δ| < eps; eps = tolerance/√6 makes a KDL success pass ‖e‖ <= tolerance.
// Throws std::invalid_argument naming "robot" unless the task is kFull.
std::unique_ptr<LocalIk> make_kdl_nr_jl_ik(std::shared_ptr<const SpatialChain> robot,
                                           double tolerance, double time_cap);

// ChainIkSolverPos_LMA (Levenberg–Marquardt, unit weights), max_iterations
// per start. LMA knows no joint limits: its result is clamped into them, so
// a solution it finds outside the limits counts as a failure.
std::unique_ptr<LocalIk> make_kdl_lma_ik(std::shared_ptr<const SpatialChain> robot,
                                         double tolerance, int max_iterations = 100);

}  // namespace innik
