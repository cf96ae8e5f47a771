// The pieces of the _innik module, each bound in its own file.
#pragma once

#include <pybind11/pybind11.h>

namespace innik::python {

void bind_robot(pybind11::module_& m);   // Robot, load_urdf, planar_arm
void bind_model(pybind11::module_& m);   // Model, load_model
void bind_solver(pybind11::module_& m);  // Solver, Solutions, Summary

}  // namespace innik::python
