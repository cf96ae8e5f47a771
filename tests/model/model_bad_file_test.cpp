// Model files that must be refused: missing, truncated, foreign, of a newer
// format, with bad metadata, tensors or values, and every truncation and
// single-bit flip of a small model.
#include "innik/model/model.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "model_fixtures.hpp"

#include <cstdint>
#include <exception>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "model/stored_robot.hpp"

namespace innik {
namespace {

using detail::TensorFile;
using innik::testing::expect_file_error;
using innik::testing::expect_refused_after;
using innik::testing::kInf;
using innik::testing::kPath;
using innik::testing::make_model;
using innik::testing::panda_model;
using innik::testing::panda_position_chain;
using innik::testing::temp_path;
using innik::testing::with_inn;

// ------------------------------------------------------------ bad files

TEST(ModelFile, MissingFileAndDirectory) {
  const std::string missing = temp_path("does_not_exist.innik");
  expect_file_error([&] { load_model(missing); }, {"cannot open"}, missing);
  const std::string dir = ::testing::TempDir();
  expect_file_error([&] { load_model(dir); }, {"directory"}, dir);
}

TEST(ModelFile, EmptyFileAndGarbage) {
  const std::string path = temp_path("empty.innik");
  { std::ofstream(path, std::ios::binary | std::ios::trunc); }
  expect_file_error([&] { load_model(path); }, {"too short"}, path);
  std::remove(path.c_str());

  expect_file_error([] { decode_model("", kPath); }, {"too short"});
  Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    std::string garbage(8 + rng.uniform_int(200), '\0');
    for (char& c : garbage) c = static_cast<char>(rng.uniform_int(256));
    if (trial % 2 == 0) {  // a plausible length prefix, garbage header
      for (int i = 0; i < 8; ++i) garbage[i] = 0;
      garbage[0] = static_cast<char>(garbage.size() - 8);
    }
    expect_file_error([&] { decode_model(garbage, kPath); }, {});
  }
}

TEST(ModelFile, SafetensorsFileThatIsNoModel) {
  TensorFile file;
  const std::vector<float> w = {1, 2, 3, 4};
  file.tensors["weight"] = detail::make_tensor(w.data(), {2, 2});
  expect_file_error([&] { decode_model(detail::encode_safetensors(file), kPath); },
                    {"not an innik model", "format"});
  file.metadata["format"] = "pytorch";
  expect_file_error([&] { decode_model(detail::encode_safetensors(file), kPath); },
                    {"not an innik model", "pytorch"});
}

TEST(ModelFile, FormatVersion) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  expect_refused_after(model, [](TensorFile& f) { f.metadata["format_version"] = "3"; },
                       {"newer innik", "format version 3", "reads up to 2"});
  expect_refused_after(
      model, [](TensorFile& f) { f.metadata["format_version"] = "99999999999999999999999"; },
      {"newer innik"});
  for (const char* bad : {"", "1.0", "-1", " 1", "one"}) {
    SCOPED_TRACE(bad);
    expect_refused_after(model, [&](TensorFile& f) { f.metadata["format_version"] = bad; },
                         {"format_version", "not an integer"});
  }
  expect_refused_after(model, [](TensorFile& f) { f.metadata["format_version"] = "0"; },
                       {"format_version", "invalid"});
  expect_refused_after(model, [](TensorFile& f) { f.metadata.erase("format_version"); },
                       {"format_version", "missing"});
}

TEST(ModelFile, BadMetadata) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  for (const char* key : {"robot", "dof", "pose_dim", "inn", "density", "method", "recipe",
                          "summary", "innik_version"}) {
    SCOPED_TRACE(key);
    expect_refused_after(model, [&](TensorFile& f) { f.metadata.erase(key); },
                         {std::string("\"") + key + "\" is missing"});
  }
  auto set = [](const char* key, std::string value) {
    return [=](TensorFile& f) { f.metadata[key] = value; };
  };
  expect_refused_after(model, set("robot", "scara[1,2]"), {"robot", "unknown"});
  expect_refused_after(model, set("robot", "planar[0.5,-1,1]"), {"robot"});
  expect_refused_after(model, set("robot", "planar[1,1]"), {"dof", "4", "2"});
  expect_refused_after(model, set("dof", "5"), {"dof", "5"});
  expect_refused_after(model, set("dof", "four"), {"dof", "not an integer"});
  expect_refused_after(model, set("pose_dim", "3"), {"pose_dim"});
  expect_refused_after(model, set("density", "mixture"), {"density", "mixture"});
  expect_refused_after(model, set("recipe", "{\"a\": "), {"recipe", "JSON"});
  expect_refused_after(model, set("summary", std::string(100000, '[')), {"summary", "JSON"});
}

