// innik reproduce: the paper's Table 1 (unrefined RMSE of INN 1 and INN 2 on
// the planar 4-, 5- and 6-DOF arms), ours beside the paper's.
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "innik/eval/metrics.hpp"
#include "train_command.hpp"

namespace innik::cli {
namespace {

struct ReproduceArgs {
  std::string models = "models";
  bool quick = false, json = false, retrain = false;
};

// The paper's Table 1.
double paper_rmse(int dof, bool inn1) {
  if (inn1) return dof == 4 ? 0.14 : dof == 5 ? 0.13 : 0.16;
  return dof == 4 ? 0.08 : dof == 5 ? 0.09 : 0.08;
}

struct Cell {
  std::string method, path;
  int dof = 0;
  bool trained_now = false;
  EvalReport eval;
  nlohmann::json budget;
};

TrainArgs recipe(const std::string& method, int dof, bool quick, const std::string& out) {
  // Full: the settings of scripts/train-models. Quick: small nets, 2^16
  // samples, a few seconds per model.
  TrainArgs t;
  t.dof = dof;
  t.method = method;
  t.hidden = quick ? 32 : 128;
  t.blocks = quick ? 4 : 6;
  t.samples = quick ? std::int64_t{1} << 16 : std::int64_t{1} << 20;
  t.epochs = quick ? 6 : method == "bidirectional" ? 4 : 5;
  t.batch = 500;
  t.seed = 0;
  t.threads = 1;
  t.quiet = true;
  t.out = out;
  return t;
}

void print_json(const ReproduceArgs& a, const std::vector<Cell>& cells, double seconds) {
  nlohmann::json rows = nlohmann::json::array();
  for (const Cell& c : cells) {
    rows.push_back({{"dof", c.dof},
                    {"method", c.method},
                    {"model", c.path},
                    {"density", c.eval.density},
                    {"paper_rmse", paper_rmse(c.dof, c.method == "bidirectional")},
                    {"rmse", c.eval.own_density.rmse},
                    {"rmse_coordinate", c.eval.own_density.rmse_coordinate},
                    {"median", c.eval.own_density.median},
                    {"p95", c.eval.own_density.p95},
                    {"test_poses", c.eval.test_poses},
                    {"samples_per_pose", c.eval.samples_per_pose},
                    {"trained_now", c.trained_now},
                    {"budget", c.budget}});
  }
  std::cout << nlohmann::json{{"quick", a.quick},
                              {"rmse_definition",
                               "rmse: Euclidean sqrt(mean ||fk(theta_hat) - x||^2); "
                               "rmse_coordinate: rmse / sqrt(2)"},
                              {"rows", rows},
                              {"seconds", seconds}}
                   .dump(2)
            << "\n";
}

// Table 1 beside the paper's figures, then each model's training budget.
void print_table(const ReproduceArgs& a, const std::vector<Cell>& cells, double seconds) {
  auto cell = [&cells](const std::string& method, int dof) -> const Cell& {
    for (const Cell& c : cells) {
      if (c.method == method && c.dof == dof) return c;
    }
    throw std::logic_error("missing cell");
  };
  std::printf(
      "Table 1 of the paper, reproduced%s: unrefined IK RMSE, %lld test poses x %d "
      "latent samples\n",
      a.quick ? " (--quick: small nets, 2^16 samples; not comparable)" : "",
      static_cast<long long>(cells[0].eval.test_poses), cells[0].eval.samples_per_pose);
  std::printf(
      "RMSE: Euclidean sqrt(mean |fk - x|^2) / per coordinate (Euclidean / sqrt 2). "
      "INN 1 samples z ~ N(0, I), INN 2 z ~ ex-post Gaussian.\n\n");
  std::printf("%-4s | %-6s %-17s | %-6s %-17s %-17s\n", "DOF", "paper", "INN 1 (ours)", "paper",
              "INN 2 literal", "INN 2 (expost)");
  for (int dof : {4, 5, 6}) {
    auto fmt = [](const Cell& c) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3f / %.3f", c.eval.own_density.rmse,
                    c.eval.own_density.rmse_coordinate);
      return std::string(buf);
    };
    std::printf("%-4d | %-6.2f %-17s | %-6.2f %-17s %-17s\n", dof, paper_rmse(dof, true),
                fmt(cell("bidirectional", dof)).c_str(), paper_rmse(dof, false),
                fmt(cell("expost-literal", dof)).c_str(), fmt(cell("expost", dof)).c_str());
  }
  std::printf("\ntraining budget (per model):\n");
  for (const Cell& c : cells) {
    std::printf("  %-45s %s, %d wide x %d blocks, %.2fM samples, %.0f s%s\n", c.path.c_str(),
                c.method.c_str(), c.budget["hidden"].get<int>(), c.budget["blocks"].get<int>(),
                c.budget["samples_seen"].get<double>() / 1e6,
                c.budget["train_seconds"].get<double>(), c.trained_now ? " (trained now)" : "");
  }
  std::printf("wall time %.0f s\n", seconds);
}

