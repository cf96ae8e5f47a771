#include "train/checkpoint.hpp"

#include <algorithm>
#include <exception>
#include <map>

#include "core/safetensors.hpp"
#include "innik/core/file_error.hpp"
#include "nn/inn_config_json.hpp"
#include "train/epoch_report_json.hpp"

namespace innik::detail {

std::string run_context(const Inn<float>& inn, const Robot& robot, const DataSplits& data) {
  return nlohmann::json{
      {"inn", inn_config_to_json(inn.config())},
      {"robot", robot.id()},
      {"data",
       {{"train", data.train.size()}, {"validation", data.validation.size()}, {"seed", data.seed}}}}
      .dump();
}

std::string phase_names(const std::vector<OptimizerPhase>& phases) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& ph : phases) names.push_back({ph.optimizer->name(), ph.epochs});
  return names.dump();
}

void write_checkpoint(const std::string& path, const Inn<float>& inn,
                      const std::vector<OptimizerPhase>& phases, const Progress& p,
                      const TrainOptions& options, const std::string& context) {
  TensorFile f;
  const std::int64_t n = inn.num_params();
  f.tensors["params"] = make_tensor(inn.params().data(), {n});
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const OptimizerState state = phases[i].optimizer->save_state();
    const std::string prefix = "phase" + std::to_string(i) + ".";
    for (const auto& [name, t] : state.tensors) {
      f.tensors[prefix + name] = make_tensor(t.data(), {std::int64_t{t.size()}});
    }
    f.metadata[prefix + "values"] = nlohmann::json(state.values).dump();
  }
  f.metadata["num_params"] = std::to_string(n);
  f.metadata["context"] = context;
  f.metadata["phases"] = phase_names(phases);
  nlohmann::json hist = nlohmann::json::array();
  for (const auto& r : p.history) hist.push_back(report_json(r));
  f.metadata["format"] = "innik-checkpoint";
  f.metadata["format_version"] = "2";
  f.metadata["epoch"] = std::to_string(p.epoch);
  f.metadata["step"] = std::to_string(p.step);
  f.metadata["samples_seen"] = std::to_string(p.samples_seen);
  f.metadata["seconds"] = nlohmann::json(p.seconds_before).dump();
  f.metadata["history"] = hist.dump();
  f.metadata["options"] = to_json(options);
  save_safetensors(path, f);
}

void read_checkpoint(const std::string& path, Inn<float>& inn,
                     const std::vector<OptimizerPhase>& phases, Progress& p,
                     nlohmann::json& saved_options) {
  const TensorFile f = load_safetensors(path);
  auto meta = [&](const std::string& key) -> const std::string& {
    auto it = f.metadata.find(key);
    if (it == f.metadata.end()) throw FileError(path, "checkpoint lacks " + key);
    return it->second;
  };
  if (meta("format") != "innik-checkpoint") throw FileError(path, "not an innik checkpoint");
  if (meta("format_version") != "2") {
    throw FileError(path, "checkpoint format version " + meta("format_version") +
                              " is not supported (this build reads 2)");
  }
  const std::int64_t n = inn.num_params();
  try {
    const auto params = read_f32(f, "params", {n}, path);
    Progress q;
    q.epoch = std::stoi(meta("epoch"));
    q.step = std::stoll(meta("step"));
    q.samples_seen = std::stoll(meta("samples_seen"));
    q.seconds_before = nlohmann::json::parse(meta("seconds")).get<double>();
    for (const auto& r : nlohmann::json::parse(meta("history"))) {
      q.history.push_back(report_from_json(r));
    }
    if (q.epoch < 0 || q.step < 0 || q.samples_seen < 0 ||
        static_cast<std::size_t>(q.epoch) != q.history.size()) {
      throw FileError(path, "checkpoint counters are inconsistent (epoch " +
                                std::to_string(q.epoch) + ", step " + std::to_string(q.step) +
                                ", " + std::to_string(q.history.size()) + " history entries)");
    }
    saved_options = nlohmann::json::parse(meta("options"));
    saved_options["__context"] = meta("context");
    saved_options["__phases"] = meta("phases");
    if (meta("phases") != phase_names(phases)) return;  // the caller refuses it
    std::vector<OptimizerState> states(phases.size());
    for (std::size_t i = 0; i < phases.size(); ++i) {
      const std::string prefix = "phase" + std::to_string(i) + ".";
      for (const auto& entry : f.tensors) {
        if (entry.first.rfind(prefix, 0) != 0) continue;
        const auto v = read_f64(f, entry.first, {-1}, path);
        states[i].tensors[entry.first.substr(prefix.size())] =
            Eigen::Map<const Vec<double>>(v.data(), static_cast<Eigen::Index>(v.size()));
      }
      states[i].values =
          nlohmann::json::parse(meta(prefix + "values")).get<std::map<std::string, std::string>>();
    }
    // Each optimiser checks its state before taking any of it.
    for (std::size_t i = 0; i < phases.size(); ++i) {
      try {
        phases[i].optimizer->load_state(states[i]);
      } catch (const std::exception& e) {
        throw FileError(path,
                        "checkpoint state of " + phases[i].optimizer->name() + ": " + e.what());
      }
    }
    std::copy(params.begin(), params.end(), inn.params().data());
    p = std::move(q);
  } catch (const FileError&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(path, std::string("bad checkpoint: ") + e.what() +
                              " (does it belong to this network size?)");
  }
}

}  // namespace innik::detail
