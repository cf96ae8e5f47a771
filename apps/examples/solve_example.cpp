// Solves the inverse kinematics of a planar 4-joint arm with a trained
// model: k diverse joint configurations for one target, refined to 1e-9,
// then a batch of targets over all cores.
//   innik_solve_example [MODEL]   (default models/planar4-expost.innik)
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <innik/core/file_error.hpp>
#include <innik/solve/solver.hpp>

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "models/planar4-expost.innik";
  try {
    // One model, shared by every solver and thread that uses it.
    auto model = std::make_shared<const innik::IkModel>(innik::load_model(path));
    innik::SolveOptions options;      // defaults: refine each seed with TinySolver
    options.refine.tolerance = 1e-9;  // converged: end effector within 1e-9
    options.seed = 7;                 // the latent draws; same seed, same solutions
    const innik::IkSolver solver(model, options);

    // k = 10 solutions for one target: INN seeds, each refined.
    const innik::Solutions s = solver.solve(Eigen::Vector2d(1.5, 0.8), 10);
    for (const innik::Solution& x : s.solutions) {
      std::cout << "theta " << x.joints.transpose() << "  error " << x.error
                << (x.converged ? "" : "  (not converged)") << "\n";
    }
    std::cout << s.num_converged() << "/" << s.size() << " converged; unrefined RMSE "
              << s.rmse_unrefined() << " (the paper's figure)\n";

    // Many targets: row i of the result equals solve(targets.row(i), k).
    innik::RowMatrixXd targets(3, 2);
    targets << 1.5, 0.8,  //
        0.5, -1.2,        //
        9.0, 0.0;         // out of reach (2.5): not an error, nothing converges
    const std::vector<innik::Solutions> batch = solver.solve_batch(targets, 5);
    for (const innik::Solutions& b : batch) {
      std::cout << "target " << b.pose.transpose() << ": " << b.num_converged() << "/" << b.size()
                << " converged\n";
    }
    return s.num_converged() == s.size() ? 0 : 1;
  } catch (const innik::FileError& e) {  // missing, corrupt or foreign model file
    std::cerr << "cannot load the model: " << e.what() << "\n";
  } catch (const std::invalid_argument& e) {  // a bad pose, k or option, named
    std::cerr << "invalid argument: " << e.what() << "\n";
  }
  return 2;
}
