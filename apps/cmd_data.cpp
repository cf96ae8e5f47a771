// innik data: generate the paper's dataset for a planar arm, or the same
// for a URDF chain (uniform within its limits by default), and summarise it.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "innik/data/dataset.hpp"
#include "innik/robot/urdf.hpp"
#include "memory.hpp"
#include "robot_option.hpp"

namespace innik::cli {
namespace {

struct DataArgs {
  int dof = 4;
  RobotArgs robot;    // a URDF file and its chain (--robot, --base, --tip, --position-only)
  std::string prior;  // "uniform" or "gaussian"; empty: the robot's default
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

std::vector<std::string> pose_names(const Robot& robot) {
  if (robot.pose_dim() == 2) return {"x", "y"};
  if (robot.pose_dim() == 3) return {"x", "y", "z"};
  return {"x", "y", "z", "qw", "qx", "qy", "qz"};
}

void run_data(const DataArgs& args) {
  if (!args.out.empty()) check_output_path("--out", args.out);
  const std::shared_ptr<const Robot> robot = load_robot_or_paper_arm(args.robot, args.dof);
  const Robot& arm = *robot;
  const int dof = arm.dof();
  check_memory("--samples " + std::to_string(args.samples),
               dataset_bytes(args.samples, dof, arm.pose_dim()));
  const JointPrior prior = robot_prior(args.prior, arm);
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
  const Eigen::VectorXd radius =
      data.train.pose.leftCols(std::min(3, arm.pose_dim())).rowwise().norm();
  const bool uniform = prior.kind() == PriorKind::kUniform;
  auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  nlohmann::json prior_json = {{"mean", 0.0}, {"std", 0.5}};
  if (uniform) {
    prior_json = {
        {"kind", "uniform"}, {"lower", vec(prior.lower())}, {"upper", vec(prior.upper())}};
  } else if (prior.has_limits()) {
    prior_json["lower"] = vec(prior.lower());
    prior_json["upper"] = vec(prior.upper());
  }
  if (args.json) {
    nlohmann::json j = {
        {"robot", arm.id()},
        {"dof", dof},
        {"seed", args.seed},
        {"prior", prior_json},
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
    if (!args.robot.urdf.empty()) j["urdf"] = args.robot.urdf;
    if (!args.out.empty()) j["out"] = args.out;
    print_result_json(j);
    return;
  }
  std::printf("robot        %s (reach %.3g)\n", arm.id().c_str(), arm.reach());
  if (!args.robot.urdf.empty())
    std::printf("urdf         %s (%d joints)\n", args.robot.urdf.c_str(), dof);
  std::printf("prior        theta_j ~ %s, seed %llu\n",
              uniform              ? "U(lower_j, upper_j)"
              : prior.has_limits() ? "N(0, 0.5^2) within the limits"
                                   : "N(0, 0.5^2)",
              static_cast<unsigned long long>(args.seed));
  std::printf("splits       train %lld, validation %lld, test %lld (%.3f s)\n",
              static_cast<long long>(data.train.size()),
              static_cast<long long>(data.validation.size()),
              static_cast<long long>(data.test.size()), seconds);
  std::printf("%-12s %10s %10s %10s %10s\n", "train", "mean", "std", "min", "max");
  for (int j = 0; j < dof; ++j) {
    std::printf("theta_%-6d %10.4f %10.4f %10.4f %10.4f\n", j + 1, joints.mean[j], joints.std[j],
                joints.min[j], joints.max[j]);
  }
  const std::vector<std::string> names = pose_names(arm);
  for (int c = 0; c < arm.pose_dim(); ++c) {
    std::printf("%-12s %10.4f %10.4f %10.4f %10.4f\n", names[c].c_str(), poses.mean[c],
                poses.std[c], poses.min[c], poses.max[c]);
  }
  std::printf("%s mean %.4f, max %.4f\n", arm.pose_dim() == 2 ? "|pose|      " : "|position|  ",
              radius.mean(), radius.maxCoeff());
  if (!args.out.empty()) std::printf("wrote        %s\n", args.out.c_str());
}

}  // namespace

void add_data_command(CLI::App& app) {
  auto args = std::make_shared<DataArgs>();
  CLI::App* cmd = app.add_subcommand(
      "data",
      "Generate the paper's dataset for a planar arm or a URDF chain and print its statistics");
  CLI::Option* dof =
      cmd->add_option("--dof", args->dof, "Joints of the paper's planar arm (4, 5, 6; any >= 2)")
          ->check(CLI::Range(2, 64));
  // A URDF file: data for its serial chain instead of the paper's planar arm.
  add_robot_options(cmd, &args->robot, false);
  cmd->get_option("--robot")->excludes(dof);
  cmd->add_option("--prior", args->prior,
                  "Joint prior: uniform (within the limits; default with --robot) or gaussian "
                  "(the paper's N(0, 0.5^2), truncated to the limits)")
      ->check(CLI::IsMember({"uniform", "gaussian"}));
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
