#include "core/safetensors.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/input_file.hpp"

namespace innik::detail {
namespace {

using ::testing::HasSubstr;
using namespace std::string_literals;

constexpr const char* kPath = "weights/model.safetensors";

// A file from raw header text and data bytes, for hand-made malformed input.
std::string with_header(const std::string& header, const std::string& data = "") {
  std::string out;
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) {
    out.push_back(static_cast<char>(n & 0xff));
    n >>= 8;
  }
  return out + header + data;
}

std::uint64_t header_length(const std::string& bytes) {
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(bytes[i]);
  return n;
}

Tensor make_u8(const std::vector<std::uint8_t>& values, std::vector<std::int64_t> shape) {
  Tensor t;
  t.dtype = DType::U8;
  t.shape = std::move(shape);
  t.bytes.assign(values.begin(), values.end());
  return t;
}

// Several dtypes and shapes, including a scalar and empty tensors.
TensorFile sample_file() {
  TensorFile file;
  const std::vector<float> f32 = {1.5f, -2.0f, 3.25f, 0.0f, 1e-30f, -7.0f};
  const std::vector<double> f64 = {3.141592653589793, -1e300, 2.5, 0.1};
  const std::int32_t i32 = -123456;
  const std::vector<std::int64_t> i64 = {std::numeric_limits<std::int64_t>::min(), 0,
                                         std::numeric_limits<std::int64_t>::max()};
  file.tensors["weight"] = make_tensor(f32.data(), {2, 3});
  file.tensors["bias"] = make_tensor(f64.data(), {4});
  file.tensors["scalar"] = make_tensor(&i32, {});
  file.tensors["empty"] = make_tensor(static_cast<const std::int64_t*>(nullptr), {0});
  file.tensors["empty2d"] = make_tensor(static_cast<const float*>(nullptr), {3, 0});
  file.tensors["counts"] = make_tensor(i64.data(), {3, 1});
  file.tensors["mask"] = make_u8({1, 0, 255}, {3});
  file.metadata["format"] = "pt";
  file.metadata["robot"] = "panda \u00e9";
  return file;
}

void expect_same(const TensorFile& a, const TensorFile& b) {
  EXPECT_EQ(a.metadata, b.metadata);
  ASSERT_EQ(a.tensors.size(), b.tensors.size());
  for (const auto& [name, tensor] : a.tensors) {
    SCOPED_TRACE(name);
    const auto it = b.tensors.find(name);
    ASSERT_NE(it, b.tensors.end());
    EXPECT_EQ(tensor.dtype, it->second.dtype);
    EXPECT_EQ(tensor.shape, it->second.shape);
    EXPECT_EQ(tensor.bytes, it->second.bytes);
  }
}

TEST(SafetensorsDType, SizesAndNames) {
  EXPECT_EQ(dtype_size(DType::F32), 4u);
  EXPECT_EQ(dtype_size(DType::F64), 8u);
  EXPECT_EQ(dtype_size(DType::I32), 4u);
  EXPECT_EQ(dtype_size(DType::I64), 8u);
  EXPECT_EQ(dtype_size(DType::U8), 1u);
  EXPECT_STREQ(dtype_name(DType::F32), "F32");
  EXPECT_STREQ(dtype_name(DType::F64), "F64");
  EXPECT_STREQ(dtype_name(DType::I32), "I32");
  EXPECT_STREQ(dtype_name(DType::I64), "I64");
  EXPECT_STREQ(dtype_name(DType::U8), "U8");
}

TEST(SafetensorsTensor, MakeTensorAndNumel) {
  const double values[] = {1, 2, 3, 4, 5, 6};
  const Tensor t = make_tensor(values, {2, 3});
  EXPECT_EQ(t.dtype, DType::F64);
  EXPECT_EQ(t.numel(), 6);
  EXPECT_EQ(t.bytes.size(), 48u);
  const float one = 1.0f;
  EXPECT_EQ(make_tensor(&one, {}).numel(), 1);
  EXPECT_EQ(make_tensor(static_cast<const float*>(nullptr), {0}).numel(), 0);
  EXPECT_THROW(make_tensor(values, {-1, 2}), std::invalid_argument);
  EXPECT_THROW(make_tensor(static_cast<const double*>(nullptr), {2}), std::invalid_argument);
  Tensor huge;
  huge.shape = {std::int64_t{1} << 40, std::int64_t{1} << 40};
  EXPECT_THROW(huge.numel(), std::invalid_argument);
}

TEST(SafetensorsRoundTrip, SeveralDtypesAndShapes) {
  const TensorFile file = sample_file();
  const TensorFile back = decode_safetensors(encode_safetensors(file), kPath);
  expect_same(file, back);
  EXPECT_EQ(read_i32(back, "scalar", {}, kPath), std::vector<std::int32_t>{-123456});
  EXPECT_TRUE(read_i64(back, "empty", {0}, kPath).empty());
  EXPECT_TRUE(read_f32(back, "empty2d", {3, 0}, kPath).empty());
  EXPECT_EQ(read_f32(back, "weight", {2, 3}, kPath),
            (std::vector<float>{1.5f, -2.0f, 3.25f, 0.0f, 1e-30f, -7.0f}));
  EXPECT_EQ(read_f64(back, "bias", {4}, kPath),
            (std::vector<double>{3.141592653589793, -1e300, 2.5, 0.1}));
  EXPECT_EQ(read_i64(back, "counts", {3, 1}, kPath),
            (std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(), 0,
                                       std::numeric_limits<std::int64_t>::max()}));
}

