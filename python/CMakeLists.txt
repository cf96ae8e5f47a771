# The Python package innik: build/python/innik/ holds __init__.py and the
# compiled _innik module, so PYTHONPATH=build/python finds it; cmake
# --install copies the package into the Python site directory.

# Debian's python3-numpy, python3-pybind11 and python3-pytest serve
# /usr/bin/python3; a pyenv or conda python3 earlier on PATH lacks them.
# -DPython3_EXECUTABLE=... chooses another interpreter.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)             # pybind11-dev
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "innik: Python 3 headers or pybind11 not found: the Python module is skipped "
    "(apt-get install pybind11-dev python3-dev)")
  return()
endif()
message(STATUS "innik: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION})")

# The static library goes into a shared module: position-independent code.
set_target_properties(innik PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(INNIK_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/innik)
# NO_EXTRAS: no link-time optimisation of the glue (a serial LTO link, a warning).
pybind11_add_module(_innik NO_EXTRAS
  src/module.cpp
  src/convert.cpp
  src/model_binding.cpp
  src/robot_binding.cpp
  src/solver_binding.cpp)
target_link_libraries(_innik PRIVATE innik::innik)
target_compile_options(_innik PRIVATE -Wall -Wextra)
set_target_properties(_innik PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${INNIK_PYTHON_PACKAGE_DIR})
configure_file(innik/__init__.py ${INNIK_PYTHON_PACKAGE_DIR}/__init__.py COPYONLY)

if(INNIK_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME python_example_panda
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/panda.py)
  set_tests_properties(python_tests python_example_panda PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;INNIK_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 600)
endif()

if(INNIK_INSTALL)
  # Relative to the prefix, as Python lays out a prefix (a virtual
  # environment, ~/.local); -DINNIK_PYTHON_INSTALL_DIR=... overrides.
  set(INNIK_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages/innik"
    CACHE STRING "Where cmake --install puts the innik Python package")
  install(TARGETS _innik LIBRARY DESTINATION ${INNIK_PYTHON_INSTALL_DIR})
  install(FILES innik/__init__.py DESTINATION ${INNIK_PYTHON_INSTALL_DIR})
endif()
