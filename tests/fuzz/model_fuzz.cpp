// libFuzzer target for the model loader: any bytes either decode into a
// model that validates and re-encodes, or throw FileError. Anything else (a
// crash, a sanitizer report, another exception type) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "innik/core/file_error.hpp"
#include <optional>

#include "innik/model/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::optional<innik::IkModel> model;
  try {
    model.emplace(innik::decode_model(bytes, "fuzz.innik"));
  } catch (const innik::FileError&) {
    return 0;
  }
  // What loads must be usable (an IkModel is consistent by construction)
  // and writable again as a file that loads (the writer refuses models the
  // loader would refuse).
  innik::decode_model(innik::encode_model(*model), "fuzz-reencoded.innik");
  return 0;
}