TEST(SafetensorsRoundTrip, EmptyFileAndOnlyEmptyTensors) {
  TensorFile none;
  const std::string bytes = encode_safetensors(none);
  EXPECT_EQ(bytes, with_header("{}      "));
  expect_same(none, decode_safetensors(bytes, kPath));

  TensorFile empties;
  empties.tensors["a"] = make_tensor(static_cast<const float*>(nullptr), {0});
  empties.tensors["b"] = make_tensor(static_cast<const double*>(nullptr), {0, 7});
  expect_same(empties, decode_safetensors(encode_safetensors(empties), kPath));
}

TEST(SafetensorsEncode, HeaderIsPaddedToEightBytes) {
  for (int name_length = 0; name_length < 20; ++name_length) {
    SCOPED_TRACE(name_length);
    TensorFile file;
    const float value = 2.0f;
    file.tensors[std::string(name_length, 'n')] = make_tensor(&value, {1});
    const std::string bytes = encode_safetensors(file);
    const std::uint64_t n = header_length(bytes);
    EXPECT_EQ(n % 8, 0u);
    ASSERT_EQ(bytes.size(), 8 + n + 4);
    // Padding is spaces after the closing brace.
    const std::string header = bytes.substr(8, n);
    const std::size_t brace = header.find_last_of('}');
    EXPECT_EQ(header.find_first_not_of(' ', brace + 1), std::string::npos);
    EXPECT_LT(header.size() - brace - 1, 8u);
  }
}

TEST(SafetensorsEncode, MatchesHandWrittenBytes) {
  TensorFile file;
  const float values[] = {1.0f, 2.0f};
  file.tensors["x"] = make_tensor(values, {2});
  file.metadata["a"] = "b";
  // 79 bytes of JSON plus one space of padding = 80 = 0x50; then 1.0f and
  // 2.0f as little-endian IEEE 754.
  const std::string expected =
      "\x50\0\0\0\0\0\0\0"s
      R"({"__metadata__":{"a":"b"},"x":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}} )"
      "\0\0\x80\x3f\0\0\0\x40"s;
  EXPECT_EQ(encode_safetensors(file), expected);
  expect_same(file, decode_safetensors(expected, kPath));
}

TEST(SafetensorsEncode, RejectsInconsistentInput) {
  TensorFile bad_size;
  bad_size.tensors["x"].shape = {2};
  bad_size.tensors["x"].bytes = "abc";
  EXPECT_THROW(encode_safetensors(bad_size), std::invalid_argument);

  TensorFile reserved;
  const float value = 1.0f;
  reserved.tensors["__metadata__"] = make_tensor(&value, {});
  EXPECT_THROW(encode_safetensors(reserved), std::invalid_argument);

  TensorFile bad_utf8;
  bad_utf8.tensors["\xff"] = make_tensor(&value, {});
  EXPECT_THROW(encode_safetensors(bad_utf8), std::invalid_argument);

  TensorFile bad_metadata;
  bad_metadata.metadata["k"] = "\xc3";
  EXPECT_THROW(encode_safetensors(bad_metadata), std::invalid_argument);
}

