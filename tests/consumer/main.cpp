// Built against an installed innik: solve(pose, k) on a shipped model.
//   innik_consumer MODEL
#include <cstdio>
#include <memory>

#include <innik/core/version.hpp>
#include <innik/solve/solver.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: innik_consumer MODEL\n");
    return 2;
  }
  auto model = std::make_shared<const innik::IkModel>(innik::load_model(argv[1]));
  const innik::IkSolver solver(model);
  const innik::Solutions s = solver.solve(Eigen::Vector2d(1.5, 0.8), 5);
  std::printf("%s: %d/%d converged, unrefined RMSE %.4f, refined RMSE %.2e\n",
              innik::version().c_str(), s.num_converged(), s.size(), s.rmse_unrefined(),
              s.rmse_refined());
  return s.num_converged() == s.size() && s.rmse_refined() < 1e-9 ? 0 : 1;
}
