// IkModel: everything needed to solve IK with a trained INN, in one file.
//
// The file uses the safetensors layout (8-byte little-endian header length,
// a JSON header with each tensor's dtype, shape and byte offsets plus
// "__metadata__", then raw little-endian data), so Python users can open it
// with the `safetensors` package. docs/model-format.md lists every field.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "innik/data/dataset.hpp"
#include "innik/density/density.hpp"
#include "innik/nn/conditional_inn.hpp"
#include "innik/nn/inn.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {

// Current model file format version; files of a later version are refused.
// Version 2 files are conditional models without the ex-post network
// (written as 2 so that older readers refuse them as newer); ex-post models
// are still written as version 1.
inline constexpr int kModelFormatVersion = 2;

// The settings that regenerate a model's dataset (data/dataset.hpp): eval,
// compare and the golden test rebuild the test split from them, so they are
// typed and checked on load, not text.
struct DatasetRecipe {
  std::int64_t samples = 0;     // total, all splits
  std::int64_t validation = 0;  // of them, validation
  std::int64_t test = 0;        // of them, test
  std::uint64_t seed = 0;

  // The generation options that remake the model's splits (generate_dataset);
  // not validated here.
  DatasetOptions options() const {
    DatasetOptions o;
    o.samples = samples;
    o.validation = validation;
    o.test = test;
    o.seed = seed;
    return o;
  }
};

// How a model was made. method and dataset drive code (eval, compare); the
// JSON texts are kept for people (innik never parses them to run a model).
struct ModelProvenance {
  std::string method = "unknown";        // "expost", "expost-literal", "bidirectional", ...
  std::optional<DatasetRecipe> dataset;  // none: trained on data innik did not generate
  std::string recipe_json = "{}";        // TrainOptions and the rest, as written by train
  std::string summary_json = "{}";       // TrainSummary (per-epoch history)
};

// A trained model: robot, joint prior, provenance and one of two seeders.
// An ex-post model (the paper's INN 1 and INN 2) holds the INN θ -> [x, z]
// and its latent density q(z) (or q(z | x)); a conditional model (issue 16,
// docs/conditional.md) holds the network z = g(θ; c(x)) alone. Immutable: it
// is built whole (and checked) or not at all, has no setters and cannot be
// assigned to, so a solver holding one never sees it change. Copies are
// cheap and share the robot, density and conditional network (immutable).
class IkModel {
 public:
  // An ex-post model. Throws std::invalid_argument naming what is
  // inconsistent: robot or density null, INN, prior and density sizes that
  // do not fit the robot, or no latent dimension (pose features >= the
  // INN's width, which is dof or more: robot/feature_view.hpp).
  IkModel(std::shared_ptr<const Robot> robot, JointPrior prior, Inn<float> inn,
          std::shared_ptr<const LatentDensity> density, ModelProvenance provenance);
  // A conditional model: seeds are θ = g⁻¹(z; c(x)), z ~ N(0, τ²I). Any
  // pose size works (Panda's full pose has 7 numbers for 7 joints). Throws
  // std::invalid_argument when the network is null or does not fit the
  // robot (joints, condition size) or the prior.
  IkModel(std::shared_ptr<const Robot> robot, JointPrior prior,
          std::shared_ptr<const ConditionalInn<float>> conditional, ModelProvenance provenance);
  IkModel(const IkModel&) = default;
  IkModel(IkModel&&) = default;
  IkModel& operator=(const IkModel&) = delete;
  IkModel& operator=(IkModel&&) = delete;

  // The same ex-post model with another latent density (refit); checked
  // likewise. Throws std::invalid_argument for a conditional model.
  IkModel with_density(std::shared_ptr<const LatentDensity> density,
                       ModelProvenance provenance) const;

  const Robot& robot() const { return *robot_; }
  const std::shared_ptr<const Robot>& shared_robot() const { return robot_; }
  const JointPrior& prior() const { return prior_; }  // where the training θ came from
  // The ex-post INN (weights and permutations) and its density q(z) (or
  // q(z | x)); both throw std::logic_error for a conditional model, which
  // has neither (check conditional() first).
  const Inn<float>& inn() const;
  const LatentDensity& density() const;
  const ModelProvenance& provenance() const { return provenance_; }
  const std::string& method() const { return provenance_.method; }
  // The conditional network, or null for an ex-post model.
  const ConditionalInn<float>* conditional() const { return conditional_.get(); }
  const std::shared_ptr<const ConditionalInn<float>>& shared_conditional() const {
    return conditional_;
  }

  int dof() const { return robot_->dof(); }
  int pose_dim() const { return robot_->pose_dim(); }
  // The ex-post latent size (width - pose features; dof - pose_dim on a
  // planar arm), or the conditional network's width (joints plus padding).
  int latent_dim() const;
  // The network's width: dof, or more where θ is padded (a spatial arm's
  // full pose; robot/feature_view.hpp).
  int network_width() const;

 private:
  std::shared_ptr<const Robot> robot_;
  JointPrior prior_;
  std::optional<Inn<float>> inn_;                 // none in a conditional model
  std::shared_ptr<const LatentDensity> density_;  // null in a conditional model
  ModelProvenance provenance_;
  std::shared_ptr<const ConditionalInn<float>> conditional_;
};

// Writes the model atomically (temporary file, then rename). Throws
// FileError naming the path when it cannot be written, std::invalid_argument
// when the model is inconsistent.
void save_model(const std::string& path, const IkModel& model);

// Reads and validates everything: header length within the file, offsets and
// shapes consistent, dtypes known, values finite, metadata complete and of a
// known format version, robot, prior, INN and density consistent. Throws
// FileError naming the file and what is wrong; never crashes on bad input.
// The robot is rebuilt from the file: a planar arm from its id, a URDF
// chain from the URDF text and options the file stores (save_model writes
// them for a chain parsed from a URDF). robot: the robot to use instead; its
// id() must equal the file's, so a model is refused with another URDF.
// Files written before the text was stored load only with their robot.
IkModel load_model(const std::string& path, std::shared_ptr<const Robot> robot = nullptr);

// The id of the robot a model file is for (Robot::id()), after the checks
// of its format; FileError naming the file otherwise. Lets a caller check a
// robot of its own before loading (the CLI's --robot).
std::string model_robot_id(const std::string& path);

// The same from bytes in memory (fuzzing, tests); path_for_errors names the
// source in messages.
IkModel decode_model(std::string_view bytes, const std::string& path_for_errors,
                     std::shared_ptr<const Robot> robot = nullptr);
std::string encode_model(const IkModel& model);

}  // namespace innik
