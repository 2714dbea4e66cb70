# GoogleTest suite of the harness, registered with ctest like cpp/tests. Every test runs
# unprivileged: loops run under SCHED_OTHER, refusals are played by fake system calls.
# veloce_test_support (cpp/tests) brings the malloc-interposing allocation counter.
find_package(GTest REQUIRED)
include(GoogleTest)

function(veloce_harness_add_test name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE veloce_harness veloce_test_support GTest::gtest_main veloce_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

veloce_harness_add_test(test_harness_options)
veloce_harness_add_test(test_harness_statistics)
veloce_harness_add_test(test_harness_json)
veloce_harness_add_test(test_harness_dump)
veloce_harness_add_test(test_harness_realtime)
veloce_harness_add_test(test_harness_loop)
veloce_harness_add_test(test_harness_output)
veloce_harness_add_test(test_harness_settings)
veloce_harness_add_test(test_harness_trip)
veloce_harness_add_test(test_harness_time_budget)
veloce_harness_add_test(test_harness_time_scaling)
