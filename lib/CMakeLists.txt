add_library(innik
  src/kinematics.cpp
  src/prior.cpp
  src/dataset.cpp
  src/version.cpp
  src/inn.cpp
  src/model.cpp
  src/losses.cpp
  src/optim.cpp
  src/train.cpp
  src/nlopt_optimizer.cpp
  src/metrics.cpp
  src/expost.cpp
  src/solutions.cpp
  src/refine.cpp
  src/newton.cpp
  src/mmd.cpp
  src/solver.cpp
  src/atomic_file.cpp
  src/safetensors.cpp
  src/density.cpp
  src/gaussian_mixture.cpp
  src/solution_metrics.cpp
  src/lookup.cpp
  src/bidirectional.cpp
)
add_library(innik::innik ALIAS innik)
target_compile_features(innik PUBLIC cxx_std_17)
target_include_directories(innik PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_options(innik PRIVATE -Wall -Wextra)
# Public headers use Eigen only; Ceres, NLopt and JSON stay behind the .cpp.
target_link_libraries(innik
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE Ceres::ceres NLopt::nlopt_cxx nlohmann_json::nlohmann_json)
if(INNIK_OPENMP)
  target_link_libraries(innik PUBLIC OpenMP::OpenMP_CXX)
endif()
if(INNIK_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native INNIK_HAS_MARCH_NATIVE)
  if(INNIK_HAS_MARCH_NATIVE)
    # AVX-512 where the CPU has it: Eigen's float GEMM ran 3.7x faster than
    # with AVX2 on this project's machines (121 vs 33 GFLOP/s, 500x512x512).
    target_compile_options(innik PUBLIC -march=native)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      # GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized inside Eigen
      # (_mm512_undefined_* self-initialisation, GCC bug 105593, fixed in 13).
      target_compile_options(innik PUBLIC -Wno-maybe-uninitialized)
    endif()
  endif()
endif()