TEST(SafetensorsDecode, AcceptsUnpaddedHeaderAndAnyKeyOrder) {
  const TensorFile file =
      decode_safetensors(with_header(R"({"b":{"data_offsets":[4,5],"shape":[],"dtype":"U8"},)"
                                     R"("a":{"shape":[1],"dtype":"I32","data_offsets":[0,4]}})",
                                     "\x07\0\0\0\x09"s),
                         kPath);
  EXPECT_EQ(read_i32(file, "a", {1}, kPath), std::vector<std::int32_t>{7});
  EXPECT_EQ(file.tensors.at("b").bytes, "\x09");
  EXPECT_TRUE(file.metadata.empty());
}

// One malformed input and a word its error message must contain.
struct Rejection {
  const char* label;
  std::string bytes;
  const char* keyword;
};

std::string entry(const std::string& body) { return R"({"t":)" + body + "}"; }

std::vector<Rejection> rejections() {
  const std::string four(4, '\0');
  const std::string eight(8, '\0');
  return {
      {"TooShort", "\x05\0\0"s, "too short"},
      {"Empty", "", "too short"},
      {"ZeroHeaderLength", eight, "zero"},
      {"HeaderAboveLimit", "\x01\xe1\xf5\x05\0\0\0\0{}"s, "limit"},
      {"HeaderLongerThanFile", "\x40\0\0\0\0\0\0\0{}"s, "truncated"},
      {"HugeHeaderLength", "\xff\xff\xff\xff\xff\xff\xff\xff{}"s, "limit"},
      {"NotJson", with_header("{abc"), "valid JSON"},
      {"UnclosedObject", with_header(R"({"t":{"dtype":"F32")"), "valid JSON"},
      {"TrailingGarbage", with_header("{} x"), "valid JSON"},
      {"InvalidUtf8", with_header("{\"\xff\":1}"), "valid JSON"},
      {"NotAnObject", with_header("[1,2]"), "not a JSON object"},
      {"LeadingSpace", with_header(" {}"), "not a JSON object"},
      {"NestedTooDeep",
       with_header(R"({"t":)" + std::string(100, '[') + std::string(100, ']') + "}"), "nested"},
      {"EntryNotObject", with_header(entry("5")), "not a JSON object"},
      {"MissingDtype", with_header(entry(R"({"shape":[1],"data_offsets":[0,4]})"), four),
       "missing \"dtype\""},
      {"DtypeNotString",
       with_header(entry(R"({"dtype":4,"shape":[1],"data_offsets":[0,4]})"), four),
       "\"dtype\" is not a string"},
      {"UnknownDtype",
       with_header(entry(R"({"dtype":"BF16","shape":[2],"data_offsets":[0,4]})"), four),
       "unknown dtype"},
      {"MissingShape", with_header(entry(R"({"dtype":"F32","data_offsets":[0,4]})"), four),
       "missing \"shape\""},
      {"ShapeNotArray",
       with_header(entry(R"({"dtype":"F32","shape":1,"data_offsets":[0,4]})"), four),
       "\"shape\" is not an array"},
      {"ShapeFloatDim",
       with_header(entry(R"({"dtype":"F32","shape":[1.0],"data_offsets":[0,4]})"), four),
       "non-integer"},
      {"ShapeStringDim",
       with_header(entry(R"({"dtype":"F32","shape":["1"],"data_offsets":[0,4]})"), four),
       "non-integer"},
      {"NegativeDim",
       with_header(entry(R"({"dtype":"F32","shape":[-1],"data_offsets":[0,4]})"), four),
       "negative"},
      {"DimAboveInt64",
       with_header(entry(R"({"dtype":"U8","shape":[9223372036854775808],)"
                         R"("data_offsets":[0,4]})"),
                   four),
       "too large"},
      {"NumelOverflow",
       with_header(entry(R"({"dtype":"U8","shape":[4294967296,4294967296],)"
                         R"("data_offsets":[0,4]})"),
                   four),
       "overflow"},
      {"ByteSizeOverflow",
       with_header(entry(R"({"dtype":"F64","shape":[2305843009213693952],)"
                         R"("data_offsets":[0,4]})"),
                   four),
       "overflow"},
      {"MissingOffsets", with_header(entry(R"({"dtype":"F32","shape":[1]})"), four),
       "missing \"data_offsets\""},
      {"OffsetsNotArray",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":4})"), four), "data_offsets"},
      {"OffsetsOneValue",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[4]})"), four),
       "data_offsets"},
      {"OffsetsThreeValues",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[0,4,4]})"), four),
       "data_offsets"},
      {"OffsetsNegative",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[-4,0]})"), four),
       "non-negative"},
      {"OffsetsFloat",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[0,4.0]})"), four),
       "non-negative integers"},
      {"EndBeforeBegin",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[4,0]})"), eight),
       "before begin"},
      {"OffsetsBeyondBuffer",
       with_header(entry(R"({"dtype":"F32","shape":[2],"data_offsets":[0,8]})"), four), "beyond"},
      {"HugeOffsets",
       with_header(entry(R"({"dtype":"U8","shape":[1],)"
                         R"("data_offsets":[18446744073709551614,18446744073709551615]})"),
                   four),
       "beyond"},
      {"ByteCountMismatch",
       with_header(entry(R"({"dtype":"F32","shape":[2],"data_offsets":[0,4]})"), four), "mismatch"},
      {"Overlap",
       with_header(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                   R"("b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                   eight),
       "overlap"},
      {"SameRange",
       with_header(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                   R"("b":{"dtype":"I32","shape":[1],"data_offsets":[0,4]}})",
                   four),
       "overlap"},
      {"HoleBetween",
       with_header(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                   R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
                   std::string(12, '\0')),
       "gap"},
      {"HoleAtStart",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[4,8]})"), eight), "gap"},
      {"TrailingBytes",
       with_header(entry(R"({"dtype":"F32","shape":[1],"data_offsets":[0,4]})"), eight),
       "trailing"},
      {"TrailingBytesNoTensors", with_header("{}", "x"), "trailing"},
      {"MetadataNotObject", with_header(R"({"__metadata__":["a"]})"),
       "\"__metadata__\" is not a JSON object"},
      {"MetadataNull", with_header(R"({"__metadata__":null})"),
       "\"__metadata__\" is not a JSON object"},
      {"MetadataValueNotString", with_header(R"({"__metadata__":{"k":1}})"), "not a string"},
  };
}

