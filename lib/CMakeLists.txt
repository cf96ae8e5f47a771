add_library(innik
  src/core/atomic_file.cpp
  src/core/input_file.cpp
  src/core/json_text.cpp
  src/core/one_line.cpp
  src/core/parallel.cpp
  src/core/quantile.cpp
  src/core/thread_pool.cpp
  src/core/safetensors.cpp
  src/core/version.cpp
  src/core/xml_depth.cpp
  src/data/dataset.cpp
  src/data/feature_dataset.cpp
  src/data/resample.cpp
  src/density/density.cpp
  src/density/gaussian_mixture.cpp
  src/density/mixture_em.cpp
  src/density/mmd.cpp
  src/eval/bench_ik.cpp
  src/eval/metrics.cpp
  src/eval/near_bench.cpp
  src/eval/radius_bands.cpp
  src/eval/restart_reference.cpp
  src/eval/seed_samples.cpp
  src/eval/spatial_errors.cpp
  src/eval/solution_metrics.cpp
  src/model/float_range.cpp
  src/model/model.cpp
  src/model/model_decode.cpp
  src/model/model_encode.cpp
  src/model/model_format.cpp
  src/model/stored_robot.cpp
  src/nn/gemm.cpp
  src/model/conditional_model.cpp
  src/nn/conditional_inn.cpp
  src/nn/conditional_sampling.cpp
  src/nn/inn.cpp
  src/nn/inn_batch.cpp
  src/nn/inn_config_json.cpp
  src/robot/feature_view.cpp
  src/robot/ik_error.cpp
  src/robot/kdl_chain.cpp
  src/robot/kinematics.cpp
  src/robot/pose_target.cpp
  src/robot/prior.cpp
  src/robot/spatial_chain.cpp
  src/robot/urdf.cpp
  src/solve/checks.cpp
  src/solve/lookup.cpp
  src/solve/bounded_lm.cpp
  src/solve/newton.cpp
  src/solve/refine.cpp
  src/solve/refine_backends.cpp
  src/solve/restarts.cpp
  src/solve/bounded_lm_ik.cpp
  src/solve/lookup_ik.cpp
  src/solve/model_seeded_ik.cpp
  src/solve/refine_ik.cpp
  src/solve/slsqp_ik.cpp
  src/solve/kdl_ik.cpp
  src/solve/model_free.cpp
  src/solve/solutions.cpp
  src/solve/solver.cpp
  src/solve/robot_solver.cpp
  src/solve/termination.cpp
  src/train/bidirectional.cpp
  src/train/conditional_loss.cpp
  src/train/conditional_train.cpp
  src/train/density_spec.cpp
  src/train/epoch_report_json.cpp
  src/train/expost.cpp
  src/train/losses.cpp
  src/train/nlopt_optimizer.cpp
  src/train/optim.cpp
  src/train/recipe.cpp
  src/train/reconstruction.cpp
  src/train/checkpoint.cpp
  src/train/train.cpp
  src/train/train_objective.cpp
  src/train/train_model.cpp
  src/train/train_options.cpp
  src/train/train_summary.cpp
)
add_library(innik::innik ALIAS innik)
target_compile_features(innik PUBLIC cxx_std_17)
target_include_directories(innik PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# Private headers live beside the sources: #include "core/safetensors.hpp".
target_include_directories(innik PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(innik PRIVATE -Wall -Wextra)
# Public headers use Eigen only; Ceres, NLopt, JSON, urdfdom and KDL stay
# behind the .cpp.
target_link_libraries(innik
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE Ceres::ceres NLopt::nlopt_cxx nlohmann_json::nlohmann_json urdfdom::urdfdom_model
    ${orocos_kdl_LIBRARIES})
target_include_directories(innik PRIVATE ${orocos_kdl_INCLUDE_DIRS})
if(INNIK_OPENMP)
  target_link_libraries(innik PUBLIC OpenMP::OpenMP_CXX)
endif()
if(INNIK_BLAS)
  # Only src/nn/gemm.cpp sees cblas.h; the public headers stay Eigen-only.
  target_include_directories(innik PRIVATE ${OpenBLAS_INCLUDE_DIRS})
  target_link_libraries(innik PRIVATE ${OpenBLAS_LIBRARIES})
  target_compile_definitions(innik PRIVATE INNIK_HAS_OPENBLAS)
endif()
if(INNIK_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native INNIK_HAS_MARCH_NATIVE)
  if(INNIK_HAS_MARCH_NATIVE)
    # AVX-512 where the CPU has it: Eigen's float GEMM ran 3.7x faster than
    # with AVX2 on this project's machines (121 vs 33 GFLOP/s, 500x512x512).
    target_compile_options(innik PUBLIC -march=native)
    # Hidden symbols, so that an executable never exports its Eigen template
    # instances: KDL's shared library (Debian's, built for baseline x86-64:
    # Eigen alignment 16, plain malloc) would otherwise bind its own calls
    # of the same instances (PlainObjectBase::resize, assignment loops) to
    # ours (alignment 64 with AVX-512, Eigen's offset-storing aligned
    # malloc), and free what the other allocated: ChainIkSolverPos_LMA's
    # destructor aborted with "double free or corruption" (bench-ik
    # --solvers kdl-lma). innik is a static library; its API needs no export.
    target_compile_options(innik PUBLIC -fvisibility=hidden -fvisibility-inlines-hidden)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      # GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized inside Eigen
      # (_mm512_undefined_* self-initialisation, GCC bug 105593, fixed in 13).
      target_compile_options(innik PUBLIC -Wno-maybe-uninitialized)
    endif()
  endif()
endif()
