// Memory estimated before allocating: a recipe of 2^31 samples or eval's
// 10^4 poses x 10^5 samples is refused with the figure, not met with
// std::bad_alloc or the OOM killer after minutes.
#pragma once

#include <cstdint>
#include <string>

namespace innik::cli {

// The bytes this process may still allocate: the least of the system's
// available memory (MemAvailable), the address-space limit (ulimit -v) and
// the cgroup's memory.max; 0 when none can be read.
double memory_available_bytes();

// Throws std::invalid_argument "`what` needs about X GB, Y GB available"
// when `bytes` exceeds memory_available_bytes().
void check_memory(const std::string& what, double bytes);

// What a dataset of `samples` rows takes while it is generated and used
// (joints and poses as double, their float copies in training).
double dataset_bytes(std::int64_t samples, int dof, int pose_dim);

}  // namespace innik::cli
