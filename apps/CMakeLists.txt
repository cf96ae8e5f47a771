add_executable(innik_cli
  main.cpp
  common.cpp
  memory.cpp
  numbers.cpp
  cmd_data.cpp
  cmd_train.cpp
  cmd_train_conditional.cpp
  cmd_eval.cpp
  eval_bands.cpp
  eval_spatial.cpp
  cmd_compare.cpp
  cmd_solve.cpp
  cmd_fk.cpp
  cmd_reproduce.cpp
  cmd_plot.cpp
  plot_common.cpp
  plot_latents.cpp
  plot_solutions.cpp
  plot_training.cpp
  svg.cpp
  cmd_refit.cpp
  cmd_embed_robot.cpp
  cmd_ablate.cpp
  density_option.cpp
  cmd_bench_ik.cpp
  robot_option.cpp
  solve_robot.cpp
  solution_json.cpp
  plot_spatial.cpp
  compare_robot.cpp
  lookup_option.cpp
)
set_target_properties(innik_cli PROPERTIES OUTPUT_NAME innik)
target_link_libraries(innik_cli PRIVATE innik::innik CLI11::CLI11
  nlohmann_json::nlohmann_json)
target_compile_options(innik_cli PRIVATE -Wall -Wextra)
add_subdirectory(examples)
