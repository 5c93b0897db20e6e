# Unit, integration and browser tests, and the benchmarks.
find_package(GTest REQUIRED)
find_package(orocos_kdl REQUIRED)
# kdl_parser's own CMake config drags in ament (ROS build tooling); find the library directly.
find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
find_path(KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
find_package(assimp REQUIRED)

# The KDL oracle (test-only): orocos KDL through kdl_parser, from the same URDF.
add_library(hrisim_kdl_oracle STATIC support/kdl_oracle.cpp)
target_include_directories(hrisim_kdl_oracle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support
                           SYSTEM PUBLIC ${orocos_kdl_INCLUDE_DIRS} ${KDL_PARSER_INCLUDE_DIR})
target_link_libraries(hrisim_kdl_oracle PUBLIC hrisim_control ${orocos_kdl_LIBRARIES}
                      ${KDL_PARSER_LIBRARY} urdfdom::urdfdom_model)
target_compile_options(hrisim_kdl_oracle PRIVATE ${HRISIM_WARNINGS})

set(HRISIM_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support)

# The strict rosbag2 reader (test-only): the rules of rosbag2's sources, docs/ROS2.md.
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
add_library(hrisim_rosbag2_strict STATIC support/rosbag2_strict.cpp)
target_include_directories(hrisim_rosbag2_strict PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(hrisim_rosbag2_strict PUBLIC yaml-cpp SQLite::SQLite3)
target_compile_options(hrisim_rosbag2_strict PRIVATE ${HRISIM_WARNINGS})

# hrisim_add_test(name sources...): a GoogleTest executable in build/tests, registered with ctest.
function(hrisim_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${HRISIM_TEST_SUPPORT_DIR})
  target_compile_definitions(${name} PRIVATE HRISIM_ASSETS_DIR="${HRISIM_ASSETS_DIR}"
                             HRISIM_BINARY="$<TARGET_FILE:hrisim>")
  target_compile_options(${name} PRIVATE ${HRISIM_WARNINGS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

# Per-module test folders (each owns its CMakeLists.txt and uses hrisim_add_test).
foreach(module assets control hri physics net render app web fault fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(HRISIM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # One binary for every benchmark: each module adds its own bench/<module>_benchmarks.cpp.
  file(GLOB HRISIM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  add_executable(hrisim_benchmarks ${HRISIM_BENCH_SOURCES})
  target_link_libraries(hrisim_benchmarks PRIVATE hrisim_control hrisim_kdl_oracle
                        benchmark::benchmark_main)
  foreach(lib hrisim_hri hrisim_physics hrisim_render hrisim_scene_adapter hrisim_net_dds)
    if(TARGET ${lib})
      target_link_libraries(hrisim_benchmarks PRIVATE ${lib})
    endif()
  endforeach()
  target_include_directories(hrisim_benchmarks PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support
                             ${PROJECT_SOURCE_DIR}/control/src)
  target_compile_definitions(hrisim_benchmarks PRIVATE HRISIM_ASSETS_DIR="${HRISIM_ASSETS_DIR}")
  target_compile_options(hrisim_benchmarks PRIVATE ${HRISIM_WARNINGS})
endif()
if(HRISIM_BUILD_TESTS)
  find_package(nlohmann_json REQUIRED)
  target_link_libraries(model_command_test PRIVATE nlohmann_json::nlohmann_json)
endif()
