# hri: pushes, safety limits, scenarios, sessions, metrics, logs and plots.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)

# src/ and include/hrisim/hri/ in four homes: scenarios (the file format and what it turns into),
# simulation (plants, pushes, sessions, the live session), reports (recorder, figures) and
# realtime (thread priorities, the idle poller).
file(GLOB_RECURSE HRISIM_HRI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrisim_hri STATIC ${HRISIM_HRI_SOURCES})
target_include_directories(hrisim_hri PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hrisim_hri PUBLIC hrisim_control hrisim_physics PRIVATE yaml-cpp
                      nlohmann_json::nlohmann_json SQLite::SQLite3)
target_compile_options(hrisim_hri PRIVATE ${HRISIM_WARNINGS})

# The .msg text of hrisim's own messages (ros2/hrisim_msgs/msg/, the one description of them) as
# C++ strings, for the definitions a bag stores; re-read when a .msg file changes.
set(HRISIM_MSG_DIR ${PROJECT_SOURCE_DIR}/ros2/hrisim_msgs/msg)
set(_msg_header "// Generated from ros2/hrisim_msgs/msg/*.msg by hri/CMakeLists.txt: do not edit.\n#pragma once\n")
string(APPEND _msg_header "namespace hrisim::hri::msg_text {\n")
foreach(_msg Push PushAck Status SessionInput ControllerReference ControllerStatus)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${HRISIM_MSG_DIR}/${_msg}.msg)
  file(READ ${HRISIM_MSG_DIR}/${_msg}.msg _text)
  string(REGEX REPLACE "\n+$" "" _text "${_text}")
  string(APPEND _msg_header "inline constexpr const char* k${_msg} = R\"msg(${_text})msg\";\n")
endforeach()
string(APPEND _msg_header "}  // namespace hrisim::hri::msg_text\n")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/hrisim_msg_text.h CONTENT "${_msg_header}"
     @ONLY)
target_include_directories(hrisim_hri PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(hrisim_hri PRIVATE HRISIM_ASSETS_DIR="${HRISIM_ASSETS_DIR}")
