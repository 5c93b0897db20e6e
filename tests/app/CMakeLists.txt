# The hrisim command end to end: `hrisim model` and `hrisim run`, exit codes and messages.
hrisim_add_test(model_command_test model_command_test.cpp)
add_dependencies(model_command_test hrisim)
target_link_libraries(model_command_test PRIVATE hrisim_control)  # the values it prints, checked
hrisim_add_test(run_command_test run_command_test.cpp)
add_dependencies(run_command_test hrisim)
target_compile_definitions(run_command_test PRIVATE HRISIM_TEST_VERSION="${PROJECT_VERSION}")
hrisim_add_test(model_drives_test model_drives_test.cpp)
add_dependencies(model_drives_test hrisim)
target_link_libraries(model_drives_test PRIVATE hrisim_control)
hrisim_add_test(error_types_test error_types_test.cpp)
target_link_libraries(error_types_test PRIVATE hrisim_app_commands hrisim_net_dds hrisim_render)
hrisim_add_test(compare_command_test compare_command_test.cpp)
add_dependencies(compare_command_test hrisim hrisim_external_controller)
# Its external runs use DDS domain 98 on loopback.
set_tests_properties(compare_command_test PROPERTIES
                     ENVIRONMENT "CYCLONEDDS_URI=file://${HRISIM_CYCLONEDDS_LOOPBACK}")
# docs/REFERENCE.md's table of limits against the limits headers.
hrisim_add_test(limits_table_test limits_table_test.cpp)
target_link_libraries(limits_table_test PRIVATE hrisim_app_commands hrisim_net_dds hrisim_net_viewer
                      hrisim_render hrisim_msgs_types)
target_include_directories(limits_table_test PRIVATE ${PROJECT_SOURCE_DIR}/net/src)
target_compile_definitions(limits_table_test PRIVATE HRISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# `hrisim sweep` end to end: -j1 against -j2, a killed sweep resumed, --show, timeouts, bad files.
hrisim_add_test(sweep_command_test sweep_command_test.cpp)
add_dependencies(sweep_command_test hrisim)
