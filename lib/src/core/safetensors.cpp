#include "core/safetensors.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/json_text.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/input_file.hpp"

// Tensor bytes are stored little-endian and copied with memcpy, so a
// big-endian host would need byte swapping that is not implemented.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "safetensors.cpp assumes a little-endian host");

namespace innik::detail {
namespace {

using nlohmann::json;

// The reference implementation's limit; it bounds what a hostile length
// prefix can make us parse.
constexpr std::uint64_t kMaxHeaderBytes = 100'000'000;
// A valid header nests three levels (file, entry, shape); the cap keeps
// pathological "[[[[..." headers from costing far more memory than bytes.
constexpr std::size_t kMaxJsonDepth = 64;
constexpr std::uint64_t kInt64Max =
    static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
constexpr const char* kMetadataKey = "__metadata__";

// Element count of `shape` in 64-bit overflow-safe arithmetic; false for a
// negative dimension or overflow.
bool checked_numel(const std::vector<std::int64_t>& shape, std::uint64_t* out) {
  std::uint64_t n = 1;
  for (const std::int64_t dim : shape) {
    if (dim < 0) return false;
    if (__builtin_mul_overflow(n, static_cast<std::uint64_t>(dim), &n)) {
      return false;
    }
  }
  *out = n;
  return true;
}

// Byte size of a tensor of `shape` and `dtype`; false on a negative
// dimension or overflow.
bool checked_byte_size(const std::vector<std::int64_t>& shape, DType dtype, std::uint64_t* out) {
  std::uint64_t n = 0;
  return checked_numel(shape, &n) &&
         !__builtin_mul_overflow(n, static_cast<std::uint64_t>(dtype_size(dtype)), out);
}

bool parse_dtype(const std::string& name, DType* out) {
  for (const DType d : {DType::F32, DType::F64, DType::I32, DType::I64, DType::U8}) {
    if (name == dtype_name(d)) {
      *out = d;
      return true;
    }
  }
  return false;
}

// A non-negative JSON integer (nlohmann stores "-0" as a signed integer).
bool as_offset(const json& value, std::uint64_t* out) {
  if (value.is_number_unsigned()) {
    *out = value.get<std::uint64_t>();
    return true;
  }
  if (value.is_number_integer() && value.get<std::int64_t>() >= 0) {
    *out = static_cast<std::uint64_t>(value.get<std::int64_t>());
    return true;
  }
  return false;
}

// One validated header entry, before its bytes are copied.
struct Entry {
  const std::string* name = nullptr;
  DType dtype = DType::F32;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0;
  std::uint64_t end = 0;
};

Entry parse_entry(const std::string& name, const json& value, std::uint64_t data_size,
                  const std::string& path) {
  const std::string where = "tensor " + quote(name) + ": ";
  auto fail = [&](const std::string& problem) { return FileError(path, where + problem); };
  Entry entry;
  entry.name = &name;
  if (!value.is_object()) throw fail("header entry is not a JSON object");

  const auto dtype_it = value.find("dtype");
  if (dtype_it == value.end()) throw fail("missing \"dtype\"");
  if (!dtype_it->is_string()) throw fail("\"dtype\" is not a string");
  const std::string& dtype = dtype_it->get_ref<const std::string&>();
  if (!parse_dtype(dtype, &entry.dtype)) {
    throw fail("unknown dtype " + quote(dtype) + " (supported: F32, F64, I32, I64, U8)");
  }

  const auto shape_it = value.find("shape");
  if (shape_it == value.end()) throw fail("missing \"shape\"");
  if (!shape_it->is_array()) throw fail("\"shape\" is not an array");
  entry.shape.reserve(shape_it->size());
  for (const json& dim : *shape_it) {
    if (!dim.is_number_integer()) {
      throw fail(std::string("\"shape\" holds a non-integer dimension (a ") + dim.type_name() +
                 ")");
    }
    if (!dim.is_number_unsigned() && dim.get<std::int64_t>() < 0) {
      throw fail("negative dimension " + dim.dump() + " in \"shape\"");
    }
    if (dim.is_number_unsigned() && dim.get<std::uint64_t>() > kInt64Max) {
      throw fail("dimension " + dim.dump() + " in \"shape\" is too large");
    }
    entry.shape.push_back(dim.get<std::int64_t>());
  }
  std::uint64_t needed = 0;
  if (!checked_byte_size(entry.shape, entry.dtype, &needed)) {
    throw fail("shape " + shape_text(entry.shape) + " of " + dtype + " overflows 64 bits in bytes");
  }

  const auto offsets_it = value.find("data_offsets");
  if (offsets_it == value.end()) throw fail("missing \"data_offsets\"");
  if (!offsets_it->is_array() || offsets_it->size() != 2 ||
      !as_offset((*offsets_it)[0], &entry.begin) || !as_offset((*offsets_it)[1], &entry.end)) {
    throw fail("\"data_offsets\" is not an array of two non-negative integers");
  }
  const std::string offsets =
      "data_offsets [" + std::to_string(entry.begin) + ", " + std::to_string(entry.end) + "]";
  if (entry.end < entry.begin) throw fail(offsets + ": end is before begin");
  if (entry.end > data_size) {
    throw fail(offsets + " reach beyond the data buffer of " + std::to_string(data_size) +
               " bytes");
  }
  if (entry.end - entry.begin != needed) {
    throw fail("byte count mismatch: " + offsets + " cover " +
               std::to_string(entry.end - entry.begin) + " bytes but shape " +
               shape_text(entry.shape) + " of " + dtype + " needs " + std::to_string(needed));
  }
  return entry;
}

std::map<std::string, std::string> parse_metadata(const json& value, const std::string& path) {
  if (!value.is_object()) {
    throw FileError(path, "\"__metadata__\" is not a JSON object");
  }
  std::map<std::string, std::string> metadata;
  for (const auto& [key, item] : value.get_ref<const json::object_t&>()) {
    if (!item.is_string()) {
      throw FileError(path, "\"__metadata__\" value for key " + quote(key) + " is not a string");
    }
    metadata.emplace(key, item.get_ref<const std::string&>());
  }
  return metadata;
}

// The spec requires the data buffer to be covered exactly: sorted by
// offset, each tensor starts where the previous one ended.
void check_coverage(std::vector<Entry>* entries, std::uint64_t data_size, const std::string& path) {
  std::sort(entries->begin(), entries->end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.begin, a.end) < std::tie(b.begin, b.end);
  });
  std::uint64_t cursor = 0;
  const Entry* previous = nullptr;
  for (const Entry& entry : *entries) {
    if (entry.begin < cursor) {
      throw FileError(path, "tensors " + quote(*previous->name) + " and " + quote(*entry.name) +
                                " overlap in the data buffer");
    }
    if (entry.begin > cursor) {
      throw FileError(path, "gap of " + std::to_string(entry.begin - cursor) +
                                " unused bytes in the data buffer before tensor " +
                                quote(*entry.name));
    }
    cursor = entry.end;
    previous = &entry;
  }
  if (cursor != data_size) {
    throw FileError(path, std::to_string(data_size - cursor) +
                              " trailing bytes in the data buffer after the "
                              "last tensor");
  }
}

