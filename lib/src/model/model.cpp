// The innik model file: an IkModel as a safetensors file.
//
// File layout (format "innik-model", format_version 1). All tensor data is
// little-endian and row-major; n is the robot's dof, m its pose_dim and
// d = n - m the latent dimension.
//
//   Tensors
//     block{k}.net{j}.layer{l}.weight  F32 [in, out]  subnet j of coupling
//     block{k}.net{j}.layer{l}.bias    F32 [out]      block k, dense layer l:
//                                                     y = x W + b
//       k = 0..blocks-1, j = 1, 2 (CouplingLayout::net1, net2), l =
//       0..hidden_layers; net2 maps u2 (ceil(n/2)) to 2*floor(n/2) values,
//       net1 maps v1 (floor(n/2)) to 2*ceil(n/2) values; hidden layers have
//       `hidden` units.
//     perm{k}        I64 [n]   permutation after block k, k = 0..blocks-2:
//                              out[:, i] = in[:, perm[i]]
//     prior.mean     F64 [n]   joint prior N(mean, std²) (rad)
//     prior.std      F64 [n]
//     prior.lower    F64 [n]   joint limits (rad); -inf / +inf = no limit
//     prior.upper    F64 [n]
//     density "gaussian":             density.mean [d], density.covariance
//                                     [d, d] (F64)
//     density "conditional-gaussian": density.joint_mean [m+d],
//                                     density.joint_covariance [m+d, m+d]
//                                     (F64; pose first, then latent)
//     density "gmm":                  density.weights [K], density.means
//                                     [K, d], density.covariances [K, d, d]
//                                     (F64; K from the weights' shape,
//                                     1 <= K <= kMaxMixtureComponents;
//                                     weights > 0 summing to 1 within 1e-9)
//     density "conditional-gmm":      density.weights [K],
//                                     density.joint_means [K, m+d],
//                                     density.joint_covariances
//                                     [K, m+d, m+d] (F64; pose first)
//     density "standard-normal":      no tensors
//   No other tensors are allowed.
//
//   __metadata__ (every value a string)
//     format          "innik-model"
//     format_version  "1" (decimal; files of a later version are refused)
//     robot           Robot::id(), e.g. "planar[0.5,0.5,0.5,1]"
//     dof, pose_dim   decimal integers, must agree with the robot
//     inn             JSON {"dim", "blocks", "hidden", "hidden_layers",
//                     "clamp", "seed"} (InnConfig)
//     density         "standard-normal", "gaussian", "conditional-gaussian",
//                     "gmm" or "conditional-gmm"
//     method          how the INN was trained, e.g. "expost"
//     recipe          JSON text: training options and dataset settings
//     summary         JSON text: the training summary
//     innik_version   the innik that wrote the file (informational)
//     conditional     optional: a conditional model's network config (JSON),
//                     with its cond.* tensors (model/conditional_model.hpp)
//   All keys but conditional are required; other keys are ignored, so tools
//   may add notes.
//
// Loading treats the file as untrusted: every check happens before anything
// is sized from the file's contents, and every problem is a FileError.

#include "innik/model/model.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/json_text.hpp"
#include "core/safetensors.hpp"
#include "nn/inn_config_json.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/version.hpp"
#include "innik/density/gaussian_mixture.hpp"
#include "model/float_range.hpp"
#include "innik/nn/conditional_sampling.hpp"
#include "model/conditional_model.hpp"

