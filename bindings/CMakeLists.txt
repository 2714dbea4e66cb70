# The pybind11 extension veloce_rt._core (built by scikit-build-core from pyproject.toml).
# A plain CMake build needs pybind11's config: -Dpybind11_DIR=$(python -m pybind11 --cmakedir),
# or the Python found below is asked for it.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT pybind11_DIR AND NOT DEFINED ENV{pybind11_DIR})
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_VARIABLE _veloce_pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _veloce_pybind11_rc ERROR_QUIET)
  if(_veloce_pybind11_rc EQUAL 0 AND _veloce_pybind11_dir)
    set(pybind11_DIR "${_veloce_pybind11_dir}" CACHE PATH "pybind11 CMake config directory")
  endif()
endif()
find_package(pybind11 CONFIG REQUIRED)

# One wrap_<concept>.cpp per concept of the C++ library (see wrappers.hpp).
pybind11_add_module(_core MODULE
  module.cpp
  wrap_error.cpp
  wrap_status.cpp
  wrap_params.cpp
  wrap_model.cpp
  wrap_plant.cpp
  wrap_trajectory.cpp
  wrap_time_scaling.cpp
  wrap_controllers.cpp
  wrap_simulation.cpp
  wrap_nlopt.cpp
  wrap_loop_states.cpp
  wrap_settings.cpp
)
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(_core PRIVATE veloce::veloce veloce::settings veloce_warnings)

install(TARGETS _core DESTINATION veloce_rt)