TEST(ModelFile, BadInnConfig) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  const std::string good = R"("dim":4,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":1.7)";
  auto inn = [](std::string value) { return [=](TensorFile& f) { f.metadata["inn"] = value; }; };
  expect_refused_after(model, inn("{"), {"inn", "not valid JSON"});
  expect_refused_after(model, inn("[4, 3]"), {"inn", "not a JSON object"});
  expect_refused_after(model, inn("{" + good + "}"), {"inn", "missing \"seed\""});
  expect_refused_after(model, inn("{" + good + ",\"seed\":1,\"x\":1}"), {"inn", "unknown key"});
  expect_refused_after(model, inn("{" + good + ",\"seed\":-1}"), {"inn", "seed"});
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":0,"hidden":16,"hidden_layers":2,"clamp":1.7,"seed":1})"),
      {"inn", "blocks"});
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":"big","seed":1})"),
      {"inn", "clamp"});
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":3.5,"hidden":16,"hidden_layers":2,"clamp":1,"seed":1})"),
      {"inn", "blocks"});
  expect_refused_after(
      model,
      inn(R"({"dim":4,"blocks":3,"hidden":4294967312,"hidden_layers":2,"clamp":1,"seed":1})"),
      {"inn", "hidden"});
  expect_refused_after(
      model, inn(R"({"dim":3,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":1.7,"seed":1})"),
      {"inn", "dim 3", "dof 4"});
  // Wider than the arm is a padded network (robot/feature_view.hpp): this
  // file's weights are 4 wide, so its tensors are refused.
  expect_refused_after(
      model, inn(R"({"dim":5,"blocks":3,"hidden":16,"hidden_layers":2,"clamp":1.7,"seed":1})"),
      {"block0.net1.layer2.weight", "expected [16, 6]"});
  // A config that would need far more weights than the file holds is
  // refused before anything of that size is allocated.
  expect_refused_after(
      model, inn(R"({"dim":4,"blocks":64,"hidden":8192,"hidden_layers":16,"clamp":1.7,"seed":1})"),
      {"block0.net1.layer0.weight", "shape"});
}

TEST(ModelFile, BadTensors) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  expect_refused_after(model, [](TensorFile& f) { f.tensors.erase("block1.net2.layer1.bias"); },
                       {"\"block1.net2.layer1.bias\"", "missing"});
  expect_refused_after(model, [](TensorFile& f) { f.tensors.erase("density.covariance"); },
                       {"density.covariance", "missing"});
  expect_refused_after(model, [](TensorFile& f) { f.tensors.erase("perm0"); },
                       {"perm0", "missing"});
  expect_refused_after(model,
                       [](TensorFile& f) { f.tensors["extra"] = f.tensors.at("prior.mean"); },
                       {"unexpected tensor", "extra"});
  expect_refused_after(model, [](TensorFile& f) { f.tensors["perm2"] = f.tensors.at("perm1"); },
                       {"unexpected tensor", "perm2"});
  expect_refused_after(model,
                       [](TensorFile& f) {
                         const std::vector<double> v(5, 0.0);
                         f.tensors["prior.mean"] = detail::make_tensor(v.data(), {5});
                       },
                       {"prior.mean", "shape [5]", "expected [4]"});
  expect_refused_after(
      model,
      [](TensorFile& f) {
        const std::vector<float> v(2 * 16, 0.0f);
        f.tensors["block0.net1.layer0.weight"] = detail::make_tensor(v.data(), {16, 2});
      },
      {"block0.net1.layer0.weight", "shape"});
  expect_refused_after(model,
                       [](TensorFile& f) {
                         const std::vector<float> v(4, 0.0f);
                         f.tensors["prior.std"] = detail::make_tensor(v.data(), {4});
                       },
                       {"prior.std", "dtype F32"});
}

