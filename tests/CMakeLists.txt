include(GoogleTest)

# One GoogleTest executable per module: innik_add_test(kinematics) builds
# kinematics_test.cpp into innik_kinematics_test and registers its tests.
function(innik_add_test name)
  add_executable(innik_${name}_test ${name}_test.cpp)
  target_link_libraries(innik_${name}_test PRIVATE innik::innik GTest::gtest_main
    GTest::gmock nlohmann_json::nlohmann_json)
  target_include_directories(innik_${name}_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src
    ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(innik_${name}_test PRIVATE -Wall -Wextra)
  target_compile_definitions(innik_${name}_test PRIVATE
    INNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(innik_${name}_test DISCOVERY_TIMEOUT 60)
endfunction()

innik_add_test(kinematics)
innik_add_test(prior)
innik_add_test(dataset)
innik_add_test(safetensors)
innik_add_test(density)
innik_add_test(gaussian_mixture)
innik_add_test(nn)
innik_add_test(inn)
innik_add_test(model)
innik_add_test(losses)
innik_add_test(optim)
innik_add_test(train)
innik_add_test(refine)
innik_add_test(newton)
innik_add_test(mmd)
innik_add_test(solver)
innik_add_test(solution_metrics)
innik_add_test(lookup)
innik_add_test(bidirectional)
innik_add_test(golden)
innik_add_test(nlopt)
innik_add_test(no_alloc)
innik_add_test(docs)

# Tests that run programs: the CLI's plots, the library examples, and a
# project built against the installed package.
if(TARGET innik_cli)
  innik_add_test(plot)
  target_compile_definitions(innik_plot_test PRIVATE INNIK_CLI="$<TARGET_FILE:innik_cli>")
  add_dependencies(innik_plot_test innik_cli)
  add_test(NAME solve_example
    COMMAND innik_solve_example ${PROJECT_SOURCE_DIR}/models/planar4-expost-w32.innik)
  add_test(NAME train_example
    COMMAND innik_train_example ${CMAKE_CURRENT_BINARY_DIR}/train_example.innik)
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
  innik_add_test(cli_bad_input)
  add_dependencies(innik_cli_bad_input_test innik_cli)
  target_compile_definitions(innik_cli_bad_input_test PRIVATE
    INNIK_CLI_PATH="$<TARGET_FILE:innik_cli>")
  # Signals and kills of real innik processes; same-seed runs compared.
  foreach(mode sigint sigterm sigkill-save determinism)
    add_test(NAME process_${mode}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/process_test.sh $<TARGET_FILE:innik_cli> ${mode})
    set_tests_properties(process_${mode} PROPERTIES TIMEOUT 300)
  endforeach()
endif()

add_subdirectory(fuzz)
