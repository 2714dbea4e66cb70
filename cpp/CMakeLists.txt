add_library(veloce
  src/params.cpp
  src/status.cpp
  src/model.cpp
  src/plant.cpp
  src/trajectory.cpp
  src/sampled_trajectory.cpp
  src/pd_feedforward.cpp
  src/structural_compliance.cpp
  src/rotor_inertia_estimate.cpp
  src/drive_model.cpp
  src/run_metrics.cpp
  src/pd_controller.cpp
  src/parameterization.cpp
  src/fast_gradient_solver.cpp
  src/cost.cpp
  src/nmpc_problem.cpp
  src/parameterized_nmpc_pd.cpp
  src/ex_fast_nmpc_pd.cpp
  src/time_scaling.cpp
  src/closed_loop.cpp
  src/simulation.cpp
  src/state_observer.cpp
  src/nlopt_solver.cpp
  src/nlopt_parameterized_nmpc.cpp
  src/nmpc_state_estimator.cpp
  src/classical_nmpc_problem.cpp
  src/classical_nmpc.cpp
  src/solver_comparison.cpp
  src/loop_states.cpp
)
add_library(veloce::veloce ALIAS veloce)
target_compile_features(veloce PUBLIC cxx_std_17)
target_include_directories(veloce PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(veloce PUBLIC Eigen3::Eigen PRIVATE veloce_warnings NLopt::nlopt_cxx)
target_compile_definitions(veloce PUBLIC VELOCE_VERSION_STRING="${PROJECT_VERSION}")

# The one settings reader (veloce/settings/): TOML tables and specs into any settings struct
# with a field list, the registry of controller kinds and the [plant] presets. Outside the
# real-time path; the harness and the Python bindings link it. toml++: Debian
# libtomlplusplus-dev.
find_package(tomlplusplus REQUIRED)
add_library(veloce_settings
  src/settings/spec.cpp
  src/settings/controller_kinds.cpp
  src/settings/plant_preset.cpp
)
add_library(veloce::settings ALIAS veloce_settings)
target_link_libraries(veloce_settings PUBLIC veloce::veloce tomlplusplus::tomlplusplus PRIVATE veloce_warnings)

if(VELOCE_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(VELOCE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
