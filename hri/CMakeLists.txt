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
target_compile_definitions(hrisim_hri PRIVATE HRISIM_ASSETS_DIR="${HRISIM_ASSETS_DIR}")
