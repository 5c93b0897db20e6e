# net tests: real Cyclone DDS participants, loopback only, a private domain per executable.
find_package(nlohmann_json REQUIRED)
set(HRISIM_NET_TEST_ENV "CYCLONEDDS_URI=file://${HRISIM_CYCLONEDDS_LOOPBACK}")

add_executable(dds_push_client push_client_helper.cpp)
target_link_libraries(dds_push_client PRIVATE hrisim_net_dds)
target_compile_options(dds_push_client PRIVATE ${HRISIM_WARNINGS})
set_target_properties(dds_push_client PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

add_executable(dds_teleop_client teleop_client_helper.cpp)
target_link_libraries(dds_teleop_client PRIVATE hrisim_net_dds)
target_compile_options(dds_teleop_client PRIVATE ${HRISIM_WARNINGS})
set_target_properties(dds_teleop_client PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

function(hrisim_add_net_test name domain)
  hrisim_add_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hrisim_net_dds hrisim_msgs_types)
  target_compile_definitions(${name} PRIVATE HRISIM_NET_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                             HRISIM_NET_DOMAIN=${domain}
                             HRISIM_PUSH_CLIENT="$<TARGET_FILE:dds_push_client>"
                             HRISIM_TELEOP_CLIENT="$<TARGET_FILE:dds_teleop_client>")
  add_dependencies(${name} hrisim dds_push_client dds_teleop_client)
  # Timing checks (lateness, latency): run them one at a time; label `timing` (the sanitizer run,
  # scripts/run_sanitizer_tests.sh, leaves them out: its slowdown is not the code's).
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${HRISIM_NET_TEST_ENV}"
                       RESOURCE_LOCK hrisim_realtime TIMEOUT 120 LABELS timing)
endfunction()

# The clients' reading of the status, without a participant (no timing: the sanitizer run has it).
hrisim_add_test(status_reading_test status_reading_test.cpp)
target_include_directories(status_reading_test PRIVATE ${PROJECT_SOURCE_DIR}/net/src)
target_link_libraries(status_reading_test PRIVATE hrisim_net_dds hrisim_msgs_types)

# One status: the IDL, the bag's .msg text and the viewer's JSON carry hri::SessionStatus's fields,
# and the bridge's sample serializes to the bag's bytes (no participant, no timing).
hrisim_add_test(status_fields_test status_fields_test.cpp)
target_include_directories(status_fields_test PRIVATE ${PROJECT_SOURCE_DIR}/net/src
                           ${PROJECT_SOURCE_DIR}/net/viewer/src)
target_link_libraries(status_fields_test PRIVATE hrisim_net_dds hrisim_msgs_types hrisim_net_viewer
                      hrisim_hri nlohmann_json::nlohmann_json)
target_compile_definitions(status_fields_test PRIVATE HRISIM_IDL_DIR="${PROJECT_SOURCE_DIR}/net/idl")

# ros2/hrisim_msgs against the IDL, the bag's definitions and the documents (no participant).
hrisim_add_test(msg_package_test msg_package_test.cpp)
target_link_libraries(msg_package_test PRIVATE hrisim_hri hrisim_rosbag2_strict)
target_compile_definitions(msg_package_test PRIVATE HRISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           HRISIM_VERSION="${PROJECT_VERSION}")

hrisim_add_net_test(dds_bridge_test 61 dds_bridge_test.cpp)

