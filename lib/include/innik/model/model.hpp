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

#include "innik/density/density.hpp"
#include "innik/nn/conditional_inn.hpp"
#include "innik/nn/inn.hpp"
#include "innik/robot/kinematics.hpp"
#include "innik/robot/prior.hpp"

namespace innik {

// Current model file format version; files of a later version are refused.
inline constexpr int kModelFormatVersion = 1;

// The settings that regenerate a model's dataset (data/dataset.hpp): eval,
// compare and the golden test rebuild the test split from them, so they are
// typed and checked on load, not text.
struct DatasetRecipe {
  std::int64_t samples = 0;     // total, all splits
  std::int64_t validation = 0;  // of them, validation
  std::int64_t test = 0;        // of them, test
  std::uint64_t seed = 0;
};

// How a model was made. method and dataset drive code (eval, compare); the
// JSON texts are kept for people (innik never parses them to run a model).
struct ModelProvenance {
  std::string method = "unknown";     // "expost", "expost-literal", "bidirectional", ...
  std::optional<DatasetRecipe> dataset;  // none: trained on data innik did not generate
  std::string recipe_json = "{}";        // TrainOptions and the rest, as written by train
  std::string summary_json = "{}";       // TrainSummary (per-epoch history)
};

// A trained model: robot, network, latent density and provenance. Immutable:
// it is built whole (and checked) or not at all, has no setters and cannot
// be assigned to, so a solver holding one never sees it change. Copies are
// cheap and share the robot and density (both immutable).
class IkModel {
 public:
  // Throws std::invalid_argument naming what is inconsistent: robot or
  // density null, INN, prior and density sizes that do not fit the robot.
  // conditional: set for a conditional model (issue 16, method
  // "conditional"): seeds are θ = g⁻¹(z; c(x)), z ~ N(0, τ²I), and inn and
  // density are then unused placeholders (an identity block and N(0, I))
  // that the file format requires.
  IkModel(std::shared_ptr<const Robot> robot, JointPrior prior, Inn<float> inn,
          std::shared_ptr<const LatentDensity> density, ModelProvenance provenance,
          std::shared_ptr<const ConditionalInn<float>> conditional = nullptr);
  IkModel(const IkModel&) = default;
  IkModel(IkModel&&) = default;
  IkModel& operator=(const IkModel&) = delete;
  IkModel& operator=(IkModel&&) = delete;

  // The same model with another latent density (refit); checked likewise.
  IkModel with_density(std::shared_ptr<const LatentDensity> density,
                       ModelProvenance provenance) const;

  const Robot& robot() const { return *robot_; }
  const std::shared_ptr<const Robot>& shared_robot() const { return robot_; }
  const JointPrior& prior() const { return prior_; }  // where the training θ came from
  const Inn<float>& inn() const { return inn_; }      // weights and permutations
  const LatentDensity& density() const { return *density_; }  // ex-post q(z) (or q(z | x))
  const ModelProvenance& provenance() const { return provenance_; }
  const std::string& method() const { return provenance_.method; }
  // The conditional network, or null for an ex-post / INN 1 model.
  const ConditionalInn<float>* conditional() const { return conditional_.get(); }
  const std::shared_ptr<const ConditionalInn<float>>& shared_conditional() const {
    return conditional_;
  }

  int dof() const { return inn_.dim(); }
  int pose_dim() const { return robot_->pose_dim(); }
  int latent_dim() const { return dof() - pose_dim(); }

 private:
  std::shared_ptr<const Robot> robot_;
  JointPrior prior_;
  Inn<float> inn_;
  std::shared_ptr<const LatentDensity> density_;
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
// robot: the robot to use instead of rebuilding it from the file's id (a
// URDF chain cannot be rebuilt: its id holds the URDF's hash); its id()
// must equal the file's, so a model is refused with another URDF.
IkModel load_model(const std::string& path, std::shared_ptr<const Robot> robot = nullptr);

// The same from bytes in memory (fuzzing, tests); path_for_errors names the
// source in messages.
IkModel decode_model(std::string_view bytes, const std::string& path_for_errors,
                     std::shared_ptr<const Robot> robot = nullptr);
std::string encode_model(const IkModel& model);

}  // namespace innik