template <typename T>
Tensor make_typed(const T* data, std::vector<std::int64_t> shape, DType dtype) {
  Tensor tensor;
  tensor.dtype = dtype;
  tensor.shape = std::move(shape);
  std::uint64_t size = 0;
  if (!checked_byte_size(tensor.shape, dtype, &size)) {
    throw std::invalid_argument("make_tensor: bad shape " + shape_text(tensor.shape));
  }
  if (size > 0) {
    if (data == nullptr) throw std::invalid_argument("make_tensor: null data");
    tensor.bytes.assign(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size));
  }
  return tensor;
}

template <typename T>
std::vector<T> read_typed(bool allow_infinity, const TensorFile& file, const std::string& name,
                          const std::vector<std::int64_t>& expected_shape, const std::string& path,
                          DType want) {
  const std::string what = "tensor " + quote(name);
  const auto it = file.tensors.find(name);
  if (it == file.tensors.end()) throw FileError(path, what + " is missing");
  const Tensor& tensor = it->second;
  if (tensor.dtype != want) {
    throw FileError(
        path, what + " has dtype " + dtype_name(tensor.dtype) + ", expected " + dtype_name(want));
  }
  bool shape_ok = tensor.shape.size() == expected_shape.size();
  for (std::size_t i = 0; shape_ok && i < expected_shape.size(); ++i) {
    shape_ok = expected_shape[i] == -1 || expected_shape[i] == tensor.shape[i];
  }
  if (!shape_ok) {
    throw FileError(path, what + " has shape " + shape_text(tensor.shape) + ", expected " +
                              shape_text(expected_shape));
  }
  // A hand-built TensorFile may be inconsistent; never read past its bytes.
  std::uint64_t size = 0;
  if (!checked_byte_size(tensor.shape, want, &size) || size != tensor.bytes.size()) {
    throw FileError(path, what + " holds " + std::to_string(tensor.bytes.size()) +
                              " bytes, which does not match its shape " + shape_text(tensor.shape));
  }
  std::vector<T> values(tensor.bytes.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), tensor.bytes.data(), tensor.bytes.size());
  if constexpr (std::is_floating_point_v<T>) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (std::isnan(values[i]) || (!allow_infinity && std::isinf(values[i]))) {
        throw FileError(path, what + " holds a non-finite value (" +
                                  (std::isnan(values[i]) ? "NaN" : "infinity") +
                                  ") at flat index " + std::to_string(i));
      }
    }
  }
  return values;
}

}  // namespace

