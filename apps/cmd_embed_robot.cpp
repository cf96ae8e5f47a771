// innik embed-robot: rewrite a model file with its robot's URDF text and
// options stored in it, so that it loads without --robot (files written
// before model files carried their robot). Nothing is retrained: the model
// is decoded and encoded again by the library's reader and writer, so the
// weights, prior and provenance are written back as they were read.
#include <cstdio>

#include "commands.hpp"
#include "common.hpp"
#include "innik/robot/urdf.hpp"
#include "robot_option.hpp"

namespace innik::cli {
namespace {

struct EmbedRobotArgs {
  std::string model, out;
  RobotArgs robot;
  bool quiet = false;
};

void run_embed_robot(const EmbedRobotArgs& a) {
  // --out may be --model: the model is read whole and replaced atomically.
  check_output_path("--out", a.out);
  // Refuses another URDF, chain or task, naming --robot.
  const std::shared_ptr<const IkModel> model = load_model_option(a.model, a.robot);
  save_model(a.out, *model);
  // Read back alone: fails, saying so, where the text could not be stored.
  const IkModel written = load_model(a.out);
  if (!a.quiet) {
    const SpatialChain& chain = *spatial_chain_of(written);
    std::fprintf(stderr, "wrote %s: %s with its URDF (%zu bytes)\n", a.out.c_str(),
                 chain.id().c_str(), chain.urdf()->xml.size());
  }
}

}  // namespace

void add_embed_robot_command(CLI::App& app) {
  auto a = std::make_shared<EmbedRobotArgs>();
  CLI::App* cmd = app.add_subcommand(
      "embed-robot",
      "Store a spatial model's URDF in its file (written before files carried it), so that it "
      "loads without --robot; nothing is retrained");
  cmd->add_option("--model", a->model, "Model file to read")->required()->check(CLI::ExistingFile);
  add_robot_options(cmd, &a->robot, true);
  cmd->add_option("--out", a->out, "Model file to write (may equal --model)")->required();
  cmd->add_flag("--quiet", a->quiet, "No summary line");
  cmd->callback([a] { run_embed_robot(*a); });
}

}  // namespace innik::cli
