#pragma once
//! One wrap_<concept>() per concept file of the C++ library; module.cpp calls them all in
//! dependency order (a class must be registered before a signature that uses it).
//! To bind a new concept: add wrap_<concept>.cpp, declare it here, list it in
//! bindings/CMakeLists.txt and call it from module.cpp.

#include <pybind11/pybind11.h>

namespace veloce {
struct TrackingMetrics;
struct TimeScalingMetrics;
}

namespace veloce::bindings {

namespace py = pybind11;

void wrap_error(py::module_& m);   //!< veloce::InvalidArgument -> ValueError
void wrap_status(py::module_& m);  //!< ModelStatus
void wrap_params(py::module_& m);  //!< VeloceParams
void wrap_model(py::module_& m);   //!< Veloce (the model), ForwardKinematics*, JointDynamics
void wrap_plant(py::module_& m);   //!< PlantOptions, Plant
void wrap_trajectory(py::module_& m);   //!< Reference, Trajectory, paper_scenario
void wrap_time_scaling(py::module_& m);  //!< TimeScalingSettings, TimeScaling, TimeScalingStatus
void wrap_controllers(py::module_& m);  //!< Controller, PD, ExFastNmpcPd and their settings
void wrap_simulation(py::module_& m);   //!< simulate, SimResult
void wrap_nlopt(py::module_& m);        //!< NloptParameterizedNmpc, ClassicalNmpc, compare_solvers
void wrap_loop_states(py::module_& m);  //!< loop_state_timing
void wrap_settings(py::module_& m);     //!< the settings reader: controller kinds, specs, tables

}  // namespace veloce::bindings