void run_reproduce(const ReproduceArgs& a) {
  namespace fs = std::filesystem;
  std::string dir = a.models;
  // --quick's private directory goes when the command ends, however it ends
  // (a second Ctrl-C exits at once and leaves it: that one is immediate).
  struct RemoveOnExit {
    std::string path;
    ~RemoveOnExit() {
      std::error_code ignored;
      if (!path.empty()) fs::remove_all(path, ignored);
    }
  } temporary;
  if (a.quick) {
    // A fresh private directory: concurrent --quick runs never share models.
    std::string tmpl = (fs::temp_directory_path() / "innik-reproduce-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) {
      throw std::runtime_error("cannot create a temporary directory in " +
                               fs::temp_directory_path().string());
    }
    dir = tmpl;
    temporary.path = tmpl;
  } else if (!fs::is_directory(dir)) {
    // A typo must not start nine trainings (hours) in a new directory.
    throw std::invalid_argument("--models: '" + dir + "' is not a directory" +
                                (fs::exists(dir) ? "" : " (create it to train the models there)"));
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Cell> cells;
  for (const char* method : {"bidirectional", "expost-literal", "expost"}) {
    for (int dof : {4, 5, 6}) {
      Cell c;
      c.method = method;
      c.dof = dof;
      c.path = dir + "/planar" + std::to_string(dof) + "-" + method + ".innik";
      if (a.quick || a.retrain || !fs::exists(c.path)) {
        std::fprintf(stderr, "innik reproduce: training %s\n", c.path.c_str());
        TrainArgs t = recipe(method, dof, a.quick, c.path);
        // An interrupted reproduce continues where its checkpoint left off.
        if (!a.quick && fs::exists(c.path + ".ckpt")) t.resume = c.path + ".ckpt";
        t.continue_hint = "run the same innik reproduce again to continue";
        run_train(t);
        c.trained_now = true;
      }
      const IkModel model = load_model(c.path);
      const DataSplits data = dataset_of(model);
      EvalOptions o;  // the paper's protocol: every test pose, 10 samples
      c.eval = evaluate_model(model, data.test, o);
      const auto summary = nlohmann::json::parse(model.provenance().summary_json);
      c.budget = {{"hidden", model.inn().config().hidden},
                  {"blocks", model.inn().config().blocks},
                  {"parameters", model.inn().num_params()},
                  {"samples_seen", summary.value("samples_seen", -1)},
                  {"train_seconds", summary.value("seconds", -1.0)}};
      cells.push_back(std::move(c));
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    print_json(a, cells, seconds);
  } else {
    print_table(a, cells, seconds);
  }
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  auto a = std::make_shared<ReproduceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "Reproduce the paper's Table 1 from the committed models (or train them)");
  auto* models =
      cmd->add_option("--models", a->models,
                      "Directory of planar{4,5,6}-{bidirectional,expost-literal,expost}.innik; "
                      "missing models are trained there (long)");
  // --quick trains into a private temporary directory: --models would be ignored.
  cmd->add_flag("--quick", a->quick,
                "Train small models from scratch in a temporary directory (a few minutes)")
      ->excludes(models);
  cmd->add_flag("--retrain", a->retrain, "Train every model again, even when present");
  cmd->add_flag("--json", a->json, "Print JSON");
  cmd->callback([a] { run_reproduce(*a); });
}

}  // namespace innik::cli