class SafetensorsRejects : public ::testing::TestWithParam<Rejection> {};

TEST_P(SafetensorsRejects, WithFileErrorNamingPathAndProblem) {
  const Rejection& r = GetParam();
  try {
    decode_safetensors(r.bytes, kPath);
    ADD_FAILURE() << "decoded without error";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), kPath);
    EXPECT_THAT(e.what(), HasSubstr(kPath));
    EXPECT_THAT(e.what(), HasSubstr(r.keyword));
  }
}

INSTANTIATE_TEST_SUITE_P(Malformed, SafetensorsRejects, ::testing::ValuesIn(rejections()),
                         [](const ::testing::TestParamInfo<Rejection>& info) {
                           return std::string(info.param.label);
                         });

TEST(SafetensorsDecode, MessagesNameTheTensor) {
  try {
    decode_safetensors(
        with_header(R"({"layer0.w":{"dtype":"F16","shape":[1],"data_offsets":[0,2]}})", "ab"),
        kPath);
    ADD_FAILURE() << "decoded without error";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr("layer0.w"));
    EXPECT_THAT(e.what(), HasSubstr("F16"));
  }
}

// Calls decode and reports anything other than success or FileError.
void expect_decodes_or_file_error(const std::string& bytes) {
  try {
    const TensorFile file = decode_safetensors(bytes, kPath);
    for (const auto& [name, tensor] : file.tensors) {
      EXPECT_EQ(tensor.bytes.size(),
                static_cast<std::size_t>(tensor.numel()) * dtype_size(tensor.dtype));
    }
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(kPath));
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception: " << e.what();
  }
}

TEST(SafetensorsDecode, EveryTruncationIsRejected) {
  const std::string bytes = encode_safetensors(sample_file());
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    SCOPED_TRACE(length);
    EXPECT_THROW(decode_safetensors(std::string_view(bytes).substr(0, length), kPath), FileError);
  }
}

TEST(SafetensorsDecode, SingleByteFlipsInHeaderNeverCrash) {
  const std::string bytes = encode_safetensors(sample_file());
  const std::size_t header_end = 8 + header_length(bytes);
  for (std::size_t i = 0; i < header_end; ++i) {
    for (const unsigned char mask : {0x01, 0x02, 0x04, 0x08, 0x10, 0x20, 0x40, 0x80, 0xff}) {
      std::string mutated = bytes;
      mutated[i] = static_cast<char>(static_cast<unsigned char>(mutated[i]) ^ mask);
      SCOPED_TRACE(testing::Message() << "byte " << i << " mask " << int{mask});
      expect_decodes_or_file_error(mutated);
    }
  }
}