namespace innik {
namespace {

using detail::DType;
using detail::quote;
using detail::shape_text;
using detail::Tensor;
using detail::TensorFile;
using nlohmann::json;

constexpr const char* kFormatName = "innik-model";
// Recipes and summaries nest a few levels; the cap keeps a corrupted
// "[[[[..." string from costing far more than its bytes to parse.
constexpr std::size_t kMaxJsonDepth = 128;

bool is_valid_json(const std::string& text) {
  return detail::json_problem(text, kMaxJsonDepth).empty();
}
// Every key save_model writes; load_model requires them all.
const char* const kRequiredKeys[] = {
    "format",  "format_version", "robot",  "dof",     "pose_dim",     "inn",
    "density", "method",         "recipe", "summary", "innik_version"};

std::string layer_name(int block, int net, int layer, const char* part) {
  return "block" + std::to_string(block) + ".net" + std::to_string(net) + ".layer" +
         std::to_string(layer) + "." + part;
}

std::string perm_name(int k) { return "perm" + std::to_string(k); }

const Mlp& subnet(const CouplingLayout& block, int net) {
  return net == 1 ? block.net1 : block.net2;
}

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

// ----------------------------------------------------------------- decoding

// What a tensor of the model must look like.
struct TensorSpec {
  std::string name;
  DType dtype;
  std::vector<std::int64_t> shape;
};

// The layer shapes of one subnet, as Mlp lays them out. Used only to check
// the file before the INN (whose size the file dictates) is allocated; the
// weights are then copied against the INN's own layout.
void add_subnet_specs(int block, int net, int in, int out, const InnConfig& config,
                      std::vector<TensorSpec>* specs) {
  int prev = in;
  for (int l = 0; l <= config.hidden_layers; ++l) {
    const int next = l == config.hidden_layers ? out : config.hidden;
    specs->push_back({layer_name(block, net, l, "weight"), DType::F32, {prev, next}});
    specs->push_back({layer_name(block, net, l, "bias"), DType::F32, {next}});
    prev = next;
  }
}

// k: the mixture's component count (ignored for the other kinds).
std::vector<TensorSpec> expected_tensors(const InnConfig& config, int n, int m, DensityKind kind,
                                         int k) {
  std::vector<TensorSpec> specs;
  const int d1 = n / 2, d2 = n - d1;
  for (int k = 0; k < config.blocks; ++k) {
    add_subnet_specs(k, 1, d1, 2 * d2, config, &specs);
    add_subnet_specs(k, 2, d2, 2 * d1, config, &specs);
  }
  for (int k = 0; k + 1 < config.blocks; ++k) {
    specs.push_back({perm_name(k), DType::I64, {n}});
  }
  for (const char* name : {"prior.mean", "prior.std", "prior.lower", "prior.upper"}) {
    specs.push_back({name, DType::F64, {n}});
  }
  const int d = n - m;
  switch (kind) {
    case DensityKind::kStandardNormal:
      break;
    case DensityKind::kGaussian:
      specs.push_back({"density.mean", DType::F64, {d}});
      specs.push_back({"density.covariance", DType::F64, {d, d}});
      break;
    case DensityKind::kConditionalGaussian:
      specs.push_back({"density.joint_mean", DType::F64, {n}});
      specs.push_back({"density.joint_covariance", DType::F64, {n, n}});
      break;
    case DensityKind::kGaussianMixture:
      specs.push_back({"density.weights", DType::F64, {k}});
      specs.push_back({"density.means", DType::F64, {k, d}});
      specs.push_back({"density.covariances", DType::F64, {k, d, d}});
      break;
    case DensityKind::kConditionalGaussianMixture:
      specs.push_back({"density.weights", DType::F64, {k}});
      specs.push_back({"density.joint_means", DType::F64, {k, n}});
      specs.push_back({"density.joint_covariances", DType::F64, {k, n, n}});
      break;
  }
  return specs;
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
                 kFormatName + "\")");
    }
    if (format->second != kFormatName) {
      throw fail("not an innik model file: metadata \"format\" is " + quote(format->second) +
                 ", expected \"" + kFormatName + "\"");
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
    for (const char* key : kRequiredKeys) {
      if (metadata.count(key) == 0) {
        throw fail(std::string("metadata \"") + key + "\" is missing");
      }
    }
  }

