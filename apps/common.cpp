#include "common.hpp"

#include <CLI/CLI.hpp>

#include <sys/stat.h>
#include <unistd.h>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "innik/core/file_error.hpp"
#include "innik/core/write_file.hpp"
#include "memory.hpp"

namespace innik::cli {
namespace {

void on_signal(int) {
  if (interrupted().exchange(true)) std::_Exit(130);  // second Ctrl-C: now
  const char msg[] =
      "\ninnik: interrupted; finishing the current step and checkpointing "
      "(press Ctrl-C again to quit at once)\n";
  (void)!::write(2, msg, sizeof(msg) - 1);
}

}  // namespace

std::atomic<bool>& interrupted() {
  static std::atomic<bool> flag{false};
  return flag;
}

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void restore_interrupt_handlers() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

Eigen::VectorXd parse_values(const std::string& text, int size, const std::string& option) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (item.empty() || used != item.size()) {
      throw std::invalid_argument(option + ": '" + item + "' is not a number (expected " +
                                  std::to_string(size) + " comma-separated values)");
    }
    if (!std::isfinite(v)) {
      throw std::invalid_argument(option + ": values must be finite, got '" + item + "'");
    }
    if (std::abs(v) > std::numeric_limits<float>::max()) {
      // The network runs in float: such a pose would become inf there.
      throw std::invalid_argument(option + ": '" + item + "' is beyond the float range (3.4e38)");
    }
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != size || text.empty() || text.back() == ',') {
    throw std::invalid_argument(option + ": expected " + std::to_string(size) +
                                " comma-separated values, got '" + text + "'");
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), size);
}

Eigen::VectorXd parse_pose(const std::string& text, int size) {
  return parse_values(text, size, "--pose");
}

namespace {

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) {
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  }
  // Not both there yet: the same name after normalising.
  std::error_code ec1, ec2;
  const auto ca = std::filesystem::weakly_canonical(a, ec1);
  const auto cb = std::filesystem::weakly_canonical(b, ec2);
  return !ec1 && !ec2 && ca == cb;
}

std::vector<NamedPath>& recorded_inputs() {
  static std::vector<NamedPath> inputs;
  return inputs;
}

// Options whose files a command reads (--data-cache is read when it exists).
constexpr const char* kInputOptions[] = {"--robot", "--model", "--resume", "--data-cache"};

void record_inputs_of(const CLI::App& app) {
  for (const char* name : kInputOptions) {
    const CLI::Option* option = app.get_option_no_throw(name);
    if (!option) continue;
    for (const std::string& value : option->results()) recorded_inputs().emplace_back(name, value);
  }
  for (const CLI::App* sub : app.get_subcommands()) record_inputs_of(*sub);
}

}  // namespace

void record_command_inputs(const CLI::App& app) {
  recorded_inputs().clear();
  record_inputs_of(app);
}

void check_output_path(const std::string& option, const std::string& path,
                       const std::vector<NamedPath>& given_inputs) {
  try {
    check_writable_file(path);
  } catch (const FileError& e) {
    throw std::invalid_argument(option + ": " + e.what());
  }
  std::vector<NamedPath> inputs = given_inputs;
  for (const NamedPath& input : recorded_inputs()) {
    // --data-cache is an input and an output of itself, and a resumed run
    // goes on writing the checkpoint it resumed from (read whole first).
    const bool continues = option == "--checkpoint" && input.first == "--resume";
    if (input.first != option && !continues) inputs.push_back(input);
  }
  for (const auto& [input_option, input] : inputs) {
    if (!input.empty() && same_file(path, input)) {
      throw std::invalid_argument(option + ": '" + path + "' is also " + input_option +
                                  "; a command never writes over its own input");
    }
  }
}

DatasetOptions dataset_options_of(const IkModel& model) {
  const std::optional<DatasetRecipe>& d = model.provenance().dataset;
  if (!d) {
    throw std::invalid_argument(
        "model: its recipe has no dataset settings (trained on data innik did not generate)");
  }
  const DatasetOptions o = d->options();
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument("model: its recipe's dataset: " + why);
  check_memory("model: its recipe's dataset of " + std::to_string(o.samples) + " samples",
               dataset_bytes(o.samples, model.dof(), model.pose_dim()));
  return o;
}

DataSplits dataset_of(const IkModel& model) {
  return generate_dataset(model.robot(), model.prior(), dataset_options_of(model));
}

void require_expost(const IkModel& model, const std::string& option, const std::string& needs) {
  if (!model.conditional()) return;
  throw std::invalid_argument(option + ": a conditional model (method " + model.method() +
                              ") has no ex-post latents; " + needs);
}

namespace {

// The JSON pointer of the first non-finite number in j, or none.
template <typename Json>
std::optional<std::string> non_finite_member(const Json& j, const std::string& at) {
  if (j.is_number_float() && !std::isfinite(j.template get<double>())) return at.empty() ? "/" : at;
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (auto found = non_finite_member(value, at + "/" + key)) return found;
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (auto found = non_finite_member(j[i], at + "/" + std::to_string(i))) return found;
    }
  }
  return std::nullopt;
}

template <typename Json>
void print_checked(const Json& j) {
  if (const auto member = non_finite_member(j, "")) {
    throw std::runtime_error("result " + *member +
                             " is not finite (inf or NaN); nothing printed rather than null");
  }
  std::cout << j.dump(2, ' ', false, Json::error_handler_t::replace) << "\n";
}

}  // namespace

void print_result_json(const nlohmann::json& j) { print_checked(j); }
void print_result_json(const nlohmann::ordered_json& j) { print_checked(j); }

nlohmann::json to_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace innik::cli
