add_library(innik
  src/core/atomic_file.cpp
  src/core/safetensors.cpp
  src/core/version.cpp
  src/data/dataset.cpp
  src/data/resample.cpp
  src/density/density.cpp
  src/density/gaussian_mixture.cpp
  src/density/mmd.cpp
  src/eval/metrics.cpp
  src/eval/radius_bands.cpp
  src/eval/solution_metrics.cpp
  src/model/conditional_model.cpp
  src/model/model.cpp
  src/nn/conditional_inn.cpp
  src/nn/conditional_sampling.cpp
  src/nn/inn.cpp
  src/robot/kinematics.cpp
  src/robot/prior.cpp
  src/solve/lookup.cpp
  src/solve/newton.cpp
  src/solve/refine.cpp
  src/solve/solutions.cpp
  src/solve/solver.cpp
  src/train/bidirectional.cpp
  src/train/conditional_loss.cpp
  src/train/conditional_train.cpp
  src/train/expost.cpp
  src/train/losses.cpp
  src/train/nlopt_optimizer.cpp
  src/train/optim.cpp
  src/train/train.cpp
)
add_library(innik::innik ALIAS innik)
target_compile_features(innik PUBLIC cxx_std_17)
target_include_directories(innik PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# Private headers live beside the sources: #include "core/safetensors.hpp".
target_include_directories(innik PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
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