  // given: the robot the caller loaded (a URDF chain, whose id holds only
  // the file's hash); it must be the one the model names.
  std::shared_ptr<const Robot> robot(std::shared_ptr<const Robot> given) const {
    std::shared_ptr<const Robot> robot = std::move(given);
    if (robot && robot->id() != meta("robot")) {
      throw fail("metadata \"robot\": the model is for " + quote(meta("robot")) +
                 ", not for the given robot " + quote(robot->id()) +
                 " (another URDF file, chain or task)");
    }
    try {
      if (!robot) robot = robot_from_id(meta("robot"));
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("metadata \"robot\": ") + e.what());
    }
    check_count("dof", robot->dof(), *robot);
    check_count("pose_dim", robot->pose_dim(), *robot);
    if (robot->dof() - robot->pose_dim() < 1) {
      throw fail("robot " + quote(robot->id()) + " has pose_dim " +
                 std::to_string(robot->pose_dim()) + " >= dof " + std::to_string(robot->dof()) +
                 ": no latent dimensions");
    }
    return robot;
  }

  InnConfig inn_config(int dof) const {
    const std::string& text = meta("inn");
    if (!is_valid_json(text)) throw fail("metadata \"inn\" is not valid JSON");
    const json j = json::parse(text);
    InnConfig config;
    try {
      config = detail::inn_config_from_json(j);
    } catch (const std::invalid_argument& e) {
      throw fail(std::string("metadata \"inn\": ") + e.what());
    }
    if (config.dim != dof) {
      throw fail("metadata \"inn\": dim " + std::to_string(config.dim) +
                 " does not match the robot's dof " + std::to_string(dof));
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
    for (std::size_t k = 0; k < inn.layout().size(); ++k) {
      for (const int j : {1, 2}) {
        const auto& layers = subnet(inn.layout()[k], j).layers();
        for (std::size_t l = 0; l < layers.size(); ++l) {
          const DenseLayout& d = layers[l];
          const int b = static_cast<int>(k), ll = static_cast<int>(l);
          const std::vector<float> w =
              detail::read_f32(file_, layer_name(b, j, ll, "weight"), {d.in, d.out}, path_);
          const std::vector<float> bias =
              detail::read_f32(file_, layer_name(b, j, ll, "bias"), {d.out}, path_);
          std::copy(w.begin(), w.end(), params + d.w_offset);
          std::copy(bias.begin(), bias.end(), params + d.b_offset);
        }
      }
    }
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
      if (!d.is_object() || !d.contains(key) || !d[key].is_number_integer() || d[key].get<std::int64_t>() < 0) {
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
      if (!(d.contains("seed") && d["seed"].is_number_integer() && d["seed"].get<std::int64_t>() >= 0)) {
        throw fail("metadata \"recipe\": dataset \"seed\" is not a non-negative integer");
      }
    }
    r.seed = d["seed"].get<std::uint64_t>();
    return r;
  }

  std::string json_text(const char* key) const {
    const std::string& text = meta(key);
    if (!is_valid_json(text)) {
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
  const int n = robot->dof(), m = robot->pose_dim();
  const InnConfig config = decoder.inn_config(n);
  const DensityKind kind = decoder.density_kind();
  // Before anything is allocated from the config, so the file's own size
  // bounds what loading it costs.
  const int components = decoder.mixture_components(kind);
  std::vector<TensorSpec> specs = expected_tensors(config, n, m, kind, components);
  const bool conditional = file.metadata.count("conditional") > 0;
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
  std::shared_ptr<const ConditionalInn<float>> conditional_inn;
  if (conditional) conditional_inn = detail::read_conditional(file, conditional_config, path);
  std::optional<IkModel> model;
  try {
    model.emplace(std::move(robot), decoder.prior(n), decoder.inn(config),
                  decoder.density(kind, n, m, components), std::move(provenance),
                  std::move(conditional_inn));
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

// ----------------------------------------------------------------- encoding

void add_matrix(TensorFile* file, const std::string& name, const Eigen::MatrixXd& matrix) {
  const RowMatrixXd row_major = matrix;  // the file is row-major
  file->tensors[name] = detail::make_tensor(row_major.data(), {row_major.rows(), row_major.cols()});
}

void add_vector(TensorFile* file, const std::string& name, const Eigen::VectorXd& vector) {
  file->tensors[name] = detail::make_tensor(vector.data(), {vector.size()});
}

void append_vector(std::vector<double>* out, const Eigen::VectorXd& v) {
  out->insert(out->end(), v.data(), v.data() + v.size());
}

void append_matrix(std::vector<double>* out, const Eigen::MatrixXd& matrix) {
  const RowMatrixXd row_major = matrix;  // the file is row-major
  out->insert(out->end(), row_major.data(), row_major.data() + row_major.size());
}

void add_density(TensorFile* file, const LatentDensity& density) {
  switch (density.kind()) {
    case DensityKind::kStandardNormal:
      return;
    case DensityKind::kGaussian: {
      const auto* gaussian = dynamic_cast<const Gaussian*>(&density);
      if (gaussian == nullptr) break;
      add_vector(file, "density.mean", gaussian->mean());
      add_matrix(file, "density.covariance", gaussian->covariance());
      return;
    }
    case DensityKind::kConditionalGaussian: {
      const auto* conditional = dynamic_cast<const ConditionalGaussian*>(&density);
      if (conditional == nullptr) break;
      add_vector(file, "density.joint_mean", conditional->joint_mean());
      add_matrix(file, "density.joint_covariance", conditional->joint_covariance());
      return;
    }
    case DensityKind::kGaussianMixture: {
      const auto* mixture = dynamic_cast<const GaussianMixture*>(&density);
      if (mixture == nullptr) break;
      const int k = mixture->components(), d = mixture->dim();
      std::vector<double> means, covs;
      for (int c = 0; c < k; ++c) {
        append_vector(&means, mixture->component(c).mean());
        append_matrix(&covs, mixture->component(c).covariance());
      }
      add_vector(file, "density.weights", mixture->weights());
      file->tensors["density.means"] = detail::make_tensor(means.data(), {k, d});
      file->tensors["density.covariances"] = detail::make_tensor(covs.data(), {k, d, d});
      return;
    }
    case DensityKind::kConditionalGaussianMixture: {
      const auto* mixture = dynamic_cast<const ConditionalGaussianMixture*>(&density);
      if (mixture == nullptr) break;
      const int k = mixture->components(), n = mixture->pose_dim() + mixture->dim();
      std::vector<double> means, covs;
      for (int c = 0; c < k; ++c) {
        append_vector(&means, mixture->component(c).joint_mean());
        append_matrix(&covs, mixture->component(c).joint_covariance());
      }
      add_vector(file, "density.weights", mixture->weights());
      file->tensors["density.joint_means"] = detail::make_tensor(means.data(), {k, n});
      file->tensors["density.joint_covariances"] = detail::make_tensor(covs.data(), {k, n, n});
      return;
    }
  }
  throw std::invalid_argument("density: this density type cannot be stored in a model file");
}

// The consistency of a model's parts; throws std::invalid_argument naming
// the part.
void check_model(const Robot* robot, const JointPrior& prior, const Inn<float>& inn,
                 const LatentDensity* density, const ConditionalInn<float>* conditional) {
  if (!robot) throw std::invalid_argument("robot: the model has no robot");
  if (!density) {
    throw std::invalid_argument("density: the model has no latent density");
  }
  const int n = robot->dof(), m = robot->pose_dim();
  const std::string robot_text = " of robot " + robot->id();
  if (inn.dim() != n) {
    throw std::invalid_argument("inn: dim " + std::to_string(inn.dim()) + " does not match dof " +
                                std::to_string(n) + robot_text);
  }
  if (prior.dof() != n) {
    throw std::invalid_argument("prior: " + std::to_string(prior.dof()) + " joints, expected dof " +
                                std::to_string(n) + robot_text);
  }
  if (n - m < 1) {
    throw std::invalid_argument("robot: pose_dim " + std::to_string(m) +
                                " leaves no latent dimension for dof " + std::to_string(n));
  }
  if (density->dim() != n - m) {
    throw std::invalid_argument("density: dim " + std::to_string(density->dim()) +
                                ", expected dof - pose_dim = " + std::to_string(n) + " - " +
                                std::to_string(m) + " = " + std::to_string(n - m));
  }
  if (conditional) {
    const int features = robot->pose_feature_dim() + (conditional->config().softflow ? 1 : 0);
    if (conditional->dof() != n || conditional->cond_dim() != features) {
      throw std::invalid_argument("conditional: dof " + std::to_string(conditional->dof()) +
                                  " and cond_dim " + std::to_string(conditional->cond_dim()) +
                                  ", expected " + std::to_string(n) + " and " +
                                  std::to_string(features) + robot_text);
    }
  }
  if (density->conditional() && density->pose_dim() != m) {
    throw std::invalid_argument("density: conditioned on a pose of dimension " +
                                std::to_string(density->pose_dim()) + ", expected pose_dim " +
                                std::to_string(m) + robot_text);
  }
}

}  // namespace

IkModel::IkModel(std::shared_ptr<const Robot> robot, JointPrior prior, Inn<float> inn,
                 std::shared_ptr<const LatentDensity> density, ModelProvenance provenance,
                 std::shared_ptr<const ConditionalInn<float>> conditional)
    : robot_(std::move(robot)),
      prior_(std::move(prior)),
      inn_(std::move(inn)),
      density_(std::move(density)),
      provenance_(std::move(provenance)),
      conditional_(std::move(conditional)) {
  check_model(robot_.get(), prior_, inn_, density_.get(), conditional_.get());
  if (!is_valid_json(provenance_.recipe_json)) {
    throw std::invalid_argument("provenance: recipe_json is not valid JSON");
  }
  if (!is_valid_json(provenance_.summary_json)) {
    throw std::invalid_argument("provenance: summary_json is not valid JSON");
  }
}

IkModel IkModel::with_density(std::shared_ptr<const LatentDensity> density,
                              ModelProvenance provenance) const {
  return IkModel(robot_, prior_, inn_, std::move(density), std::move(provenance), conditional_);
}


std::string encode_model(const IkModel& model) {
  const Inn<float>& inn = model.inn();
  const Vec<float>& params = inn.params();
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) {
      // The loader refuses non-finite weights, so never write them.
      throw std::invalid_argument("inn: parameter " + std::to_string(i) + " is not finite");
    }
  }
  // The typed dataset recipe is the source of truth for the recipe's
  // "dataset" object (the constructor checked both texts are valid JSON).
  const ModelProvenance& provenance = model.provenance();
  json recipe = json::parse(provenance.recipe_json);
  if (provenance.dataset) {
    if (!recipe.is_object()) recipe = json::object();
    const DatasetRecipe& d = *provenance.dataset;
    recipe["dataset"] = {
        {"samples", d.samples}, {"validation", d.validation}, {"test", d.test}, {"seed", d.seed}};
  }

  TensorFile file;
  for (std::size_t k = 0; k < inn.layout().size(); ++k) {
    for (const int j : {1, 2}) {
      const auto& layers = subnet(inn.layout()[k], j).layers();
      for (std::size_t l = 0; l < layers.size(); ++l) {
        const DenseLayout& d = layers[l];
        const int b = static_cast<int>(k), ll = static_cast<int>(l);
        file.tensors[layer_name(b, j, ll, "weight")] =
            detail::make_tensor(params.data() + d.w_offset, {d.in, d.out});
        file.tensors[layer_name(b, j, ll, "bias")] =
            detail::make_tensor(params.data() + d.b_offset, {d.out});
      }
    }
  }
  const int n = inn.dim();
  for (std::size_t k = 0; k < inn.permutations().size(); ++k) {
    const auto& perm = inn.permutations()[k];
    const std::vector<std::int64_t> values(perm.begin(), perm.end());
    file.tensors[perm_name(static_cast<int>(k))] = detail::make_tensor(values.data(), {n});
  }
  add_vector(&file, "prior.mean", model.prior().mean());
  add_vector(&file, "prior.std", model.prior().std());
  add_vector(&file, "prior.lower", model.prior().lower());
  add_vector(&file, "prior.upper", model.prior().upper());
  add_density(&file, model.density());
  if (model.conditional()) detail::add_conditional(&file, *model.conditional());

  const json inn_json = detail::inn_config_to_json(inn.config());
  auto& meta = file.metadata;
  meta["format"] = kFormatName;
  meta["format_version"] = std::to_string(kModelFormatVersion);
  meta["robot"] = model.robot().id();
  meta["dof"] = std::to_string(model.robot().dof());
  meta["pose_dim"] = std::to_string(model.robot().pose_dim());
  if (model.prior().kind() == PriorKind::kUniform) meta["prior"] = "uniform";
  meta["inn"] = inn_json.dump();
  meta["density"] = density_kind_name(model.density().kind());
  meta["method"] = provenance.method;
  meta["recipe"] = recipe.dump();
  meta["summary"] = provenance.summary_json;
  meta["innik_version"] = version();
  return detail::encode_safetensors(file);
}

void save_model(const std::string& path, const IkModel& model) {
  detail::write_file_atomically(path, encode_model(model));
}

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
  return decode_model(detail::read_whole_file(path), path, std::move(robot));
}

}  // namespace innik
