# Google Benchmark programs: one per subject, built with the project.
function(innik_add_benchmark name)
  add_executable(innik_${name}_bench ${name}_bench.cpp)
  target_link_libraries(innik_${name}_bench PRIVATE innik::innik benchmark::benchmark)
  target_compile_options(innik_${name}_bench PRIVATE -Wall -Wextra)
  target_compile_definitions(innik_${name}_bench PRIVATE INNIK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(INNIK_BLAS)
    # The raw-sgemm ratios (gemm_chain.hpp).
    target_include_directories(innik_${name}_bench PRIVATE ${OpenBLAS_INCLUDE_DIRS})
    target_link_libraries(innik_${name}_bench PRIVATE ${OpenBLAS_LIBRARIES})
    target_compile_definitions(innik_${name}_bench PRIVATE INNIK_BENCH_HAS_BLAS)
  endif()
endfunction()

innik_add_benchmark(kinematics)
innik_add_benchmark(train)
innik_add_benchmark(solve)
innik_add_benchmark(refine)
innik_add_benchmark(inn)
