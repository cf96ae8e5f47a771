// The innik CLI's subcommands: each registers itself on the app and runs in
// its callback. Commands throw on errors; main() prints one line and exits 2.
#pragma once

#include <CLI/CLI.hpp>

namespace innik::cli {

void add_data_command(CLI::App& app);
void add_train_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_solve_command(CLI::App& app);
void add_reproduce_command(CLI::App& app);
void add_plot_command(CLI::App& app);
void add_refit_command(CLI::App& app);
void add_ablate_command(CLI::App& app);
void add_bench_ik_command(CLI::App& app);
void add_fk_command(CLI::App& app);
void add_embed_robot_command(CLI::App& app);

}  // namespace innik::cli
