//! veloce_rt._core: the pybind11 extension behind the veloce_rt package.

#include <pybind11/pybind11.h>

#include "wrappers.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = R"pbdoc(
    veloce_rt._core: C++ model, plant and controllers of the VELOCE parallel robot.

    Import from veloce_rt, which re-exports everything here. Arrays are numpy float64 in
    SI units: pose X = (x, y, z, alpha) [m, m, m, rad], joints q [rad], torques [N m].
    Every bad argument raises ValueError whose message names the argument.
  )pbdoc";
  // The one version number lives in pyproject.toml; CMake passes it to the library.
  m.attr("__version__") = VELOCE_VERSION_STRING;

  using namespace veloce::bindings;
  wrap_error(m);
  wrap_status(m);
  wrap_params(m);
  wrap_model(m);
  wrap_plant(m);
  wrap_trajectory(m);
  wrap_time_scaling(m);
  wrap_controllers(m);
  wrap_simulation(m);
  wrap_nlopt(m);
  wrap_loop_states(m);
  wrap_settings(m);
}
