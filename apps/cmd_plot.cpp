// innik plot: SVG pictures of a model's solutions, training curves and
// latent space (svg.hpp draws them; every file is written atomically).
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "plot_common.hpp"
#include "plot_kinds.hpp"
#include "plot_spatial.hpp"
#include "robot_option.hpp"
#include "solve_robot.hpp"

namespace innik::cli {

void add_plot_command(CLI::App& app) {
  CLI::App* plot = app.add_subcommand("plot", "SVG pictures: solutions, training curves, latents");
  auto s = std::make_shared<SolutionsArgs>();
  auto r = std::make_shared<SolveRobotArgs>();
  CLI::App* sol = plot->add_subcommand(
      "solutions", "The arm in each of k solutions for one target: INN seeds beside refined");
  sol->add_option("--model", s->model, "Model file");
  // A URDF arm's model-free solutions in two views (plot_spatial.cpp).
  add_robot_options(sol, &r->robot, false);
  sol->add_option("--solver", r->solver, "With --robot: the model-free solver");
  sol->add_option("--pose", s->pose, "Target pose x,y (planar) or x,y,z,qw,qx,qy,qz")->required();
  sol->add_option("-k", s->k, "Number of solutions (default 10)");
  sol->add_option("--seed", s->seed, "Seed of the latent draws");
  sol->add_option("--out", s->out, "SVG file to write")->required();
  sol->callback([s, r] {
    if (r->robot.urdf.empty() == s->model.empty()) {
      throw std::invalid_argument("plot solutions: give exactly one of --model and --robot");
    }
    if (s->model.size()) return run_solutions(*s);
    check_out(s->out, {});
    r->pose = s->pose;
    r->k = s->k;
    r->seed = s->seed;
    r->time_cap_ms = 50;
    write_svg(s->out, spatial_solutions_svg(*r));
  });

  auto t = std::make_shared<TrainingArgs>();
  CLI::App* tr = plot->add_subcommand(
      "training", "Loss and validation RMSE per epoch (or wall time) from models' summaries");
  tr->add_option("--model", t->models, "Model file; repeat to overlay several")->required();
  tr->add_option("--label", t->labels, "Legend label per --model (default: file names)");
  tr->add_option("--x", t->x, "Horizontal axis: epoch or seconds")
      ->check(CLI::IsMember({"epoch", "seconds"}));
  tr->add_flag("--log-y", t->log_y, "Logarithmic vertical axes");
  tr->add_option("--title", t->title, "Title of the picture");
  tr->add_option("--out", t->out, "SVG file to write")->required();
  tr->callback([t] { run_training(*t); });

  auto l = std::make_shared<LatentsArgs>();
  CLI::App* lat = plot->add_subcommand(
      "latents", "Training latents with the ex-post Gaussians; seeds from marginal vs conditional");
  lat->add_option("--model", l->model, "Model file")->required();
  lat->add_option("--pose", l->pose, "Target pose x,y of the seeds (default 1.5,0.8)");
  lat->add_option("-k", l->k, "Seeds per density (default 100)");
  lat->add_option("--points", l->points, "Training latents drawn (default 2000)");
  lat->add_option("--fit-samples", l->fit_samples,
                  "Fit the Gaussians to the first N training samples (0: all, as training did)");
  lat->add_option("--near", l->near, "Radius around the target for the 'near' latents");
  lat->add_option("--seed", l->seed, "Seed of the latent draws");
  lat->add_option("--out", l->out, "SVG file to write")->required();
  lat->callback([l] { run_latents(*l); });

  // An unknown kind is kept as an extra argument, so the error can name it
  // (set after the kinds were added: subcommands inherit allow_extras).
  plot->require_subcommand(0, 1);
  plot->allow_extras();
  plot->callback([plot] {
    if (!plot->get_subcommands().empty()) return;
    const std::vector<std::string> rest = plot->remaining();
    const std::string what = rest.empty() ? "no kind given" : "unknown kind '" + rest[0] + "'";
    throw std::invalid_argument("plot: " + what + " (expected solutions, training or latents)");
  });
}

}  // namespace innik::cli
