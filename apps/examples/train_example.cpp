// Trains a small ex-post model from code with the recipe `innik train
// --method expost` runs (the dataset, the INN, its ex-post Gaussian, the
// provenance), saves it and solves with it.
//   innik_train_example [OUT]   (default example.innik; a few seconds)
#include <iostream>
#include <memory>
#include <string>

#include <innik/solve/solver.hpp>
#include <innik/train/train_model.hpp>

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "example.innik";
  auto robot = std::make_shared<const innik::PlanarChain>(innik::paper_arm(4));

  innik::TrainModelOptions options;  // recipe expost; the prior: the robot's (N(0, 0.5²))
  options.samples = 1 << 16;         // the paper: 2^20
  options.hidden = 64;               // the paper: 512
  options.train.epochs = 3;          // Adam, lr 1e-3, cosine decay, batch 500
  const innik::TrainedModel trained =
      innik::train_model(robot, options, [](const innik::EpochReport& r) {
        std::cout << "epoch " << r.epoch << "  val loss " << r.val_loss << "  val RMSE "
                  << r.val_rmse << "\n";
        return true;  // false stops training
      });
  std::cout << trained.summary.brief_report() << "\n";
  if (!trained.model) return 1;            // stopped or diverged: no weights to keep
  innik::save_model(out, *trained.model);  // atomically

  auto shared = std::make_shared<const innik::IkModel>(innik::load_model(out));
  const innik::Solutions s = innik::IkSolver(shared).solve(Eigen::Vector2d(1.5, 0.8), 10);
  std::cout << "wrote " << out << "; " << s.num_converged() << "/10 converged, unrefined RMSE "
            << s.rmse_unrefined() << "\n";
  return s.num_converged() > 0 ? 0 : 1;
}
