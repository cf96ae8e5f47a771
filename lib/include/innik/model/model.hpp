// IkModel: everything needed to solve IK with a trained INN, in one file.
//
// The file uses the safetensors layout (8-byte little-endian header length,
// a JSON header with each tensor's dtype, shape and byte offsets plus
// "__metadata__", then raw little-endian data), so Python users can open it
// with the `safetensors` package. docs/model-format.md lists every field.
#pragma once

#include <memory>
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

struct IkModel {
  std::shared_ptr<const Robot> robot;       // the kinematics the INN learned
  JointPrior prior = JointPrior::paper(2);  // where the training θ came from
  // Weights and permutations (a tiny placeholder until trained or loaded).
  Inn<float> inn{InnConfig{2, 1, 1, 0, 2.0, 0}};
  std::unique_ptr<LatentDensity> density;  // ex-post q(z) (or q(z | x))
  // Set for a conditional model (issue 16, method "conditional"): seeds are
  // θ = g⁻¹(z; c(x)), z ~ N(0, τ²I), and `inn` and `density` are unused
  // placeholders (an identity block and N(0, I)) the file format requires.
  std::shared_ptr<const ConditionalInn<float>> conditional;
  // How the model was made, as JSON text (innik never parses these to run
  // the model; they are kept for people and for `innik eval`/`plot`):
  std::string method = "expost";    // "expost", "expost-literal", "bidirectional", ...
  std::string recipe_json = "{}";   // TrainOptions and dataset settings
  std::string summary_json = "{}";  // TrainSummary (per-epoch history)

  IkModel() = default;
  IkModel(const IkModel& other);
  IkModel& operator=(const IkModel& other);
  IkModel(IkModel&&) = default;
  IkModel& operator=(IkModel&&) = default;

  int dof() const { return inn.dim(); }
  int pose_dim() const { return robot ? robot->pose_dim() : 0; }
  int latent_dim() const { return dof() - pose_dim(); }

  // Throws std::invalid_argument naming what is inconsistent (robot, prior,
  // INN and density sizes).
  void validate() const;
};

// Writes the model atomically (temporary file, then rename). Throws
// FileError naming the path when it cannot be written, std::invalid_argument
// when the model is inconsistent.
void save_model(const std::string& path, const IkModel& model);

// Reads and validates everything: header length within the file, offsets and
// shapes consistent, dtypes known, values finite, metadata complete and of a
// known format version, robot, prior, INN and density consistent. Throws
// FileError naming the file and what is wrong; never crashes on bad input.
IkModel load_model(const std::string& path);

// The same from bytes in memory (fuzzing, tests); path_for_errors names the
// source in messages.
IkModel decode_model(std::string_view bytes, const std::string& path_for_errors);
std::string encode_model(const IkModel& model);

}  // namespace innik
