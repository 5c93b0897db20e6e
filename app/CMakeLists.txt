# app: the `hrisim` command; only wiring and argument parsing.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(hrisim_app_commands STATIC
  model_command.cpp
  run_command.cpp
  replay_command.cpp
  video_output.cpp
  arguments.cpp
  demo_command.cpp
  push_command.cpp
  target_command.cpp
  compare_command.cpp
  sweep_command.cpp
  sweep_slurm.cpp
  demo_services.cpp
)
target_include_directories(hrisim_app_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hrisim_app_commands PUBLIC hrisim_control hrisim_hri CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json hrisim_physics hrisim_net_dds hrisim_net_viewer
                              hrisim_render hrisim_scene_adapter)
target_compile_definitions(hrisim_app_commands PRIVATE
                           HRISIM_WEB_ROOT="${PROJECT_SOURCE_DIR}/web_viewer"
                           HRISIM_VERSION="${PROJECT_VERSION}")
target_compile_options(hrisim_app_commands PRIVATE ${HRISIM_WARNINGS})

add_executable(hrisim main.cpp)
target_link_libraries(hrisim PRIVATE hrisim_app_commands)
target_compile_definitions(hrisim PRIVATE HRISIM_VERSION="${PROJECT_VERSION}")
target_compile_options(hrisim PRIVATE ${HRISIM_WARNINGS})
