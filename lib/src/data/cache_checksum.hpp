// The dataset cache's checksum (private to the library; the fuzz target
// uses it to repair mutated caches so they reach the checks behind it).
#pragma once

#include <cstdint>

#include "core/safetensors.hpp"

namespace innik::detail {

// FNV-1a (64 bits) of every tensor's bytes, in name order: it catches
// flipped data bits, which the structural checks of safetensors cannot.
std::uint64_t dataset_cache_checksum(const TensorFile& file);

}  // namespace innik::detail
