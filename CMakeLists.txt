cmake_minimum_required(VERSION 3.18)

# The version lives in pyproject.toml only: scikit-build-core passes it in, a plain
# CMake build (ctest, benchmarks, the harness) reads it from there.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(VELOCE_VERSION "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _veloce_version_line
       REGEX "^version = \"[0-9.]+\"")
  string(REGEX REPLACE "^version = \"([0-9.]+)\"" "\\1" VELOCE_VERSION "${_veloce_version_line}")
endif()

project(veloce_rt VERSION ${VELOCE_VERSION} LANGUAGES CXX)

option(VELOCE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VELOCE_BUILD_PYTHON "Build the pybind11 extension veloce_rt._core" OFF)
option(VELOCE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(VELOCE_BUILD_HARNESS "Build the real-time harness veloce-rt-harness" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)

# Warnings as errors on our own targets only (Eigen comes in as a system include).
add_library(veloce_warnings INTERFACE)
target_compile_options(veloce_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Werror>)

if(VELOCE_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(cpp)

if(VELOCE_BUILD_HARNESS)
  add_subdirectory(rt_harness)
endif()

if(VELOCE_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
