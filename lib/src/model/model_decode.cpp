// Reading an innik model file (layout: model_format.hpp). The file is
// untrusted: every check happens before anything is sized from its
// contents, and every problem is a FileError.

#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/input_file.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "innik/model/model.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "innik/robot/feature_view.hpp"
#include "model/conditional_model.hpp"
#include "model/float_range.hpp"
#include "model/model_format.hpp"
#include "model/stored_robot.hpp"
#include "nn/inn_config_json.hpp"

namespace innik {
namespace {

using detail::DType;
using detail::expected_tensors;
using detail::is_valid_model_json;
using detail::kModelFormatName;
using detail::kRequiredModelKeys;
using detail::layer_name;
using detail::perm_name;
using detail::quote;
using detail::shape_text;
using detail::Tensor;
using detail::TensorFile;
using detail::TensorSpec;
using nlohmann::json;

// Parses a non-negative decimal integer with only digits (no sign, no
// spaces). Values above int64 max saturate there, so a huge format version
// still reads as "newer".
bool parse_decimal(const std::string& text, std::int64_t* out) {
  if (text.empty() || text.size() > 1000) return false;
  std::int64_t value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return false;
    if (value > (std::numeric_limits<std::int64_t>::max() - 9) / 10) {
      value = std::numeric_limits<std::int64_t>::max();
    } else {
      value = value * 10 + (c - '0');
    }
  }
  *out = value;
  return true;
}

class Decoder {
 public:
  Decoder(const TensorFile& file, const std::string& path) : file_(file), path_(path) {}

  FileError fail(const std::string& problem) const { return FileError(path_, problem); }

  const std::string& meta(const char* key) const { return file_.metadata.at(key); }

  void check_format() const {
    const auto& metadata = file_.metadata;
    const auto format = metadata.find("format");
    if (format == metadata.end()) {
      throw fail(std::string("not an innik model file: the metadata has no "
                             "\"format\" entry (expected \"") +
                 kModelFormatName + "\")");
    }
    if (format->second != kModelFormatName) {
      throw fail("not an innik model file: metadata \"format\" is " + quote(format->second) +
                 ", expected \"" + kModelFormatName + "\"");
    }
    const auto version = metadata.find("format_version");
    if (version == metadata.end()) {
      throw fail("metadata \"format_version\" is missing");
    }
    std::int64_t v = 0;
    if (!parse_decimal(version->second, &v)) {
      throw fail("metadata \"format_version\" is not an integer: " + quote(version->second));
    }
    if (v > kModelFormatVersion) {
      throw fail("written by a newer innik: format version " + version->second +
                 ", this build reads up to " + std::to_string(kModelFormatVersion));
    }
    if (v < 1) {
      throw fail("metadata \"format_version\" " + version->second +
                 " is invalid (versions start at 1)");
    }
    for (const char* key : kRequiredModelKeys) {
      if (metadata.count(key) == 0) {
        throw fail(std::string("metadata \"") + key + "\" is missing");
      }
    }
    if (!is_conditional()) {
      for (const char* key : {"inn", "density"}) {
        if (metadata.count(key) == 0) {
          throw fail(std::string("metadata \"") + key + "\" is missing");
        }
      }
    }
  }

  bool is_conditional() const { return file_.metadata.count("conditional") > 0; }
  // A version-1 conditional file also holds an identity ex-post network and
  // N(0, I), which the format then required: checked, then dropped.
  bool has_expost() const { return file_.metadata.count("inn") > 0; }

  // The robot the file names: the given one (it must be the one the model
  // names), else the URDF chain the file stores, else the planar arm its id
  // spells out. A stored URDF is checked even when a robot is given.
  std::shared_ptr<const Robot> robot(std::shared_ptr<const Robot> given) const {
    const std::string& id = meta("robot");
    std::shared_ptr<const Robot> stored = detail::read_stored_robot(file_.metadata, id, path_);
    std::shared_ptr<const Robot> robot = std::move(given);
    if (robot && robot->id() != id) {
      throw fail("metadata \"robot\": the model is for " + quote(id) +
                 ", not for the given robot " + quote(robot->id()) +
                 " (another URDF file, chain or task)");
    }
    if (!robot) robot = std::move(stored);
    if (!robot && id.rfind("urdf[", 0) == 0) {
      throw fail("metadata \"robot\" is the URDF chain " + quote(id) +
                 " and the file does not hold its URDF (written before model files carried "
                 "their robot): pass the URDF (--robot FILE; load_model(path, robot))");
    }
    try {
      if (!robot) robot = robot_from_id(id);
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("metadata \"robot\": ") + e.what());
    }
    check_count("dof", robot->dof(), *robot);
    check_count("pose_dim", robot->pose_dim(), *robot);
    return robot;
  }

