//! veloce::InvalidArgument (error.hpp) is Python's ValueError.

#include <pybind11/pybind11.h>

#include <veloce/error.hpp>

#include "wrappers.hpp"

namespace veloce::bindings {

void wrap_error(py::module_& m) {
  // A test hook: the settings validations run so far (error.hpp), to prove one per construction.
  m.def("_settings_validations", &settings_validations,
        "How many settings validations the C++ constructors have run in this process (tests).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace veloce::bindings
