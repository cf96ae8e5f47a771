// innik data: generate the paper's dataset for a planar arm and summarise it.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "innik/data/dataset.hpp"
#include "memory.hpp"

namespace innik::cli {
namespace {

struct DataArgs {
  int dof = 4;
  std::int64_t samples = std::int64_t{1} << 20;
  std::uint64_t seed = 0;
  int threads = 0;
  std::string out;
  bool json = false;
};

nlohmann::json stats_json(const ColumnStats& s) {
  auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  return {{"mean", vec(s.mean)}, {"std", vec(s.std)}, {"min", vec(s.min)}, {"max", vec(s.max)}};
}

void run_data(const DataArgs& args) {
  if (!args.out.empty()) check_output_path("--out", args.out);
  const PlanarChain arm = paper_arm(args.dof);
  check_memory("--samples " + std::to_string(args.samples),
               dataset_bytes(args.samples, args.dof, arm.pose_dim()));
  const JointPrior prior = JointPrior::paper(args.dof);
  DatasetOptions options;
  options.samples = args.samples;
  options.seed = args.seed;
  options.threads = args.threads;
  const auto start = std::chrono::steady_clock::now();
  const DataSplits data = generate_dataset(arm, prior, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!args.out.empty()) save_dataset(args.out, data);

  const ColumnStats joints = column_stats(data.train.theta);
  const ColumnStats poses = column_stats(data.train.pose);
  const Eigen::VectorXd radius = data.train.pose.rowwise().norm();
  if (args.json) {
    nlohmann::json j = {
        {"robot", arm.id()},
        {"dof", args.dof},
        {"seed", args.seed},
        {"prior", {{"mean", 0.0}, {"std", 0.5}}},
        {"train", data.train.size()},
        {"validation", data.validation.size()},
        {"test", data.test.size()},
        {"seconds", seconds},
        {"joints", stats_json(joints)},
        {"pose", stats_json(poses)},
        {"reach", arm.reach()},
        {"mean_radius", radius.mean()},
        {"max_radius", radius.maxCoeff()},
    };
    if (!args.out.empty()) j["out"] = args.out;
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("robot        %s (reach %.3g)\n", arm.id().c_str(), arm.reach());
  std::printf("prior        theta_j ~ N(0, 0.5^2), seed %llu\n",
              static_cast<unsigned long long>(args.seed));
  std::printf("splits       train %lld, validation %lld, test %lld (%.3f s)\n",
              static_cast<long long>(data.train.size()),
              static_cast<long long>(data.validation.size()),
              static_cast<long long>(data.test.size()), seconds);
  std::printf("%-12s %10s %10s %10s %10s\n", "train", "mean", "std", "min", "max");
  for (int j = 0; j < args.dof; ++j) {
    std::printf("theta_%-6d %10.4f %10.4f %10.4f %10.4f\n", j + 1, joints.mean[j], joints.std[j],
                joints.min[j], joints.max[j]);
  }
  const char* names[] = {"x", "y"};
  for (int c = 0; c < 2; ++c) {
    std::printf("%-12s %10.4f %10.4f %10.4f %10.4f\n", names[c], poses.mean[c], poses.std[c],
                poses.min[c], poses.max[c]);
  }
  std::printf("|pose|       mean %.4f, max %.4f\n", radius.mean(), radius.maxCoeff());
  if (!args.out.empty()) std::printf("wrote        %s\n", args.out.c_str());
}

}  // namespace

void add_data_command(CLI::App& app) {
  auto args = std::make_shared<DataArgs>();
  CLI::App* cmd = app.add_subcommand(
      "data", "Generate the paper's dataset for a planar arm and print its statistics");
  cmd->add_option("--dof", args->dof, "Joints of the paper's planar arm (4, 5, 6; any >= 2)")
      ->check(CLI::Range(2, 64));
  cmd->add_option("--samples", args->samples,
                  "Total samples (10^4 validation and 10^4 test are set aside)")
      ->check(CLI::Range(std::int64_t{20003}, std::int64_t{1} << 31));
  cmd->add_option("--seed", args->seed, "Random seed")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", args->threads,
                  "Threads (0 = all cores; results do not depend on it)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", args->out, "Write the dataset cache file here");
  cmd->add_flag("--json", args->json, "Print the statistics as JSON");
  cmd->callback([args] { run_data(*args); });
}

}  // namespace innik::cli
