// libFuzzer target for the dataset cache loader: any bytes either decode
// into splits consistent with their header, or throw FileError.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "innik/dataset.hpp"
#include "innik/file_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  innik::DataSplits splits;
  try {
    splits = innik::decode_dataset(bytes, "fuzz.cache");
  } catch (const innik::FileError&) {
    return 0;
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
  return 0;
}
