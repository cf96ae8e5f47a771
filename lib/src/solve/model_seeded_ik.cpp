#include "innik/solve/model_seeded_ik.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "innik/solve/solver.hpp"

namespace innik {
namespace {

// The seeding solver's options: unrefined seeds (the restart loop refines).
SolveOptions seed_options(const ModelSeedOptions& o) {
  SolveOptions s;
  s.refine_seeds = false;
  s.temperature = o.temperature;
  s.seed = o.seed;
  return s;
}

}  // namespace

bool ModelSeedOptions::is_valid(std::string* why) const {
  std::string problem;
  if (starts_per_k < 1) {
    problem = "starts_per_k: must be >= 1, got " + std::to_string(starts_per_k);
  } else {
    // The temperature is the seeding solver's: SolveOptions checks it.
    return seed_options(*this).is_valid(why);
  }
  if (why) *why = problem;
  return false;
}

namespace {

class ModelSeededIk final : public LocalIk {
 public:
  ModelSeededIk(std::shared_ptr<const IkModel> model, std::unique_ptr<LocalIk> local,
                const ModelSeedOptions& options)
      : local_(std::move(local)),
        starts_per_k_(options.starts_per_k),
        seeds_(std::move(model), seed_options(options)) {}

  std::string name() const override { return "model:" + seeds_.model().method(); }
  const Robot& robot() const override { return local_->robot(); }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    return local_->run(target, start, theta);
  }
  std::vector<Eigen::VectorXd> preferred_starts(const double* target, int k) const override {
    const Eigen::VectorXd pose = Eigen::Map<const Eigen::VectorXd>(target, robot().pose_dim());
    const Solutions s = seeds_.solve(pose, starts_per_k_ * std::max(1, k));
    std::vector<Eigen::VectorXd> starts;
    starts.reserve(s.solutions.size());
    for (const Solution& seed : s.solutions) starts.push_back(seed.seed);
    return starts;
  }

 private:
  std::unique_ptr<LocalIk> local_;
  int starts_per_k_;
  IkSolver seeds_;
};

}  // namespace

std::unique_ptr<LocalIk> make_model_seeded_ik(std::shared_ptr<const IkModel> model,
                                              double tolerance, const ModelSeedOptions& options,
                                              int max_iterations) {
  if (!model) throw std::invalid_argument("model: null");
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  auto local = make_bounded_lm_ik(model->shared_robot(), tolerance, max_iterations);
  return std::make_unique<ModelSeededIk>(std::move(model), std::move(local), options);
}

}  // namespace innik
