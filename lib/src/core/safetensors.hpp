// A small, strict safetensors reader and writer (private to the library).
//
// Format (https://github.com/huggingface/safetensors): an 8-byte
// little-endian header length N, N bytes of UTF-8 JSON mapping tensor names
// to {"dtype", "shape", "data_offsets"} plus an optional "__metadata__"
// object of strings, then the raw little-endian tensor bytes. The decoder
// treats every file as untrusted: any malformed input is a FileError.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace innik::detail {

enum class DType { F32, F64, I32, I64, U8 };

// Bytes per element.
std::size_t dtype_size(DType dtype);
// The name used in safetensors headers: "F32", "F64", "I32", "I64", "U8".
const char* dtype_name(DType dtype);

struct Tensor {
  DType dtype = DType::F32;
  std::vector<std::int64_t> shape;  // row-major; {} is a scalar
  std::string bytes;                // raw little-endian data
  // Product of the shape (1 for a scalar). Throws std::invalid_argument for
  // a negative dimension or an element count that overflows 64 bits.
  std::int64_t numel() const;
};

struct TensorFile {
  std::map<std::string, Tensor> tensors;
  std::map<std::string, std::string> metadata;
};

// Copies numel(shape) row-major elements from `data` (which may be null when
// that count is zero). Throws std::invalid_argument for a bad shape.
Tensor make_tensor(const float* data, std::vector<std::int64_t> shape);
Tensor make_tensor(const double* data, std::vector<std::int64_t> shape);
Tensor make_tensor(const std::int32_t* data, std::vector<std::int64_t> shape);
Tensor make_tensor(const std::int64_t* data, std::vector<std::int64_t> shape);

// Serializes tensors in name order, contiguous, with the header padded by
// spaces to a multiple of 8 bytes. Throws std::invalid_argument when a
// tensor's bytes do not match its shape, a name or metadata string is not
// valid UTF-8, or a tensor is named "__metadata__" (all caller bugs).
std::string encode_safetensors(const TensorFile& file);

// Parses and fully validates `bytes`. Throws FileError(path_for_errors, ...)
// on any malformed input; never reads out of bounds and never allocates much
// more than the input's size.
TensorFile decode_safetensors(std::string_view bytes, const std::string& path_for_errors);

// Atomic write of encode_safetensors(file) (see write_file_atomically).
void save_safetensors(const std::string& path, const TensorFile& file);
// read_input_file (at most kMaxModelBytes) + decode_safetensors.
TensorFile load_safetensors(const std::string& path);

// Typed, validated access. `expected_shape` entries of -1 match any size.
// Throws FileError naming `path` and the tensor when it is missing, has
// another dtype or shape, or (float types) holds NaN or infinity.
std::vector<float> read_f32(const TensorFile& file, const std::string& name,
                            const std::vector<std::int64_t>& expected_shape,
                            const std::string& path);
std::vector<double> read_f64(const TensorFile& file, const std::string& name,
                             const std::vector<std::int64_t>& expected_shape,
                             const std::string& path);
// read_f64 for joint limits: ±infinity (no limit) allowed, NaN refused.
std::vector<double> read_f64_limits(const TensorFile& file, const std::string& name,
                                    const std::vector<std::int64_t>& expected_shape,
                                    const std::string& path);
std::vector<std::int64_t> read_i64(const TensorFile& file, const std::string& name,
                                   const std::vector<std::int64_t>& expected_shape,
                                   const std::string& path);
std::vector<std::int32_t> read_i32(const TensorFile& file, const std::string& name,
                                   const std::vector<std::int64_t>& expected_shape,
                                   const std::string& path);

}  // namespace innik::detail
