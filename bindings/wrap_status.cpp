//! ModelStatus (status.hpp): outcomes of model evaluations.

#include <pybind11/pybind11.h>

#include <veloce/status.hpp>

#include "wrappers.hpp"

namespace veloce::bindings {

void wrap_status(py::module_& m) {
  py::enum_<ModelStatus>(m, "ModelStatus", "Outcome of a kinematic or dynamic evaluation of the model.")
      .value("ok", ModelStatus::kOk, "evaluation succeeded, every output is finite")
      .value("not_finite", ModelStatus::kNotFinite, "an input contained NaN or infinity")
      .value("out_of_reach", ModelStatus::kOutOfReach, "a kinematic chain cannot close")
      .value("serial_singularity", ModelStatus::kSerialSingularity, "an arm is aligned with its forearm")
      .value("parallel_singularity", ModelStatus::kParallelSingularity, "the forearms lose rank")
      .value("not_converged", ModelStatus::kNotConverged, "forward kinematics did not converge")
      .def_property_readonly(
          "message", [](ModelStatus s) { return std::string(to_string(s)); }, "Human readable description.");
}

}  // namespace veloce::bindings
