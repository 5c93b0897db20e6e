# Viewer server tests: C++ against the server, and an end-to-end browser test (Chromium driven
# by playwright-core, skipped when node, npm or chromium is missing).
find_package(libjpeg-turbo CONFIG REQUIRED)
find_package(nlohmann_json REQUIRED)

set(HRISIM_WEB_ROOT ${PROJECT_SOURCE_DIR}/web_viewer)

add_library(hrisim_web_test_support STATIC support/fake_frame_source.cpp support/test_client.cpp)
target_include_directories(hrisim_web_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(hrisim_web_test_support PUBLIC hrisim_net_viewer hrisim_hri
                      PRIVATE libjpeg-turbo::turbojpeg)
target_compile_options(hrisim_web_test_support PRIVATE ${HRISIM_WARNINGS})

hrisim_add_test(viewer_server_test viewer_server_test.cpp viewer_server_clients_test.cpp)
target_link_libraries(viewer_server_test PRIVATE hrisim_web_test_support
                      nlohmann_json::nlohmann_json)
target_compile_definitions(viewer_server_test PRIVATE HRISIM_WEB_ROOT="${HRISIM_WEB_ROOT}")
# Frame-rate checks (30 fps cap, a stalled client), twenty streaming clients and 5 s reply timeouts
# (a scenario change builds a session: seconds under the sanitizers): label `timing`.
set_tests_properties(viewer_server_test PROPERTIES TIMEOUT 120 LABELS timing)

# A released drag jolts the tool no more than the grab, on the elbow and the wrist (case 1's Bullet
# plant in real time, the pointer moved at fixed sim times): label `timing`.
hrisim_add_test(drag_release_test drag_release_test.cpp)
target_link_libraries(drag_release_test PRIVATE hrisim_web_test_support
                      nlohmann_json::nlohmann_json)
target_compile_definitions(drag_release_test PRIVATE HRISIM_WEB_ROOT="${HRISIM_WEB_ROOT}")
set_tests_properties(drag_release_test PROPERTIES TIMEOUT 120 LABELS timing
                     RESOURCE_LOCK hrisim_realtime)

# Unfriendly clients (half-open requests, a slowloris, slow bodies, idle keep-alive connections, a
# request flood, streams per address, 30 stalled readers), from several loopback addresses; the
# deadlines are waited for on the wall clock: label `timing`.
hrisim_add_test(viewer_limits_test viewer_limits_test.cpp)
target_link_libraries(viewer_limits_test PRIVATE hrisim_web_test_support)
target_include_directories(viewer_limits_test PRIVATE ${PROJECT_SOURCE_DIR}/net/viewer/src)
target_compile_definitions(viewer_limits_test PRIVATE HRISIM_WEB_ROOT="${HRISIM_WEB_ROOT}")
set_tests_properties(viewer_limits_test PROPERTIES TIMEOUT 180 LABELS timing)

# The page's time axis ticks (web_viewer/plot_ticks.js) in node, without a browser: a run's 0 s
# is labelled when the axis starts a state period after it. Skipped without node.
add_test(NAME plot_ticks_test
         COMMAND sh -c "command -v node >/dev/null 2>&1 || { echo 'skip: node not found'; exit 77; }; exec node \"$0\" \"$1\""
                 ${CMAKE_CURRENT_SOURCE_DIR}/e2e/plot_ticks_test.js ${HRISIM_WEB_ROOT})
set_tests_properties(plot_ticks_test PROPERTIES TIMEOUT 30 SKIP_RETURN_CODE 77)

# The token: view-only without it, 403 on POSTs, commands with it, 429 after 10 wrong tokens from
# one address while another drives, the comparison and the limiter, `hrisim demo --token` and
# `--no-token` (a demo on DDS domain 97). A live session against the wall clock: label `timing`.
hrisim_add_test(viewer_token_test viewer_token_test.cpp)
target_link_libraries(viewer_token_test PRIVATE hrisim_web_test_support nlohmann_json::nlohmann_json)
target_include_directories(viewer_token_test PRIVATE ${PROJECT_SOURCE_DIR}/net/viewer/src
                           ${PROJECT_SOURCE_DIR}/tests/fault ${PROJECT_SOURCE_DIR}/tests/net)
target_compile_definitions(viewer_token_test PRIVATE HRISIM_WEB_ROOT="${HRISIM_WEB_ROOT}")
add_dependencies(viewer_token_test hrisim)
set_tests_properties(viewer_token_test PROPERTIES TIMEOUT 120 LABELS timing RESOURCE_LOCK
                     hrisim_realtime ENVIRONMENT
                     "CYCLONEDDS_URI=file://${HRISIM_CYCLONEDDS_LOOPBACK}")

add_executable(viewer_e2e_server viewer_e2e_server.cpp)
target_link_libraries(viewer_e2e_server PRIVATE hrisim_web_test_support)
target_compile_definitions(viewer_e2e_server PRIVATE HRISIM_WEB_ROOT="${HRISIM_WEB_ROOT}"
                                                    HRISIM_E2E_DIR="${CMAKE_CURRENT_SOURCE_DIR}/e2e")
target_compile_options(viewer_e2e_server PRIVATE ${HRISIM_WARNINGS})
set_target_properties(viewer_e2e_server PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

add_test(NAME viewer_e2e_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_e2e.sh $<TARGET_FILE:viewer_e2e_server>
                 ${HRISIM_WEB_ROOT} ${CMAKE_BINARY_DIR}/test-outputs ${CMAKE_BINARY_DIR}/web-e2e)
# Both e2e tests measure frame rates, frame age and drag response: label `timing`.
set_tests_properties(viewer_e2e_test PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS timing)

# The live demo with the real renderer: a mouse drag on the elbow in the picture moves link 4.
add_test(NAME demo_drag_e2e_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_e2e.sh $<TARGET_FILE:hrisim>
                 ${HRISIM_WEB_ROOT} ${CMAKE_BINARY_DIR}/test-outputs ${CMAKE_BINARY_DIR}/web-e2e)
set_tests_properties(demo_drag_e2e_test PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS timing
                     ENVIRONMENT "HRISIM_E2E_SCRIPT=demo_drag_e2e.js")

# Teleoperation from the page: Take control, ArrowUp held moves the tool in +x through 20 Hz twists,
# the tool comes to rest, the wrench is shown.
add_test(NAME teleop_e2e_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_e2e.sh $<TARGET_FILE:viewer_e2e_server>
                 ${HRISIM_WEB_ROOT} ${CMAKE_BINARY_DIR}/test-outputs ${CMAKE_BINARY_DIR}/web-e2e)
set_tests_properties(teleop_e2e_test PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS timing
                     ENVIRONMENT "HRISIM_E2E_SCRIPT=teleop_e2e.js")

# The page with a token on the server: view-only without it (banner, controls disabled, nothing
# changes), Pause and Resume with ?token= and after a reload without it (the cookie).
add_test(NAME viewer_token_e2e_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_e2e.sh $<TARGET_FILE:viewer_e2e_server>
                 ${HRISIM_WEB_ROOT} ${CMAKE_BINARY_DIR}/test-outputs ${CMAKE_BINARY_DIR}/web-e2e)
set_tests_properties(viewer_token_e2e_test PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS timing
                     ENVIRONMENT "HRISIM_E2E_SCRIPT=token_e2e.js")

# A ROS 2 bag from `hrisim run --record`, read with sql.js and @foxglove/cdr (npm, pinned in
# e2e/package-lock.json): every message decodes and the joint states equal log.csv; and the bag of a
# short `hrisim demo --record`.
add_test(NAME bag_reader_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_e2e.sh $<TARGET_FILE:hrisim>
                 ${HRISIM_WEB_ROOT} ${CMAKE_BINARY_DIR}/test-outputs ${CMAKE_BINARY_DIR}/web-e2e)
set_tests_properties(bag_reader_test PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 ENVIRONMENT
                     "HRISIM_E2E_SCRIPT=bag_reader.js;CYCLONEDDS_URI=file://${HRISIM_CYCLONEDDS_LOOPBACK}")

# A live demo (Bullet, real renderer) with a page drag, DDS pushes, a DDS twist stream, a pause and
# a reset, recorded; the bag decoded through its own message definitions by npm's
# @foxglove/rosmsg2-serialization; `hrisim replay` bit-identical; its scenario reproduces the
# first recorded session.
if(TARGET dds_teleop_client)
  add_test(NAME record_replay_e2e_test
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/e2e/run_e2e.sh $<TARGET_FILE:hrisim>
                   ${HRISIM_WEB_ROOT} ${CMAKE_BINARY_DIR}/test-outputs ${CMAKE_BINARY_DIR}/web-e2e
                   $<TARGET_FILE:dds_teleop_client>)
  set_tests_properties(record_replay_e2e_test PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77
                       LABELS timing RESOURCE_LOCK hrisim_realtime ENVIRONMENT
                       "HRISIM_E2E_SCRIPT=record_replay_e2e.js;CYCLONEDDS_URI=file://${HRISIM_CYCLONEDDS_LOOPBACK}")
endif()