  InnConfig inn_config(const Robot& robot) const {
    const std::string& text = meta("inn");
    if (!is_valid_model_json(text)) throw fail("metadata \"inn\" is not valid JSON");
    const json j = json::parse(text);
    InnConfig config;
    try {
      config = detail::inn_config_from_json(j);
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("metadata \"inn\": ") + e.what());
    }
    // Wider than the arm where θ is padded (robot/feature_view.hpp).
    if (!expost_width_fits(robot, config.dim)) {
      throw fail("metadata \"inn\": dim " + std::to_string(config.dim) +
                 " does not fit the robot's dof " + std::to_string(robot.dof()) + " and " +
                 std::to_string(robot.pose_feature_dim()) + " pose features (no latent dimensions)");
    }
    return config;
  }

  DensityKind density_kind() const {
    try {
      return density_kind_from_name(meta("density"));
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("metadata \"density\": ") + e.what());
    }
  }

  // A mixture's component count K, from the shape of density.weights (which
  // must be F64 [K] with 1 <= K <= kMaxMixtureComponents); 0 for the other
  // kinds. Read before the other tensors are checked, since their shapes
  // depend on it.
  int mixture_components(DensityKind kind) const {
    if (kind != DensityKind::kGaussianMixture && kind != DensityKind::kConditionalGaussianMixture) {
      return 0;
    }
    const auto it = file_.tensors.find("density.weights");
    if (it == file_.tensors.end()) {
      throw fail("tensor \"density.weights\" is missing (density " + quote(meta("density")) + ")");
    }
    const Tensor& weights = it->second;
    if (weights.dtype != DType::F64 || weights.shape.size() != 1 || weights.shape[0] < 1 ||
        weights.shape[0] > kMaxMixtureComponents) {
      throw fail("tensor \"density.weights\" has shape " + shape_text(weights.shape) +
                 ", expected F64 [K] with 1 <= K <= " + std::to_string(kMaxMixtureComponents));
    }
    return static_cast<int>(weights.shape[0]);
  }

  // Every expected tensor present with its dtype and shape, nothing else.
  void check_tensors(const std::vector<TensorSpec>& specs) const {
    std::set<std::string> names;
    for (const TensorSpec& spec : specs) {
      names.insert(spec.name);
      const auto it = file_.tensors.find(spec.name);
      if (it == file_.tensors.end()) {
        throw fail("tensor " + quote(spec.name) + " is missing");
      }
      const Tensor& tensor = it->second;
      if (tensor.dtype != spec.dtype) {
        throw fail("tensor " + quote(spec.name) + " has dtype " + detail::dtype_name(tensor.dtype) +
                   ", expected " + detail::dtype_name(spec.dtype));
      }
      if (tensor.shape != spec.shape) {
        throw fail("tensor " + quote(spec.name) + " has shape " + shape_text(tensor.shape) +
                   ", expected " + shape_text(spec.shape));
      }
    }
    for (const auto& [name, tensor] : file_.tensors) {
      if (names.count(name) == 0) {
        throw fail("unexpected tensor " + quote(name) +
                   " (not part of an innik model of this configuration)");
      }
    }
  }

  Inn<float> inn(const InnConfig& config) const {
    Inn<float> inn(config);
    float* params = inn.params().data();
    detail::for_each_layer(inn.layout(), [&](int b, int j, int l, const DenseLayout& d) {
      const std::vector<float> w =
          detail::read_f32(file_, layer_name(b, j, l, "weight"), {d.in, d.out}, path_);
      const std::vector<float> bias =
          detail::read_f32(file_, layer_name(b, j, l, "bias"), {d.out}, path_);
      std::copy(w.begin(), w.end(), params + d.w_offset);
      std::copy(bias.begin(), bias.end(), params + d.b_offset);
    });
    const int n = config.dim;
    std::vector<std::vector<int>> perms;
    for (int k = 0; k + 1 < config.blocks; ++k) {
      const std::string name = perm_name(k);
      const std::vector<std::int64_t> raw = detail::read_i64(file_, name, {n}, path_);
      // Checked here, before narrowing to int, so that 2^32 + 1 cannot pass
      // as 1.
      std::vector<bool> seen(n, false);
      std::vector<int> perm(n);
      for (int i = 0; i < n; ++i) {
        if (raw[i] < 0 || raw[i] >= n || seen[raw[i]]) {
          throw fail("tensor " + quote(name) + " is not a permutation of 0.." +
                     std::to_string(n - 1) + ": entry " + std::to_string(i) + " is " +
                     std::to_string(raw[i]) +
                     (raw[i] >= 0 && raw[i] < n ? " (repeated)" : " (out of range)"));
        }
        seen[raw[i]] = true;
        perm[i] = static_cast<int>(raw[i]);
      }
      perms.push_back(std::move(perm));
    }
    try {
      inn.set_permutations(std::move(perms));
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("inn: ") + e.what());
    }
    return inn;
  }

  JointPrior prior(int n) const {
    Eigen::VectorXd mean = f64("prior.mean", {n});
    Eigen::VectorXd std = f64("prior.std", {n});
    Eigen::VectorXd lower = limits("prior.lower", n);
    Eigen::VectorXd upper = limits("prior.upper", n);
    const auto kind = file_.metadata.find("prior");  // optional: absent = Gaussian
    if (kind != file_.metadata.end() && kind->second != "uniform" && kind->second != "gaussian") {
      throw fail("metadata \"prior\": unknown kind " + quote(kind->second));
    }
    try {
      if (kind != file_.metadata.end() && kind->second == "uniform") {
        return JointPrior::uniform(std::move(lower), std::move(upper));
      }
      return JointPrior(std::move(mean), std::move(std), std::move(lower), std::move(upper));
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("prior: ") + e.what());
    }
  }

  std::unique_ptr<LatentDensity> density(DensityKind kind, int n, int m, int k) const {
    const int d = n - m;
    try {
      switch (kind) {
        case DensityKind::kStandardNormal:
          return std::make_unique<StandardNormal>(d);
        case DensityKind::kGaussian:
          return std::make_unique<Gaussian>(f64("density.mean", {d}),
                                            matrix("density.covariance", d));
        case DensityKind::kConditionalGaussian:
          return std::make_unique<ConditionalGaussian>(m, f64("density.joint_mean", {n}),
                                                       matrix("density.joint_covariance", n));
        case DensityKind::kGaussianMixture:
          return std::make_unique<GaussianMixture>(f64("density.weights", {k}),
                                                   rows("density.means", k, d),
                                                   matrices("density.covariances", k, d));
        case DensityKind::kConditionalGaussianMixture:
          return std::make_unique<ConditionalGaussianMixture>(
              m, f64("density.weights", {k}), rows("density.joint_means", k, n),
              matrices("density.joint_covariances", k, n));
      }
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("density: ") + e.what());
    }
    throw fail("density: unsupported kind");
  }

  // The recipe's "dataset" object, typed; none when the recipe has none
  // (a model trained on data innik did not generate).
  std::optional<DatasetRecipe> dataset_recipe(const std::string& recipe_text) const {
    const json recipe = json::parse(recipe_text);
    if (!recipe.is_object() || !recipe.contains("dataset")) return std::nullopt;
    const json& d = recipe["dataset"];
    auto count = [&](const char* key) -> std::int64_t {
      if (!d.is_object() || !d.contains(key) || !d[key].is_number_integer() ||
          d[key].get<std::int64_t>() < 0) {
        throw fail(std::string("metadata \"recipe\": dataset \"") + key +
                   "\" is not a non-negative integer");
      }
      return d[key].get<std::int64_t>();
    };
    DatasetRecipe r;
    r.samples = count("samples");
    r.validation = count("validation");
    r.test = count("test");
    if (!d.contains("seed") || !d["seed"].is_number_unsigned()) {
      if (!(d.contains("seed") && d["seed"].is_number_integer() &&
            d["seed"].get<std::int64_t>() >= 0)) {
        throw fail("metadata \"recipe\": dataset \"seed\" is not a non-negative integer");
      }
    }
    r.seed = d["seed"].get<std::uint64_t>();
    return r;
  }

  std::string json_text(const char* key) const {
    const std::string& text = meta(key);
    if (!is_valid_model_json(text)) {
      throw fail(std::string("metadata \"") + key + "\" is not valid JSON");
    }
    return text;
  }

 private:
  // A metadata count ("dof", "pose_dim") that must agree with the robot.
  void check_count(const char* key, int expected, const Robot& robot) const {
    std::int64_t value = 0;
    if (!parse_decimal(meta(key), &value)) {
      throw fail(std::string("metadata \"") + key + "\" is not an integer: " + quote(meta(key)));
    }
    if (value != expected) {
      throw fail(std::string("metadata \"") + key + "\" is " + meta(key) + " but robot " +
                 quote(robot.id()) + " has " + key + " " + std::to_string(expected));
    }
  }

  Eigen::VectorXd f64(const std::string& name, const std::vector<std::int64_t>& shape) const {
    const std::vector<double> v = detail::read_f64(file_, name, shape, path_);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }

  Eigen::MatrixXd matrix(const std::string& name, int size) const {
    const std::vector<double> v = detail::read_f64(file_, name, {size, size}, path_);
    return Eigen::Map<const RowMatrixXd>(v.data(), size, size);
  }

  // The k rows of a [k, size] tensor.
  std::vector<Eigen::VectorXd> rows(const std::string& name, int k, int size) const {
    const std::vector<double> v = detail::read_f64(file_, name, {k, size}, path_);
    std::vector<Eigen::VectorXd> out;
    for (int c = 0; c < k; ++c) {
      out.push_back(Eigen::Map<const Eigen::VectorXd>(v.data() + std::size_t(c) * size, size));
    }
    return out;
  }

  // The k size×size matrices of a [k, size, size] tensor (each row-major).
  std::vector<Eigen::MatrixXd> matrices(const std::string& name, int k, int size) const {
    const std::vector<double> v = detail::read_f64(file_, name, {k, size, size}, path_);
    std::vector<Eigen::MatrixXd> out;
    for (int c = 0; c < k; ++c) {
      out.push_back(
          Eigen::Map<const RowMatrixXd>(v.data() + std::size_t(c) * size * size, size, size));
    }
    return out;
  }

  // Joint limits may be infinite (no limit), never NaN.
  Eigen::VectorXd limits(const std::string& name, int n) const {
    const std::vector<double> v = detail::read_f64_limits(file_, name, {n}, path_);
    return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
  }

  const TensorFile& file_;
  const std::string& path_;
};