std::size_t dtype_size(DType dtype) {
  switch (dtype) {
    case DType::F32:
      return 4;
    case DType::F64:
      return 8;
    case DType::I32:
      return 4;
    case DType::I64:
      return 8;
    case DType::U8:
      return 1;
  }
  throw std::invalid_argument("dtype_size: invalid DType");
}

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::F32:
      return "F32";
    case DType::F64:
      return "F64";
    case DType::I32:
      return "I32";
    case DType::I64:
      return "I64";
    case DType::U8:
      return "U8";
  }
  throw std::invalid_argument("dtype_name: invalid DType");
}

std::int64_t Tensor::numel() const {
  std::uint64_t n = 0;
  if (!checked_numel(shape, &n) || n > kInt64Max) {
    throw std::invalid_argument("Tensor::numel: bad shape " + shape_text(shape));
  }
  return static_cast<std::int64_t>(n);
}

Tensor make_tensor(const float* data, std::vector<std::int64_t> shape) {
  return make_typed(data, std::move(shape), DType::F32);
}
Tensor make_tensor(const double* data, std::vector<std::int64_t> shape) {
  return make_typed(data, std::move(shape), DType::F64);
}
Tensor make_tensor(const std::int32_t* data, std::vector<std::int64_t> shape) {
  return make_typed(data, std::move(shape), DType::I32);
}
Tensor make_tensor(const std::int64_t* data, std::vector<std::int64_t> shape) {
  return make_typed(data, std::move(shape), DType::I64);
}

std::string encode_safetensors(const TensorFile& file) {
  // Built by hand rather than through a JSON object so that the key order
  // (metadata, then tensors by name, then dtype/shape/data_offsets) is fixed.
  std::string header = "{";
  std::string data;
  try {
    if (!file.metadata.empty()) {
      header += "\"__metadata__\":" + json(file.metadata).dump();
    }
    for (const auto& [name, tensor] : file.tensors) {
      if (name == kMetadataKey) {
        throw std::invalid_argument("encode_safetensors: a tensor is named __metadata__");
      }
      std::uint64_t size = 0;
      if (!checked_byte_size(tensor.shape, tensor.dtype, &size) || size != tensor.bytes.size()) {
        throw std::invalid_argument("encode_safetensors: tensor " + quote(name) + " has " +
                                    std::to_string(tensor.bytes.size()) +
                                    " bytes, which does not match its shape " +
                                    shape_text(tensor.shape));
      }
      if (header.size() > 1) header += ',';
      header += json(name).dump();
      header += ":{\"dtype\":\"";
      header += dtype_name(tensor.dtype);
      header += "\",\"shape\":" + json(tensor.shape).dump();
      header += ",\"data_offsets\":[" + std::to_string(data.size()) + ",";
      data += tensor.bytes;
      header += std::to_string(data.size()) + "]}";
    }
  } catch (const json::type_error& e) {
    throw std::invalid_argument(std::string("encode_safetensors: ") + e.what());
  }
  header += '}';
  // Pad so that the data buffer starts 8-byte aligned, as the spec allows.
  header.append((8 - header.size() % 8) % 8, ' ');

  std::string out;
  out.reserve(8 + header.size() + data.size());
  std::uint64_t length = header.size();
  for (int i = 0; i < 8; ++i) {
    out.push_back(static_cast<char>(length & 0xff));
    length >>= 8;
  }
  out += header;
  out += data;
  return out;
}

