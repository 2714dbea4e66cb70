find_package(GTest REQUIRED)
include(GoogleTest)

add_library(veloce_test_support STATIC support/alloc_counter.cpp)
target_include_directories(veloce_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(veloce_test_support PUBLIC veloce GTest::gtest PRIVATE veloce_warnings)

function(veloce_add_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE veloce veloce_test_support GTest::gtest_main veloce_warnings ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

veloce_add_test(test_support)
veloce_add_test(test_params)
veloce_add_test(test_kinematics)
veloce_add_test(test_dynamics)
veloce_add_test(test_plant)
