# Google Benchmark binaries (Debian's libbenchmark-dev). Speed is measured here, never
# asserted in tests.
find_package(benchmark REQUIRED)

add_executable(bench_controllers bench_controllers.cpp)
target_link_libraries(bench_controllers PRIVATE veloce benchmark::benchmark veloce_warnings)

add_executable(controller_sensitivity controller_sensitivity.cpp)
target_link_libraries(controller_sensitivity PRIVATE veloce veloce_warnings)

add_executable(bench_plant bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE veloce benchmark::benchmark veloce_warnings)

add_executable(solver_statistics solver_statistics.cpp)
target_link_libraries(solver_statistics PRIVATE veloce veloce_warnings)

add_executable(profile_step profile_step.cpp)
target_link_libraries(profile_step PRIVATE veloce veloce_warnings)
