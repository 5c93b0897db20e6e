# net/viewer: the viewer server (HTTP, MJPEG, WebSocket, JSON API) on Boost.Beast (header-only;
# only src/viewer_server.cpp and src/viewer_streams.cpp include it, to keep builds fast).
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

add_library(hrisim_net_viewer STATIC src/viewer_server.cpp src/viewer_streams.cpp
            src/viewer_options.cpp src/viewer_core.cpp src/static_files.cpp src/request_json.cpp
            src/state_json.cpp src/viewer_commands.cpp src/viewer_drag.cpp src/plot_history.cpp
            src/peer_table.cpp src/view_geometry.cpp src/viewer_auth.cpp)
target_include_directories(hrisim_net_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(hrisim_net_viewer SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
target_link_libraries(hrisim_net_viewer PUBLIC hrisim_hri hrisim_view Eigen3::Eigen
                      PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(hrisim_net_viewer PRIVATE BOOST_ASIO_NO_DEPRECATED)
target_compile_options(hrisim_net_viewer PRIVATE ${HRISIM_WARNINGS})
