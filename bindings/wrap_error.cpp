//! veloce::InvalidArgument (error.hpp) is Python's ValueError.

#include <pybind11/pybind11.h>

#include <veloce/error.hpp>

#include "wrappers.hpp"

namespace veloce::bindings {

void wrap_error(py::module_& /*m*/) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace veloce::bindings
