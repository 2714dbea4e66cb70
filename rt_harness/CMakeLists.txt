# veloce-rt-harness: the real-time loop (issue 5, docs/harness.md). A library, so that the
# tests drive the same options parser, loop, statistics and report as the binary.
add_library(veloce_harness STATIC
  src/options.cpp
  src/fault_injection.cpp
  src/realtime.cpp
  src/system_info.cpp
  src/loop.cpp
  src/histogram.cpp
  src/statistics.cpp
  src/json_writer.cpp
  src/controllers.cpp
  src/scenario.cpp
  src/dump.cpp
  src/report.cpp
  src/harness.cpp
  src/atomic_file.cpp
)
add_library(veloce::harness ALIAS veloce_harness)
target_compile_features(veloce_harness PUBLIC cxx_std_17)
target_include_directories(veloce_harness PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
find_package(Threads REQUIRED)
# The settings reader (cpp/include/veloce/settings/, toml++): the --config files and the
# --controller specs.
target_link_libraries(veloce_harness PUBLIC veloce::veloce veloce::settings Threads::Threads
                      PRIVATE veloce_warnings)

add_executable(veloce-rt-harness main.cpp)
target_link_libraries(veloce-rt-harness PRIVATE veloce_harness veloce_warnings)
# Bind every symbol at start-up: lazy binding would run the dynamic linker inside the
# loop's first cycles.
target_link_options(veloce-rt-harness PRIVATE "LINKER:-z,now")

# scikit-build-core ships the binary inside the package, where veloce_rt.harness looks first.
if(SKBUILD)
  install(TARGETS veloce-rt-harness RUNTIME DESTINATION veloce_rt/bin)
endif()

if(VELOCE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