TEST(SafetensorsDecode, RandomHeaderMutationsNeverCrash) {
  const std::string bytes = encode_safetensors(sample_file());
  const std::size_t header_end = 8 + header_length(bytes);
  std::mt19937 rng(12345);
  std::uniform_int_distribution<std::size_t> position(8, header_end - 1);
  const std::string alphabet = "{}[]\",:-0123456789eE. \\u\xff";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string mutated = bytes;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      mutated[position(rng)] = alphabet[rng() % alphabet.size()];
    }
    SCOPED_TRACE(trial);
    expect_decodes_or_file_error(mutated);
  }
}

TEST(SafetensorsRead, ValidatesNameDtypeShapeAndValues) {
  const TensorFile file = decode_safetensors(encode_safetensors(sample_file()), kPath);
  const auto expect_error = [](auto&& call, const std::string& keyword) {
    try {
      call();
      ADD_FAILURE() << "no error; expected one containing " << keyword;
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), HasSubstr(kPath));
      EXPECT_THAT(e.what(), HasSubstr(keyword));
    }
  };
  // -1 matches any size.
  EXPECT_EQ(read_f32(file, "weight", {-1, 3}, kPath).size(), 6u);
  EXPECT_EQ(read_f32(file, "weight", {-1, -1}, kPath).size(), 6u);

  expect_error([&] { read_f32(file, "nope", {2, 3}, kPath); }, "\"nope\" is missing");
  expect_error([&] { read_f64(file, "weight", {2, 3}, kPath); }, "dtype F32, expected F64");
  expect_error([&] { read_i32(file, "counts", {3, 1}, kPath); }, "dtype I64, expected I32");
  expect_error([&] { read_i64(file, "scalar", {}, kPath); }, "dtype I32, expected I64");
  expect_error([&] { read_f32(file, "mask", {3}, kPath); }, "dtype U8");
  expect_error([&] { read_f32(file, "weight", {3, 2}, kPath); }, "\"weight\" has shape [2, 3]");
  expect_error([&] { read_f32(file, "weight", {6}, kPath); }, "expected [6]");
  expect_error([&] { read_f32(file, "weight", {2, 3, 1}, kPath); }, "shape");
  expect_error([&] { read_i32(file, "scalar", {1}, kPath); }, "shape []");
  expect_error([&] { read_f64(file, "bias", {-1, 4}, kPath); }, "expected [any, 4]");
}

TEST(SafetensorsRead, RejectsNonFiniteFloats) {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    SCOPED_TRACE(bad);
    TensorFile file;
    const float f32[] = {1.0f, static_cast<float>(bad)};
    const double f64[] = {0.0, 1.0, bad};
    file.tensors["f"] = make_tensor(f32, {2});
    file.tensors["d"] = make_tensor(f64, {3});
    const TensorFile back = decode_safetensors(encode_safetensors(file), kPath);
    try {
      read_f32(back, "f", {2}, kPath);
      ADD_FAILURE() << "accepted a non-finite float";
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), HasSubstr("non-finite"));
      EXPECT_THAT(e.what(), HasSubstr("\"f\""));
      EXPECT_THAT(e.what(), HasSubstr("index 1"));
    }
    try {
      read_f64(back, "d", {3}, kPath);
      ADD_FAILURE() << "accepted a non-finite double";
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), HasSubstr("non-finite"));
      EXPECT_THAT(e.what(), HasSubstr("index 2"));
    }
  }
}

TEST(SafetensorsRead, RejectsHandBuiltTensorWithWrongByteCount) {
  TensorFile file;
  file.tensors["x"].dtype = DType::F32;
  file.tensors["x"].shape = {2};
  file.tensors["x"].bytes = "abc";
  EXPECT_THROW(read_f32(file, "x", {2}, kPath), FileError);
}

TEST(SafetensorsFile, SaveAndLoad) {
  const std::string path = ::testing::TempDir() + "innik_safetensors_test.safetensors";
  const TensorFile file = sample_file();
  save_safetensors(path, file);
  expect_same(file, load_safetensors(path));
  EXPECT_EQ(read_input_file(path, kMaxModelBytes, "a test file"), encode_safetensors(file));

  // A corrupt file on disk is a FileError that names it.
  write_file_atomically(path, "\x02\0\0\0\0\0\0\0{"s);
  try {
    load_safetensors(path);
    ADD_FAILURE() << "loaded a corrupt file";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  std::remove(path.c_str());
  EXPECT_THROW(load_safetensors(path), FileError);
}

}  // namespace
}  // namespace innik::detail