IkModel decode_checked(std::string_view bytes, const std::string& path,
                       std::shared_ptr<const Robot> given_robot) {
  const TensorFile file = detail::decode_safetensors(bytes, path);
  const Decoder decoder(file, path);
  decoder.check_format();
  std::shared_ptr<const Robot> robot = decoder.robot(std::move(given_robot));
  const int n = robot->dof(), features = robot->pose_feature_dim();
  const bool conditional = decoder.is_conditional(), expost = decoder.has_expost();
  InnConfig config;
  DensityKind kind = DensityKind::kStandardNormal;
  int components = 0;
  std::vector<TensorSpec> specs = detail::prior_tensors(n);
  if (expost) {
    config = decoder.inn_config(*robot);
    kind = decoder.density_kind();
    // Before anything is allocated from the config, so the file's own size
    // bounds what loading it costs.
    components = decoder.mixture_components(kind);
    specs = expected_tensors(config, n, features, kind, components);
  }
  ConditionalInnConfig conditional_config;
  if (conditional) {
    conditional_config = detail::read_conditional_config(file, n, path);
    for (auto& [name, dtype, shape] : detail::conditional_tensors(conditional_config)) {
      specs.push_back({name, dtype, shape});
    }
  }
  decoder.check_tensors(specs);

  ModelProvenance provenance;
  provenance.method = decoder.meta("method");
  provenance.recipe_json = decoder.json_text("recipe");
  provenance.summary_json = decoder.json_text("summary");
  provenance.dataset = decoder.dataset_recipe(provenance.recipe_json);
  std::optional<IkModel> model;
  try {
    if (conditional) {
      model.emplace(std::move(robot), decoder.prior(n),
                    detail::read_conditional(file, conditional_config, path),
                    std::move(provenance));
    } else {
      model.emplace(std::move(robot), decoder.prior(n), decoder.inn(config),
                    decoder.density(kind, config.dim, features, components),
                    std::move(provenance));
    }
  } catch (const std::invalid_argument& e) {
    throw decoder.fail(std::string("inconsistent model: ") + e.what());
  }
  try {
    detail::check_float_range(*model);
  } catch (const std::invalid_argument& e) {
    throw decoder.fail(std::string("values overflow the float network: ") + e.what());
  }
  return std::move(*model);
}

}  // namespace

IkModel decode_model(std::string_view bytes, const std::string& path_for_errors,
                     std::shared_ptr<const Robot> robot) {
  try {
    return decode_checked(bytes, path_for_errors, std::move(robot));
  } catch (const FileError&) {
    throw;
  } catch (const json::exception& e) {
    // Not expected after the checks above; keeps the FileError contract.
    throw FileError(path_for_errors, std::string("malformed metadata: ") + e.what());
  } catch (const std::exception& e) {
    throw FileError(path_for_errors, std::string("cannot decode the model: ") + e.what());
  }
}

IkModel load_model(const std::string& path, std::shared_ptr<const Robot> robot) {
  return decode_model(read_input_file(path, kMaxModelBytes, "a model file"), path,
                      std::move(robot));
}

std::string model_robot_id(const std::string& path) {
  const TensorFile file = detail::load_safetensors(path);
  Decoder(file, path).check_format();
  return file.metadata.at("robot");
}

}  // namespace innik
