#include "common.hpp"

#include <unistd.h>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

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

Eigen::VectorXd parse_pose(const std::string& text, int size) {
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
      throw std::invalid_argument("--pose: '" + item + "' is not a number (expected " +
                                  std::to_string(size) + " comma-separated values)");
    }
    if (!std::isfinite(v)) {
      throw std::invalid_argument("--pose: values must be finite, got '" + item + "'");
    }
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != size || text.empty() || text.back() == ',') {
    throw std::invalid_argument("--pose: expected " + std::to_string(size) +
                                " comma-separated values, got '" + text + "'");
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), size);
}

void check_output_path(const std::string& option, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw std::invalid_argument(option + ": '" + path + "' is a directory, expected a file name");
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw std::invalid_argument(option + ": directory '" + parent.string() + "' of '" + path +
                                "' does not exist");
  }
}

DatasetOptions dataset_options_of(const IkModel& model) {
  const std::optional<DatasetRecipe>& d = model.provenance().dataset;
  if (!d) {
    throw std::invalid_argument(
        "model: its recipe has no dataset settings (trained on data innik did not generate)");
  }
  DatasetOptions o;
  o.samples = d->samples;
  o.validation = d->validation;
  o.test = d->test;
  o.seed = d->seed;
  return o;
}

DataSplits dataset_of(const IkModel& model) {
  return generate_dataset(model.robot(), model.prior(), dataset_options_of(model));
}

nlohmann::json to_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace innik::cli
