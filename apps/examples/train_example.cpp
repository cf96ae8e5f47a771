// Trains a small INN 2 model from code (the paper's two steps: train the
// INN, fit the ex-post Gaussian to its latents), saves it and solves with it.
//   innik_train_example [OUT]   (default example.innik; about a minute)
#include <iostream>
#include <memory>
#include <string>

#include <innik/solve/solver.hpp>
#include <innik/train/expost.hpp>
#include <innik/train/train.hpp>

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "example.innik";
  auto robot = std::make_shared<const innik::PlanarChain>(innik::paper_arm(4));
  const innik::JointPrior prior = innik::JointPrior::paper(4);  // θ_j ~ N(0, 0.5²)

  innik::DatasetOptions data_options;
  data_options.samples = 1 << 16;  // the paper: 2^20
  data_options.validation = data_options.test = 2000;
  const innik::DataSplits data = innik::generate_dataset(*robot, prior, data_options);

  innik::InnConfig config;  // 6 coupling blocks, 2 hidden layers, clamp 2
  config.dim = 4;
  config.hidden = 64;  // the paper: 512
  innik::Inn<float> inn(config);

  innik::TrainOptions options;         // Adam, lr 1e-3, cosine decay, batch 500
  options.weights.reconstruction = 1;  // L_s + L_r (the paper) + L_rec + L_cyc:
  options.weights.cycle = 1;           // innik train --method expost
  options.epochs = 3;
  options.on_epoch = [](const innik::EpochReport& r) {
    std::cout << "epoch " << r.epoch << "  val loss " << r.val_loss << "  val RMSE " << r.val_rmse
              << "\n";
    return true;  // false stops training
  };
  const innik::TrainSummary summary = innik::train(inn, *robot, data, options);
  std::cout << summary.brief_report() << "\n";

  // Step 2 (the ex-post density), then the model: built whole, immutable.
  innik::ModelProvenance provenance;
  provenance.method = "expost";
  provenance.dataset = innik::DatasetRecipe{data_options.samples, data_options.validation,
                                            data_options.test, data_options.seed};
  provenance.summary_json = innik::to_json(summary);  // innik plot training reads it
  const innik::IkModel model(robot, prior, inn,
                             innik::fit_expost_density(innik::DensityKind::kGaussian, inn, data.train),
                             provenance);
  innik::save_model(out, model);  // atomically

  auto shared = std::make_shared<const innik::IkModel>(innik::load_model(out));
  const innik::Solutions s = innik::IkSolver(shared).solve(Eigen::Vector2d(1.5, 0.8), 10);
  std::cout << "wrote " << out << "; " << s.num_converged() << "/10 converged, unrefined RMSE "
            << s.rmse_unrefined() << "\n";
  return s.num_converged() > 0 ? 0 : 1;
}