TensorFile decode_safetensors(std::string_view bytes, const std::string& path) {
  if (bytes.size() < 8) {
    throw FileError(path, "file is too short for a safetensors header (" +
                              std::to_string(bytes.size()) + " bytes, need at least 8)");
  }
  std::uint64_t header_size = 0;
  for (int i = 7; i >= 0; --i) {
    header_size = (header_size << 8) | static_cast<unsigned char>(bytes[i]);
  }
  if (header_size == 0) throw FileError(path, "header length is zero");
  if (header_size > kMaxHeaderBytes) {
    throw FileError(path, "header length " + std::to_string(header_size) +
                              " exceeds the limit of " + std::to_string(kMaxHeaderBytes) +
                              " bytes");
  }
  if (header_size > bytes.size() - 8) {
    throw FileError(path, "file is truncated: header length " + std::to_string(header_size) +
                              " is larger than the " + std::to_string(bytes.size() - 8) +
                              " bytes after the length prefix");
  }
  const std::string_view header = bytes.substr(8, header_size);
  const std::string_view data = bytes.substr(8 + header_size);
  if (header.front() != '{') {
    throw FileError(path, "header is not a JSON object (it must start with '{')");
  }

  try {
    // Syntax and nesting depth first, before any DOM is built.
    const std::string problem = json_problem(header, kMaxJsonDepth);
    if (!problem.empty()) throw FileError(path, "header is not valid JSON (" + problem + ")");
    const json root = json::parse(header.begin(), header.end(), nullptr, false);
    if (!root.is_object()) throw FileError(path, "header is not a JSON object");

    TensorFile file;
    std::vector<Entry> entries;
    entries.reserve(root.size());
    for (const auto& [name, value] : root.get_ref<const json::object_t&>()) {
      if (name == kMetadataKey) {
        file.metadata = parse_metadata(value, path);
      } else {
        entries.push_back(parse_entry(name, value, data.size(), path));
      }
    }
    // Checked before copying so overlapping entries cannot multiply the
    // bytes we allocate.
    check_coverage(&entries, data.size(), path);
    for (const Entry& entry : entries) {
      Tensor& tensor = file.tensors[*entry.name];
      tensor.dtype = entry.dtype;
      tensor.shape = entry.shape;
      tensor.bytes.assign(data.data() + entry.begin,
                          static_cast<std::size_t>(entry.end - entry.begin));
    }
    return file;
  } catch (const json::exception& e) {
    // Not expected after the checks above; keeps the FileError contract.
    throw FileError(path, std::string("malformed header: ") + e.what());
  }
}

void save_safetensors(const std::string& path, const TensorFile& file) {
  write_file_atomically(path, encode_safetensors(file));
}

TensorFile load_safetensors(const std::string& path) {
  return decode_safetensors(read_input_file(path, kMaxModelBytes, "a checkpoint"), path);
}

std::vector<float> read_f32(const TensorFile& file, const std::string& name,
                            const std::vector<std::int64_t>& expected_shape,
                            const std::string& path) {
  return read_typed<float>(false, file, name, expected_shape, path, DType::F32);
}

std::vector<double> read_f64(const TensorFile& file, const std::string& name,
                             const std::vector<std::int64_t>& expected_shape,
                             const std::string& path) {
  return read_typed<double>(false, file, name, expected_shape, path, DType::F64);
}

std::vector<double> read_f64_limits(const TensorFile& file, const std::string& name,
                                    const std::vector<std::int64_t>& expected_shape,
                                    const std::string& path) {
  return read_typed<double>(true, file, name, expected_shape, path, DType::F64);
}

std::vector<std::int64_t> read_i64(const TensorFile& file, const std::string& name,
                                   const std::vector<std::int64_t>& expected_shape,
                                   const std::string& path) {
  return read_typed<std::int64_t>(false, file, name, expected_shape, path, DType::I64);
}

std::vector<std::int32_t> read_i32(const TensorFile& file, const std::string& name,
                                   const std::vector<std::int64_t>& expected_shape,
                                   const std::string& path) {
  return read_typed<std::int32_t>(false, file, name, expected_shape, path, DType::I32);
}

}  // namespace innik::detail
