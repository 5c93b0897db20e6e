cmake_minimum_required(VERSION 3.22)
project(hrisim VERSION 0.4.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HRISIM_BUILD_TESTS "Build the tests" ON)
option(HRISIM_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(HRISIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets in tests/fuzz (clang only, on top of the sanitizers): every library is built
# with libFuzzer's coverage instrumentation, so one build (scripts/run_sanitizer_tests.sh,
# scripts/fuzz.sh: build-asan) serves both the sanitizer test run and the fuzzers.
option(HRISIM_FUZZ "Build the libFuzzer targets (clang, needs HRISIM_SANITIZE)" OFF)
option(HRISIM_TSAN "Build with ThreadSanitizer (scripts/run_tsan_tests.sh)" OFF)
if(HRISIM_SANITIZE AND HRISIM_TSAN)
  message(FATAL_ERROR "HRISIM_SANITIZE (ASan) and HRISIM_TSAN cannot be combined")
endif()
# The UndefinedBehaviorSanitizer checks beside ASan: all of them by default; CI names a subset
# without the costliest to compile (alignment, null, pointer-overflow, object-size, vptr).
set(HRISIM_UBSAN_CHECKS "undefined" CACHE STRING "UBSan checks of the HRISIM_SANITIZE build")
if(HRISIM_SANITIZE)
  add_compile_options(-fsanitize=address,${HRISIM_UBSAN_CHECKS} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,${HRISIM_UBSAN_CHECKS})
endif()
if(HRISIM_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(HRISIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT HRISIM_SANITIZE)
    message(FATAL_ERROR "HRISIM_FUZZ needs clang (CC=clang CXX=clang++) and HRISIM_SANITIZE=ON")
  endif()
  # libFuzzer's coverage instrumentation goes on the fuzzed libraries only (tests/fuzz/), so that
  # the rest of the sanitizer build compiles and runs at plain ASan + UBSan cost.
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Warnings are errors for our own code; third-party headers come in as system includes.
# -Wno-restrict: GCC 12 reports false positives inside std::string (GCC bug 105329).
set(HRISIM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Werror)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND HRISIM_WARNINGS -Wno-restrict)
endif()
if(HRISIM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC's -Wmaybe-uninitialized reports false positives inside Boost.Beast under the sanitizers.
  list(APPEND HRISIM_WARNINGS -Wno-maybe-uninitialized)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)

set(HRISIM_ASSETS_DIR ${PROJECT_SOURCE_DIR}/assets)

add_subdirectory(view)
add_subdirectory(control)
add_subdirectory(mesh)
add_subdirectory(physics)
add_subdirectory(hri)
add_subdirectory(net)
add_subdirectory(render)
add_subdirectory(scene_adapter)
add_subdirectory(app)
add_subdirectory(examples/external_controller)

if(HRISIM_BUILD_TESTS OR HRISIM_BUILD_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
