// The three kinds of `innik plot`: their arguments and what each draws
// (cmd_plot.cpp adds them to the command line).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace innik::cli {

// The arm in each of k solutions for one target: INN seeds beside refined
// (plot_solutions.cpp).
struct SolutionsArgs {
  std::string model, pose, out;
  int k = 10;
  std::uint64_t seed = 0;
};
void run_solutions(const SolutionsArgs& a);

// Loss and validation RMSE per epoch or second, from models' summaries
// (plot_training.cpp).
struct TrainingArgs {
  std::vector<std::string> models, labels;
  std::string x = "epoch", out, title;
  bool log_y = false;
};
void run_training(const TrainingArgs& a);

// Training latents with the ex-post Gaussians and seeds from the marginal
// and the conditional (plot_latents.cpp).
struct LatentsArgs {
  std::string model, pose = "1.5,0.8", out;
  int k = 100, points = 2000;
  std::int64_t fit_samples = 0;
  double near = 0.05;
  std::uint64_t seed = 0;
};
void run_latents(const LatentsArgs& a);

}  // namespace innik::cli
