// innik: inverse kinematics with invertible neural networks.
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <Eigen/Core>

#include "commands.hpp"
#include "common.hpp"
#include "innik/core/one_line.hpp"
#include "innik/core/version.hpp"
#include "numbers.hpp"

int main(int argc, char** argv) {
  // One GEMM thread unless a command asks for more (train --threads): the
  // solvers parallelise over poses, and OpenMP teams inside small GEMMs
  // only add wake-up latency (p99 of solve went from 0.1 ms to 20 ms).
  Eigen::setNbThreads(1);
  CLI::App app{
      "innik: inverse kinematics of redundant robots with invertible "
      "neural networks and ex-post density estimation"};
  app.set_version_flag("--version", innik::build_info());
  app.require_subcommand(1);
  innik::cli::add_data_command(app);
  innik::cli::add_train_command(app);
  innik::cli::add_eval_command(app);
  innik::cli::add_compare_command(app);
  innik::cli::add_solve_command(app);
  innik::cli::add_reproduce_command(app);
  innik::cli::add_plot_command(app);
  innik::cli::add_refit_command(app);
  innik::cli::add_ablate_command(app);
  innik::cli::add_bench_ik_command(app);
  innik::cli::add_fk_command(app);
  innik::cli::add_embed_robot_command(app);
  innik::cli::check_numbers_strictly(app);
  app.parse_complete_callback([&app] { innik::cli::record_command_inputs(app); });
  // CLI11 would only say "a subcommand is required" for `innik fly`.
  if (argc > 1) {
    const std::string first = argv[1];
    bool known = first == "-h" || first == "--help" || first == "--version";
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == first;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "innik: '" << innik::one_line(first)
                << "' is not an innik command (expected one of " << names
                << "; see innik --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const innik::cli::ExitStatus& e) {
    return e.status();
  } catch (const CLI::ParseError& e) {
    // User text (a --tip holding a newline) never splits the one line.
    std::cerr << "innik: " << innik::one_line(e.what()) << " (see innik --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "innik: error: " << innik::one_line(e.what()) << "\n";
    return 2;
  }
  return 0;
}
