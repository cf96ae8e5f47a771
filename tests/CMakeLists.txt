include(GoogleTest)

# One GoogleTest executable per module, in the folder of its stage:
# innik_add_test(robot/kinematics) builds robot/kinematics_test.cpp into
# innik_kinematics_test and registers its tests.
function(innik_add_test path)
  get_filename_component(name ${path} NAME)
  add_executable(innik_${name}_test ${path}_test.cpp)
  target_link_libraries(innik_${name}_test PRIVATE innik::innik GTest::gtest_main
    GTest::gmock nlohmann_json::nlohmann_json)
  target_include_directories(innik_${name}_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src
    ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_options(innik_${name}_test PRIVATE -Wall -Wextra)
  target_compile_definitions(innik_${name}_test PRIVATE
    INNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(innik_${name}_test DISCOVERY_TIMEOUT 60)
endfunction()

innik_add_test(robot/kinematics)
innik_add_test(robot/prior)
innik_add_test(robot/spatial_chain)
# KDL is the oracle the spatial kinematics is checked against.
target_link_libraries(innik_spatial_chain_test PRIVATE ${orocos_kdl_LIBRARIES})
target_include_directories(innik_spatial_chain_test PRIVATE ${orocos_kdl_INCLUDE_DIRS})
innik_add_test(robot/urdf)
innik_add_test(robot/feature_view)
innik_add_test(robot/pose_target)
innik_add_test(robot/ik_error)
innik_add_test(data/dataset)
innik_add_test(data/resample)
innik_add_test(core/safetensors)
innik_add_test(core/random_streams)
innik_add_test(core/parallel_for)
innik_add_test(core/atomic_file)
innik_add_test(core/thread_pool)
innik_add_test(core/input_file)
innik_add_test(core/xml_depth)
innik_add_test(core/one_line)
innik_add_test(density/density)
innik_add_test(density/gaussian_mixture)
innik_add_test(nn/nn)
innik_add_test(nn/inn)
innik_add_test(nn/gemm)
innik_add_test(nn/parallel)
innik_add_test(nn/conditional_inn)
innik_add_test(nn/inn_batch)
innik_add_test(model/model)
innik_add_test(model/model_bad_file)
innik_add_test(model/float_range)
innik_add_test(model/conditional_model)
innik_add_test(train/losses)
innik_add_test(train/optim)
innik_add_test(train/train)
innik_add_test(train/train_resume)
innik_add_test(train/train_threads)
innik_add_test(train/conditional_train)
innik_add_test(train/expost)
innik_add_test(train/train_model)
innik_add_test(solve/refine)
innik_add_test(solve/refine_checks)
innik_add_test(solve/bounded_lm)
innik_add_test(solve/restarts)
innik_add_test(solve/robot_solver)
innik_add_test(solve/spatial_solvers)
innik_add_test(solve/newton)
innik_add_test(density/mmd)
innik_add_test(solve/solver)
innik_add_test(eval/solution_metrics)
innik_add_test(eval/spatial_errors)
innik_add_test(eval/restart_reference)
innik_add_test(eval/radius_bands)
innik_add_test(eval/bench_ik)
innik_add_test(eval/metrics)
innik_add_test(eval/seed_samples)
innik_add_test(solve/lookup)
innik_add_test(solve/lookup_ik)
innik_add_test(solve/model_seeded_ik)
innik_add_test(solve/kdl_ik)
innik_add_test(train/bidirectional)
innik_add_test(eval/golden)
innik_add_test(eval/golden_spatial)
innik_add_test(train/nlopt)
innik_add_test(solve/no_alloc)
innik_add_test(cli/docs)

# Tests that run programs: the CLI's plots, the library examples, and a
# project built against the installed package.
if(TARGET innik_cli)
  innik_add_test(cli/plot)
  target_compile_definitions(innik_plot_test PRIVATE INNIK_CLI="$<TARGET_FILE:innik_cli>")
  add_dependencies(innik_plot_test innik_cli)
  add_test(NAME solve_example
    COMMAND innik_solve_example ${PROJECT_SOURCE_DIR}/models/planar4-expost-w32.innik)
  add_test(NAME train_example
    COMMAND innik_train_example ${CMAKE_CURRENT_BINARY_DIR}/train_example.innik)
  # The library guide's opening program, from the repository root.
  add_test(NAME spatial_example COMMAND innik_spatial_example
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(spatial_example PROPERTIES
    PASS_REGULAR_EXPRESSION "5 solutions in .* ms \\(found-k\\).*nearest: .*model:conditional: 5 solutions")
  if(INNIK_INSTALL)
    add_test(NAME consumer_package
      COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work -DCXX=${CMAKE_CXX_COMPILER}
        -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
    set_tests_properties(consumer_package PROPERTIES TIMEOUT 600)
  endif()
endif()

# The command line as a real process (needs the innik binary).
if(TARGET innik_cli)
  innik_add_test(cli/spatial_cli)
  add_dependencies(innik_spatial_cli_test innik_cli)
  target_compile_definitions(innik_spatial_cli_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  innik_add_test(cli/spatial_model_cli)
  add_dependencies(innik_spatial_model_cli_test innik_cli)
  target_compile_definitions(innik_spatial_model_cli_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  innik_add_test(cli/model_robot_cli)
  add_dependencies(innik_model_robot_cli_test innik_cli)
  target_compile_definitions(innik_model_robot_cli_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  # train_model against the file innik train writes.
  add_dependencies(innik_train_model_test innik_cli)
  target_compile_definitions(innik_train_model_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  innik_add_test(cli/cli_bad_input)
  add_dependencies(innik_cli_bad_input_test innik_cli)
  target_compile_definitions(innik_cli_bad_input_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  innik_add_test(cli/cli_reliability)
  add_dependencies(innik_cli_reliability_test innik_cli)
  target_compile_definitions(innik_cli_reliability_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  innik_add_test(cli/hostile_input)
  add_dependencies(innik_hostile_input_test innik_cli)
  target_compile_definitions(innik_hostile_input_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  # Signals and kills of real innik processes; same-seed runs compared.
  foreach(mode sigint sigterm sigkill-save determinism)
    add_test(NAME process_${mode}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/process_test.sh $<TARGET_FILE:innik_cli> ${mode})
    set_tests_properties(process_${mode} PROPERTIES TIMEOUT 300)
  endforeach()
endif()

add_subdirectory(fuzz)
