// libFuzzer target for the dataset cache loader: any bytes either decode
// into splits consistent with their header, or throw FileError; each input
// is tried as it is and with its checksum repaired.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "innik/core/file_error.hpp"
#include "innik/data/dataset.hpp"

namespace {

// The cache's checksum (64-bit FNV-1a over everything before it), so that
// mutated inputs can also reach the checks behind the checksum.
std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

void decode_and_check(std::string_view bytes) {
  innik::DataSplits splits;
  try {
    splits = innik::decode_dataset(bytes, "fuzz.cache");
  } catch (const innik::FileError&) {
    return;
  }
  const auto robot = innik::robot_from_id(splits.robot_id);
  for (const innik::Dataset* d : {&splits.train, &splits.validation, &splits.test}) {
    if (d->theta.cols() != robot->dof() || d->pose.cols() != robot->pose_dim() ||
        d->theta.rows() != d->pose.rows() || !d->theta.allFinite() || !d->pose.allFinite()) {
      throw std::logic_error("decode_dataset returned splits inconsistent with their robot");
    }
  }
  if (splits.prior.dof() != robot->dof()) {
    throw std::logic_error("decode_dataset returned a prior of another dof");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  decode_and_check(bytes);
  // The same input with its last 8 bytes replaced by the right checksum.
  if (bytes.size() >= 8) {
    const std::uint64_t sum = fnv1a(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, sizeof(sum));
    decode_and_check(bytes);
  }
  return 0;
}
