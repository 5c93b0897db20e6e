# Fault injection: the live demo without EGL, a viewer that stops reading, a stopped DDS
# client, a full output folder, out-of-reach and near-singular scenarios. The demo tests start
# `hrisim demo` processes and measure timing: LABELS timing, one at a time (RESOURCE_LOCK).
find_package(nlohmann_json REQUIRED)

set(HRISIM_FAULT_TEST_ENV "CYCLONEDDS_URI=file://${HRISIM_CYCLONEDDS_LOOPBACK}")

function(hrisim_add_fault_test name)
  hrisim_add_test(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/net)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE HRISIM_FAULT_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                             HRISIM_NET_TEST_DIR="${PROJECT_SOURCE_DIR}/tests/net")
  add_dependencies(${name} hrisim)
endfunction()

# Processes of `hrisim demo` with a viewer port and a DDS domain of their own (71 to 73).
if(TARGET hrisim_web_test_support)
  foreach(test demo_no_egl_test slow_viewer_test dds_stopped_client_test demo_reflex_test)
    hrisim_add_fault_test(${test} ${test}.cpp)
    target_link_libraries(${test} PRIVATE hrisim_web_test_support)
    set_tests_properties(${test} PROPERTIES ENVIRONMENT "${HRISIM_FAULT_TEST_ENV}" LABELS timing
                         RESOURCE_LOCK hrisim_realtime TIMEOUT 180)
  endforeach()
  # `hrisim demo --record` into a tmpfs that fills up (root for mount(2); skipped otherwise).
  find_package(SQLite3 REQUIRED)
  hrisim_add_fault_test(recording_disk_full_test recording_disk_full_test.cpp)
  target_link_libraries(recording_disk_full_test PRIVATE hrisim_web_test_support SQLite::SQLite3)
  set_tests_properties(recording_disk_full_test PROPERTIES ENVIRONMENT "${HRISIM_FAULT_TEST_ENV}"
                       LABELS timing RESOURCE_LOCK hrisim_realtime TIMEOUT 180)
  target_compile_definitions(demo_reflex_test PRIVATE
                             HRISIM_REFLEX_SCENARIO="${PROJECT_SOURCE_DIR}/tests/web/e2e/reflex_test.yaml")
endif()

# `hrisim run` against a tmpfs that fills up (needs root for mount(2); skipped otherwise), and
# scenarios out of reach or near a singularity.
hrisim_add_fault_test(disk_full_test disk_full_test.cpp)
set_tests_properties(disk_full_test PROPERTIES TIMEOUT 180)
hrisim_add_fault_test(scenario_fault_test scenario_fault_test.cpp)
set_tests_properties(scenario_fault_test PROPERTIES TIMEOUT 120)
