// Regression test over the committed models: their figures on a fixed
// 1000-pose subset must stay where tests/golden/models.json (written by
// scripts/make-golden) recorded them. A change that moves the unrefined
// RMSE by more than 2 % (relative), the posterior MMD of the unrefined seeds
// by more than 10 % (relative; on the first `mmd_poses` poses), the refined
// success rate by more than 0.002, or the diversity by more than 2 % fails
// here. The unrefined figures bind the network itself: refinement rescues
// almost any seed, so the refined ones alone would not catch a regression. The tolerances cover
// float rounding differences between CPUs (AVX2 vs AVX-512 GEMMs); the
// figures are otherwise deterministic.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "innik/data/dataset.hpp"
#include "innik/eval/solution_metrics.hpp"
#include "innik/solve/solver.hpp"

namespace innik {
namespace {

TEST(Golden, CommittedModelsKeepTheirFigures) {
  const std::string dir = INNIK_SOURCE_DIR;
  std::ifstream in(dir + "/tests/golden/models.json");
  ASSERT_TRUE(in) << "tests/golden/models.json is missing (scripts/make-golden)";
  const nlohmann::json golden = nlohmann::json::parse(in);
  const int poses = golden.at("poses"), k = golden.at("k");
  ASSERT_GE(golden.at("models").size(), 1u);
  for (const auto& [name, want] : golden.at("models").items()) {
    SCOPED_TRACE(name);
    auto model = std::make_shared<IkModel>(load_model(dir + "/models/" + name));
    ASSERT_TRUE(model->provenance().dataset.has_value());
    const DataSplits data = generate_dataset(model->robot(), model->prior(),
                                             model->provenance().dataset->options());
    const RowMatrixXd targets = data.test.pose.topRows(poses);
    SolveOptions raw;
    raw.refine_seeds = false;
    const auto seeds = IkSolver(model, raw).solve_batch(targets, k);
    const auto refined = IkSolver(model).solve_batch(targets, k);
    const double rmse = solution_rmse(seeds);
    // Posterior fidelity of the seeds, as `innik compare` measures it.
    ReferencePosteriorOptions ro;
    ro.samples = golden.at("reference_samples");
    const ReferencePosterior reference(model->shared_robot(), model->prior(), ro);
    const int mmd_poses = golden.at("mmd_poses");
    std::vector<PosteriorTarget> references;
    for (int i = 0; i < mmd_poses; ++i) {
      references.push_back(reference.target(data.test.pose.row(i).transpose()));
    }
    const std::vector<Solutions> mmd_seeds(seeds.begin(), seeds.begin() + mmd_poses);
    const double mmd = summarize_solutions(mmd_seeds, &references).posterior_mmd;
    const double success = success_rate(refined, kSuccessThreshold).solution_rate;
    const double div = mean_diversity(refined).mean_pairwise;
    EXPECT_NEAR(rmse, want.at("rmse_unrefined").get<double>(),
                0.02 * want.at("rmse_unrefined").get<double>());
    EXPECT_NEAR(mmd, want.at("posterior_mmd").get<double>(),
                0.10 * want.at("posterior_mmd").get<double>());
    EXPECT_NEAR(success, want.at("success").get<double>(), 0.002);
    EXPECT_NEAR(div, want.at("diversity").get<double>(), 0.02 * want.at("diversity").get<double>());
  }
}

}  // namespace
}  // namespace innik
