// The _innik extension module (the innik package's compiled half).
#include <filesystem>

#include "bindings.hpp"
#include "innik/core/file_error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_innik, m) {
  m.doc() = "innik: inverse kinematics of redundant robots (C++ library bindings)";
  // std::invalid_argument is pybind11's ValueError already; innik's
  // FileError becomes the OSError Python's own file functions raise.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const innik::FileError& e) {
      std::error_code ec;
      const std::filesystem::path path(e.path());
      PyObject* type = !std::filesystem::exists(path, ec)        ? PyExc_FileNotFoundError
                       : std::filesystem::is_directory(path, ec) ? PyExc_IsADirectoryError
                                                                 : PyExc_OSError;
      PyErr_SetString(type, e.what());
    }
  });
  innik::python::bind_robot(m);
  innik::python::bind_model(m);
  innik::python::bind_solver(m);
}
