# An external controller for controller.type: external (docs/EXTERNAL_CONTROLLER.md): the DDS
# client (Cyclone DDS's C API, the types of net/idl/) and a joint impedance law on hrisim's robot
# model, built from the URDF that hrisim publishes.
add_library(hrisim_external_client STATIC controller_client.cpp)
target_include_directories(hrisim_external_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hrisim_external_client PUBLIC hrisim_msgs_types hrisim_control)
target_compile_options(hrisim_external_client PRIVATE ${HRISIM_WARNINGS})

add_executable(hrisim_external_controller main.cpp)
target_link_libraries(hrisim_external_controller PRIVATE hrisim_external_client)
target_compile_options(hrisim_external_controller PRIVATE ${HRISIM_WARNINGS})
