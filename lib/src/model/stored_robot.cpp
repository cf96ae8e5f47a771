#include "model/stored_robot.hpp"

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "core/json_text.hpp"
#include "innik/core/file_error.hpp"
#include "innik/robot/urdf.hpp"
#include "model/model_format.hpp"

namespace innik::detail {
namespace {

using nlohmann::json;

constexpr const char* kUrdfKey = "urdf";
constexpr const char* kOptionsKey = "urdf_options";

const char* task_name(PoseTask task) { return task == PoseTask::kFull ? "full" : "position"; }

bool is_utf8(const std::string& text) {
  try {
    (void)json(text).dump();  // nlohmann refuses invalid UTF-8 here
    return true;
  } catch (const json::type_error&) {
    return false;
  }
}

// urdf_options, typed; throws std::invalid_argument naming the field.
UrdfOptions options_from_json(const json& j) {
  auto text = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_string()) {
      throw std::invalid_argument(std::string("\"") + key + "\" is not a string");
    }
    return j[key].get<std::string>();
  };
  auto weight = [&](const char* key) {
    const json& w = j["weights"];
    if (!w.contains(key) || !w[key].is_number()) {
      throw std::invalid_argument(std::string("\"weights\" \"") + key + "\" is not a number");
    }
    return w[key].get<double>();
  };
  if (!j.is_object()) throw std::invalid_argument("not a JSON object");
  UrdfOptions o;
  o.base = text("base");
  o.tip = text("tip");
  const std::string task = text("task");
  if (task != task_name(PoseTask::kFull) && task != task_name(PoseTask::kPosition)) {
    throw std::invalid_argument("\"task\" is " + quote(task) +
                                ", expected \"full\" or \"position\"");
  }
  o.task = task == task_name(PoseTask::kFull) ? PoseTask::kFull : PoseTask::kPosition;
  if (!j.contains("weights") || !j["weights"].is_object()) {
    throw std::invalid_argument("\"weights\" is not an object");
  }
  o.weights.position = weight("position");
  o.weights.rotation = weight("rotation");
  return o;
}

}  // namespace

void add_stored_robot(const Robot& robot, std::map<std::string, std::string>* metadata) {
  const auto* chain = dynamic_cast<const SpatialChain*>(&robot);
  const UrdfSource* urdf = chain ? chain->urdf() : nullptr;
  if (!urdf || urdf->xml.size() > kMaxStoredUrdfBytes || !is_utf8(urdf->xml)) return;
  const UrdfOptions& o = urdf->options;
  (*metadata)[kUrdfKey] = urdf->xml;
  (*metadata)[kOptionsKey] =
      json{{"base", o.base},
           {"tip", o.tip},
           {"task", task_name(o.task)},
           {"weights", {{"position", o.weights.position}, {"rotation", o.weights.rotation}}}}
          .dump();
}

std::shared_ptr<const SpatialChain> read_stored_robot(
    const std::map<std::string, std::string>& metadata, const std::string& robot_id,
    const std::string& path) {
  const auto xml = metadata.find(kUrdfKey);
  const auto options = metadata.find(kOptionsKey);
  if (xml == metadata.end() && options == metadata.end()) return nullptr;
  auto fail = [&](const char* key, const std::string& problem) {
    return FileError(path, std::string("metadata \"") + key + "\" " + problem);
  };
  if (xml == metadata.end()) throw fail(kUrdfKey, "is missing (\"urdf_options\" is present)");
  if (options == metadata.end()) throw fail(kOptionsKey, "is missing (\"urdf\" is present)");
  if (xml->second.size() > kMaxStoredUrdfBytes) {
    throw fail(kUrdfKey, "is " + std::to_string(xml->second.size()) + " bytes, more than the " +
                             std::to_string(kMaxStoredUrdfBytes) + " a model file may hold");
  }
  if (!is_valid_model_json(options->second)) throw fail(kOptionsKey, "is not valid JSON");
  UrdfOptions o;
  try {
    o = options_from_json(json::parse(options->second));
  } catch (const std::invalid_argument& e) {
    throw fail(kOptionsKey, std::string("is malformed: ") + e.what());
  }
  std::shared_ptr<const SpatialChain> chain;
  try {
    chain = parse_urdf(xml->second, "the stored URDF", o);
  } catch (const std::invalid_argument& e) {
    throw fail(kUrdfKey, std::string("does not rebuild the robot: ") + e.what());
  }
  if (chain->id() != robot_id) {
    // The id holds the text's hash: a changed byte lands here.
    throw fail(kUrdfKey, "and \"urdf_options\" give the robot " + quote(chain->id()) +
                             ", not the model's " + quote(robot_id) + " (corrupted)");
  }
  return chain;
}

}  // namespace innik::detail
