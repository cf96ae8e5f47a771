// libFuzzer target for the dataset cache loader: any bytes either decode
// into splits consistent with their header, or throw FileError; each input
// is tried as it is and, when it parses as safetensors, with its checksum
// repaired (so mutations reach the checks behind the checksum).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "innik/core/file_error.hpp"
#include "innik/data/dataset.hpp"
#include "core/safetensors.hpp"
#include "data/cache_checksum.hpp"

namespace {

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
  innik::detail::TensorFile file;
  try {
    file = innik::detail::decode_safetensors(bytes, "fuzz.cache");
  } catch (const innik::FileError&) {
    return 0;
  }
  file.metadata["checksum"] = std::to_string(innik::detail::dataset_cache_checksum(file));
  try {
    bytes = innik::detail::encode_safetensors(file);
  } catch (const std::invalid_argument&) {
    return 0;  // names the encoder refuses (not UTF-8): not a writable cache
  }
  decode_and_check(bytes);
  return 0;
}
