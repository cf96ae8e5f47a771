cmake_minimum_required(VERSION 3.20)
project(innik VERSION 0.1.0 LANGUAGES CXX)

# Release by default: training and benchmarks are meaningless in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(INNIK_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(INNIK_TOP_LEVEL ON)
endif()
option(INNIK_BUILD_TESTS "Build the GoogleTest suite" ${INNIK_TOP_LEVEL})
option(INNIK_BUILD_APPS "Build the innik command-line tool" ${INNIK_TOP_LEVEL})
option(INNIK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${INNIK_TOP_LEVEL})
option(INNIK_INSTALL "Install rules and the CMake package (cmake --install)" ${INNIK_TOP_LEVEL})
# The Python package innik (python/, pybind11): built when pybind11 is found.
option(INNIK_PYTHON "Build the Python module when pybind11 is found" ${INNIK_TOP_LEVEL})
# libFuzzer binaries for the file loaders (clang; scripts/sanitize fuzz).
option(INNIK_FUZZ "Build the libFuzzer targets under tests/fuzz" OFF)
option(INNIK_NATIVE "Compile for this CPU (-march=native: AVX-512 or AVX2 GEMMs)" ON)
# Off by default: on this project's 2-vCPU machines a 2-thread Eigen GEMM ran
# slower than one thread (19.5 vs 34.5 GFLOP/s), and OpenMP teams started
# inside solve_batch's worker threads oversubscribe the cores. Parallelism
# comes from solve_batch (threads over poses) instead.
option(INNIK_OPENMP "Parallel Eigen GEMMs through OpenMP" OFF)
# Float GEMMs of large batches through OpenBLAS's sgemm (libopenblas-dev):
# its AVX-512 kernels ran 1.5-2x Eigen's at the network's shapes
# (docs/performance.md). Off: Eigen for every product.
option(INNIK_BLAS "Large float GEMMs through OpenBLAS (libopenblas-dev)" ON)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every dependency is a Debian 12 package; nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)            # libeigen3-dev
find_package(Ceres 2.1 REQUIRED)                       # libceres-dev
find_package(NLopt 2.7 REQUIRED CONFIG                 # libnlopt-cxx-dev
  HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)
find_package(nlohmann_json 3.10 REQUIRED)              # nlohmann-json3-dev
find_package(urdfdom REQUIRED CONFIG)                  # liburdfdom-dev (URDF parsing)
# KDL: forward kinematics and IK baselines to check and measure against; the
# kinematics itself does not use it.
find_package(orocos_kdl 1.4 REQUIRED CONFIG)           # liborocos-kdl-dev
find_package(Threads REQUIRED)
if(INNIK_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()
if(INNIK_BLAS)
  # Debian's OpenBLASConfig.cmake (the alternative chosen: pthread variant).
  find_package(OpenBLAS CONFIG)
  if(NOT OpenBLAS_FOUND)
    message(FATAL_ERROR "INNIK_BLAS is on but OpenBLAS was not found: install libopenblas-dev "
      "(scripts/setup --deps) or configure with -DINNIK_BLAS=OFF")
  endif()
  message(STATUS "innik: float GEMMs through OpenBLAS ${OpenBLAS_VERSION} (${OpenBLAS_LIBRARIES})")
endif()

add_subdirectory(lib)
if(INNIK_BUILD_APPS)
  find_package(CLI11 2.1 REQUIRED)                     # libcli11-dev
  add_subdirectory(apps)
endif()
if(INNIK_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)                    # libgtest-dev
  enable_testing()
  add_subdirectory(tests)
endif()
if(INNIK_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)                        # libbenchmark-dev
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks skipped")
  endif()
endif()
if(INNIK_PYTHON)
  add_subdirectory(python)                             # skipped there without pybind11
endif()
if(INNIK_INSTALL)
  include(cmake/install.cmake)
endif()
