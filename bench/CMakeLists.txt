# Google Benchmark programs: one per subject, built with the project.
function(innik_add_benchmark name)
  add_executable(innik_${name}_bench ${name}_bench.cpp)
  target_link_libraries(innik_${name}_bench PRIVATE innik::innik benchmark::benchmark)
  target_compile_options(innik_${name}_bench PRIVATE -Wall -Wextra)
  target_compile_definitions(innik_${name}_bench PRIVATE INNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

innik_add_benchmark(kinematics)
innik_add_benchmark(train)
innik_add_benchmark(solve)
innik_add_benchmark(refine)
innik_add_benchmark(inn)
