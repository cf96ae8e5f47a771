// --lookup-rows and --lookup-length: the table of the "lookup" solver
// (innik/solve/lookup_ik.hpp), shared by solve, compare and bench-ik.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "innik/solve/lookup_ik.hpp"

namespace innik::cli {

// Returns the options added (for excludes).
std::vector<CLI::Option*> add_lookup_options(CLI::App* cmd, PoseTableOptions* options);

// "N rows, M MB (θ, features and k-d tree)" for a lookup local method; ""
// for any other.
std::string lookup_memory_line(const LocalIk& local);

}  // namespace innik::cli