TEST(ModelFile, BadValues) {
  const IkModel model = make_model(4, DensityKind::kGaussian);
  auto set_f32 = [](const char* name, int index, float value) {
    return [=](TensorFile& f) {
      std::memcpy(&f.tensors.at(name).bytes[sizeof(float) * index], &value, sizeof value);
    };
  };
  auto set_f64 = [](const char* name, int index, double value) {
    return [=](TensorFile& f) {
      std::memcpy(&f.tensors.at(name).bytes[sizeof(double) * index], &value, sizeof value);
    };
  };
  auto set_perm = [](std::vector<std::int64_t> perm) {
    return [=](TensorFile& f) { f.tensors["perm0"] = detail::make_tensor(perm.data(), {4}); };
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_refused_after(model, set_f32("block2.net1.layer1.weight", 17, nan),
                       {"block2.net1.layer1.weight", "NaN"});
  expect_refused_after(model, set_f32("block0.net2.layer2.bias", 1, INFINITY),
                       {"block0.net2.layer2.bias", "infinity"});
  expect_refused_after(model, set_perm({0, 0, 1, 2}), {"perm0", "not a permutation"});
  expect_refused_after(model, set_perm({0, 1, 2, 4}), {"perm0", "not a permutation"});
  expect_refused_after(model, set_perm({0, 1, 2, -3}), {"perm0", "not a permutation"});
  // Would read as 3 if narrowed to 32 bits before the check.
  expect_refused_after(model, set_perm({0, 1, 2, (std::int64_t{1} << 32) + 3}),
                       {"perm0", "not a permutation"});
  // Not positive definite: eigenvalues 3 and -1.
  expect_refused_after(model,
                       [](TensorFile& f) {
                         const std::vector<double> cov = {1, 2, 2, 1};
                         f.tensors["density.covariance"] = detail::make_tensor(cov.data(), {2, 2});
                       },
                       {"density", "covariance"});
  expect_refused_after(model, set_f64("density.covariance", 1, 0.25),
                       {"density", "covariance"});  // no longer symmetric
  expect_refused_after(model, set_f64("density.mean", 0, kInf), {"density.mean"});
  expect_refused_after(model, set_f64("prior.std", 2, -0.5), {"prior", "std[2]"});
  expect_refused_after(model, set_f64("prior.mean", 0, kInf), {"prior.mean"});
  expect_refused_after(model, set_f64("prior.lower", 1, std::nan("")), {"prior.lower", "NaN"});
  expect_refused_after(model,
                       [&](TensorFile& f) {
                         set_f64("prior.lower", 3, 1.0)(f);
                         set_f64("prior.upper", 3, 0.5)(f);
                       },
                       {"prior", "lower[3]"});
  expect_refused_after(make_model(4, DensityKind::kConditionalGaussian),
                       set_f64("density.joint_covariance", 0, -1.0),
                       {"density", "joint_covariance"});
}

TEST(ModelFile, RefusesBadMixtures) {
  const IkModel gmm = make_model(4, DensityKind::kGaussianMixture);  // K = 3, d = 2
  auto set_f64 = [](const std::string& name, std::size_t index, double value) {
    return [=](TensorFile& f) {
      std::memcpy(&f.tensors.at(name).bytes[sizeof(double) * index], &value, sizeof value);
    };
  };
  expect_refused_after(gmm, set_f64("density.weights", 0, 0.9), {"weights", "sum to 1"});
  expect_refused_after(gmm, set_f64("density.weights", 1, -0.1), {"weights", "entry 1"});
  expect_refused_after(gmm, set_f64("density.weights", 2, std::nan("")),
                       {"density.weights", "NaN"});
  expect_refused_after(gmm, set_f64("density.means", 3, kInf), {"density.means"});
  // Component 1's covariance [[1, 2], [2, 1]]: eigenvalues 3 and -1.
  expect_refused_after(gmm,
                       [&](TensorFile& f) {
                         for (const auto& [i, v] :
                              std::vector<std::pair<int, double>>{{4, 1}, {5, 2}, {6, 2}, {7, 1}}) {
                           set_f64("density.covariances", i, v)(f);
                         }
                       },
                       {"covariances", "component 1", "positive definite"});
  expect_refused_after(gmm, set_f64("density.covariances", 1, 0.123),
                       {"covariances", "component 0", "symmetric"});
  expect_refused_after(gmm, [](TensorFile& f) { f.tensors.erase("density.weights"); },
                       {"density.weights", "missing"});
  expect_refused_after(gmm,
                       [](TensorFile& f) {
                         const std::vector<double> w = {0.5, 0.5};
                         f.tensors["density.weights"] = detail::make_tensor(w.data(), {2});
                       },
                       {"density.means", "shape"});  // K = 2 but 3 means
  expect_refused_after(gmm,
                       [](TensorFile& f) {
                         const std::vector<double> w(65, 1.0 / 65);
                         f.tensors["density.weights"] = detail::make_tensor(w.data(), {65});
                       },
                       {"density.weights", "1 <= K <= 64"});
  const IkModel conditional = make_model(4, DensityKind::kConditionalGaussianMixture);
  expect_refused_after(conditional, set_f64("density.joint_covariances", 16 + 0, -1.0),
                       {"joint_covariances", "component 1"});
  expect_refused_after(conditional, [](TensorFile& f) { f.tensors.erase("density.joint_means"); },
                       {"density.joint_means", "missing"});
}

TEST(ModelFile, RefusesABadStoredUrdf) {
  const std::shared_ptr<const SpatialChain> chain = panda_position_chain();
  const IkModel model = panda_model(chain);
  const std::string xml = chain->urdf()->xml;
  auto set = [](const char* key, std::string value) {
    return [=](TensorFile& f) { f.metadata[key] = value; };
  };
  auto options = [&](nlohmann::json edit) {
    nlohmann::json o = nlohmann::json::parse(
        detail::decode_safetensors(encode_model(model), kPath).metadata.at("urdf_options"));
    o.merge_patch(edit);
    return set("urdf_options", o.dump());
  };
  expect_refused_after(model, [](TensorFile& f) { f.metadata.erase("urdf_options"); },
                       {"\"urdf_options\" is missing"});
  expect_refused_after(model, [](TensorFile& f) { f.metadata.erase("urdf"); },
                       {"\"urdf\" is missing"});
  // One byte changed where the XML stays valid: another hash, so another id.
  std::string changed = xml;
  changed[changed.find("0.333")] = '9';
  expect_refused_after(model, set("urdf", changed), {"\"urdf\"", "corrupted", chain->id()});
  expect_refused_after(model, set("urdf", xml.substr(0, xml.size() / 2)),
                       {"\"urdf\"", "does not rebuild", "not a valid URDF"});
  expect_refused_after(model, set("urdf", xml + std::string(detail::kMaxStoredUrdfBytes, ' ')),
                       {"\"urdf\"", "bytes, more than"});
  expect_refused_after(model, set("urdf_options", "{\"base\": "), {"urdf_options", "JSON"});
  expect_refused_after(model, set("urdf_options", "[1, 2]"), {"urdf_options", "object"});
  expect_refused_after(model, options({{"task", "sideways"}}), {"urdf_options", "sideways"});
  expect_refused_after(model, options({{"tip", 7}}), {"urdf_options", "\"tip\""});
  expect_refused_after(model, options({{"weights", {{"rotation", "x"}}}}),
                       {"urdf_options", "rotation", "not a number"});
  expect_refused_after(model, options({{"weights", {{"position", -1.0}}}}),
                       {"\"urdf\"", "does not rebuild", "weights"});
  expect_refused_after(model, options({{"tip", "panda_hand"}}), {"panda_hand", "no such link"});
  expect_refused_after(model, options({{"tip", "panda_link7"}}),
                       {"\"urdf\"", "panda_link7", "corrupted"});
  expect_refused_after(model, options({{"task", "full"}}), {"\"urdf\"", ":full", "corrupted"});
  // Refused with the robot given too: the file is corrupted either way.
  TensorFile file = detail::decode_safetensors(encode_model(model), kPath);
  file.metadata["urdf"] = changed;
  const std::string bytes = detail::encode_safetensors(file);
  expect_file_error([&] { decode_model(bytes, kPath, chain); }, {"corrupted"});
}

// ------------------------------------------------------ robustness sweeps

// A model small enough that sweeping every byte stays fast.
IkModel small_model() {
  const IkModel model = make_model(4, DensityKind::kGaussian, /*limits=*/true);
  InnConfig config = model.inn().config();
  config.blocks = 2;
  config.hidden = 3;
  config.hidden_layers = 1;
  Inn<float> inn(config);
  Rng rng(11);
  for (float& p : inn.params()) p = static_cast<float>(0.5 * rng.normal());
  return with_inn(model, inn);
}

TEST(ModelFile, EveryTruncationIsRefused) {
  const std::string bytes = encode_model(small_model());
  ASSERT_NO_THROW(decode_model(bytes, kPath));
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    try {
      decode_model(std::string_view(bytes).substr(0, length), kPath);
      ADD_FAILURE() << "truncation to " << length << " bytes was accepted";
    } catch (const FileError& e) {
      if (std::string(e.what()).find(kPath) == std::string::npos) {
        ADD_FAILURE() << "message without the path: " << e.what();
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "length " << length << ": not a FileError: " << e.what();
    }
  }
}

// Every single-bit flip either still loads a valid model or is refused
// with a FileError; nothing crashes and nothing else escapes.
TEST(ModelFile, EverySingleBitFlipLoadsOrIsRefused) {
  const std::string bytes = encode_model(small_model());
  int loaded = 0, refused = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string flipped = bytes;
      flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
      try {
        // What loads is consistent by construction, and must save again.
        const IkModel model = decode_model(flipped, kPath);
        decode_model(encode_model(model), kPath);
        ++loaded;
      } catch (const FileError&) {
        ++refused;
      } catch (const std::exception& e) {
        ADD_FAILURE() << "byte " << i << " bit " << bit << ": " << e.what();
      }
    }
  }
  // Flips in the weights load, flips in the structure do not.
  EXPECT_GT(loaded, 0);
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace innik
