// A URDF arm from the library alone: k exact solutions for one pose, the
// solution nearest the robot's current configuration, and a learned model
// as the seeder (docs/library-guide.md opens with this program).
//   innik_spatial_example [URDF [MODEL]]
//     (default robots/panda.urdf and models/panda-conditional.innik)
#include <iostream>
#include <string>

#include <innik/innik.hpp>

int main(int argc, char** argv) try {
  const std::string urdf = argc > 1 ? argv[1] : "robots/panda.urdf";
  const std::string model_path = argc > 2 ? argv[2] : "models/panda-conditional.innik";
  const Eigen::VectorXd pose = (Eigen::VectorXd(7) << 0.4, 0.2, 0.5, 0, 1, 0, 0).finished();

  // --- the ten lines: URDF -> k solutions ---
  innik::Solver solver(innik::load_urdf(urdf));  // bounded LM + restarts
  innik::Solutions s = solver.solve(pose, 5);    // x,y,z,qw,qx,qy,qz
  for (const innik::Solution& x : s.solutions)
    std::cout << x.joints.transpose() << "  pos " << x.position_error << " m  rot "
              << x.rotation_error << " rad\n";
  std::cout << s.size() << " solutions in " << 1e3 * s.seconds << " ms ("
            << innik::solve_termination_name(s.summary.termination) << ")\n";

  // --- nearest to the current configuration (a control loop's call) ---
  const Eigen::VectorXd q_now = s.solutions.front().joints.array() + 0.05;
  const innik::Solutions near = solver.solve_near(pose, q_now);
  std::cout << "nearest: " << near.solutions.front().joints.transpose() << "  (largest joint move "
            << (near.solutions.front().joints - q_now).cwiseAbs().maxCoeff() << " rad)\n";

  // --- a learned model seeds the same loop (the file carries its robot) ---
  auto model = std::make_shared<const innik::IkModel>(innik::load_model(model_path));
  const innik::Solver learned(model);
  const innik::Solutions m = learned.solve(pose, 5);
  std::cout << learned.name() << ": " << m.num_converged() << " solutions, seeds' unrefined RMSE "
            << m.rmse_unrefined() << "\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "error: " << e.what() << "\n";
  return 2;
}