find_package(CycloneDDS REQUIRED)
# A ROS 2 node's push (domain 75): a peer process built from a keyless IDL of its own, as
# rmw_cyclonedds makes every topic keyless, moves the arm through the bridge.
idlc_generate(TARGET hrisim_ros2_peer_msgs FILES ros2_peer/Ros2Push.idl DEFAULT_EXTENSIBILITY final)
get_target_property(_ros2_peer_sources hrisim_ros2_peer_msgs INTERFACE_SOURCES)
list(FILTER _ros2_peer_sources INCLUDE REGEX "\\.c$")
set_source_files_properties(${_ros2_peer_sources} PROPERTIES LANGUAGE C GENERATED TRUE)
add_executable(ros2_push_peer ros2_peer/ros2_push_peer.cpp ${_ros2_peer_sources})
add_dependencies(ros2_push_peer hrisim_ros2_peer_msgs_generate)
target_include_directories(ros2_push_peer SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ros2_push_peer PRIVATE CycloneDDS::ddsc)
target_compile_options(ros2_push_peer PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${HRISIM_WARNINGS}>)
set_target_properties(ros2_push_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
hrisim_add_net_test(dds_ros2_peer_test 75 dds_ros2_peer_test.cpp)
target_compile_definitions(dds_ros2_peer_test PRIVATE
                           HRISIM_ROS2_PUSH_PEER="$<TARGET_FILE:ros2_push_peer>")
add_dependencies(dds_ros2_peer_test ros2_push_peer)
hrisim_add_net_test(dds_process_test 62 dds_process_test.cpp)
hrisim_add_net_test(dds_two_hosts_test 63 dds_two_hosts_test.cpp)
hrisim_add_net_test(dds_teleop_test 64 dds_teleop_test.cpp)

# Not registered with ctest: a 60 s soak of rt/hrisim/joint_states (run by hand, see README).
add_executable(joint_states_soak joint_states_soak.cpp)
target_link_libraries(joint_states_soak PRIVATE hrisim_net_dds hrisim_msgs_types)
target_compile_definitions(joint_states_soak PRIVATE
                           HRISIM_NET_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                           HRISIM_CYCLONEDDS_LOOPBACK="${HRISIM_CYCLONEDDS_LOOPBACK}")
target_compile_options(joint_states_soak PRIVATE ${HRISIM_WARNINGS})
set_target_properties(joint_states_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Not registered with ctest: the DDS flood's tick lateness (scripts/dds_flood.sh, docs/PERFORMANCE.md).
add_executable(dds_flood dds_flood.cpp)
target_link_libraries(dds_flood PRIVATE hrisim_net_dds hrisim_msgs_types GTest::gtest)
target_compile_definitions(dds_flood PRIVATE HRISIM_NET_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                           HRISIM_CYCLONEDDS_LOOPBACK="${HRISIM_CYCLONEDDS_LOOPBACK}")
target_compile_options(dds_flood PRIVATE ${HRISIM_WARNINGS})
set_target_properties(dds_flood PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Not registered with ctest: teleoperation latency, circle tracking and tick lateness under a
# target stream (scripts/teleop_stream.sh, docs/PERFORMANCE.md).
add_executable(teleop_stream teleop_stream.cpp)
target_link_libraries(teleop_stream PRIVATE hrisim_net_dds hrisim_msgs_types GTest::gtest)
target_compile_definitions(teleop_stream PRIVATE HRISIM_NET_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_options(teleop_stream PRIVATE ${HRISIM_WARNINGS})
set_target_properties(teleop_stream PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)


# controller.type: external against the example controller and a misbehaving one in other
# processes (domains 65 to 69).
add_executable(external_controller_helper external_controller_helper.cpp)
target_link_libraries(external_controller_helper PRIVATE hrisim_external_client)
target_compile_options(external_controller_helper PRIVATE ${HRISIM_WARNINGS})
set_target_properties(external_controller_helper PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
hrisim_add_net_test(external_controller_test 65 external_controller_test.cpp
                    ${PROJECT_SOURCE_DIR}/tests/hri/counting_allocator.cpp)
find_package(nlohmann_json REQUIRED)
target_include_directories(external_controller_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/tests/fault ${PROJECT_SOURCE_DIR}/tests/hri)
target_link_libraries(external_controller_test PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(external_controller_test PRIVATE
                           HRISIM_EXTERNAL_CONTROLLER="$<TARGET_FILE:hrisim_external_controller>"
                           HRISIM_EXTERNAL_HELPER="$<TARGET_FILE:external_controller_helper>"
                           HRISIM_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-outputs")
add_dependencies(external_controller_test hrisim_external_controller external_controller_helper)
set_tests_properties(external_controller_test PROPERTIES TIMEOUT 300)

# Not registered with ctest: the external law's round trip in real time (docs/PERFORMANCE.md).
add_executable(external_round_trip external_round_trip.cpp)
target_link_libraries(external_round_trip PRIVATE hrisim_net_dds)
target_compile_definitions(external_round_trip PRIVATE
  HRISIM_CYCLONEDDS_LOOPBACK="${HRISIM_CYCLONEDDS_LOOPBACK}"
  HRISIM_EXTERNAL_CONTROLLER="$<TARGET_FILE:hrisim_external_controller>"
  HRISIM_EXTERNAL_SCENARIO="${PROJECT_SOURCE_DIR}/examples/external_controller/case1_external.yaml")
target_compile_options(external_round_trip PRIVATE ${HRISIM_WARNINGS})
add_dependencies(external_round_trip hrisim_external_controller)
set_target_properties(external_round_trip PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# The external law's lock-free mailboxes, without DDS (no label: the sanitizer run has it).
hrisim_add_test(external_mailbox_test external_mailbox_test.cpp)
target_include_directories(external_mailbox_test PRIVATE ${PROJECT_SOURCE_DIR}/net/src)
