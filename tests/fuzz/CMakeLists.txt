# libFuzzer targets (cmake -DHRISIM_SANITIZE=ON -DHRISIM_FUZZ=ON with clang; scripts/fuzz.sh runs
# them for a while, scripts/run_sanitizer_tests.sh builds them). ctest replays each seed corpus
# (corpus/<target>/, regression inputs included) once: under the sanitizers in that build, and in
# every other build through seed_driver.cpp (no libFuzzer), so the README's test command runs them.
find_package(nlohmann_json REQUIRED)
find_package(Boost 1.74 REQUIRED)

# Coverage feedback from the code under fuzz: the scenario parser, arbiter, teleoperation admission
# and bag reader (hri), the DDS sample conversion and the clients' status reading (net), the
# viewer's HTTP and WebSocket handling (net/viewer), and of control only the URDF reader and the
# online reference's workspace clip (the controller's and the dynamics' arithmetic stays at plain
# sanitizer cost for the tests that share this build).
if(HRISIM_FUZZ)
  foreach(fuzzed hrisim_hri hrisim_net_dds hrisim_net_viewer)
    target_compile_options(${fuzzed} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  set_source_files_properties(
    ${PROJECT_SOURCE_DIR}/control/src/robot_description.cpp
    ${PROJECT_SOURCE_DIR}/control/src/robot_model.cpp
    ${PROJECT_SOURCE_DIR}/control/src/online_reference.cpp
    DIRECTORY ${PROJECT_SOURCE_DIR}/control PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()

if(NOT HRISIM_FUZZ)
  # FuzzedDataProvider.h is a header of clang's (scripts/install_deps.sh installs clang).
  file(GLOB HRISIM_FUZZER_HEADERS /usr/lib/llvm-*/lib/clang/*/include/fuzzer/FuzzedDataProvider.h)
  if(NOT HRISIM_FUZZER_HEADERS)
    message(FATAL_ERROR "fuzzer/FuzzedDataProvider.h not found (clang's; run scripts/install_deps.sh)")
  endif()
  # Only that header: clang's other headers (stddef.h, ...) are not for g++.
  list(GET HRISIM_FUZZER_HEADERS 0 HRISIM_FUZZER_HEADER)
  set(HRISIM_FUZZER_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
  file(MAKE_DIRECTORY ${HRISIM_FUZZER_INCLUDE}/fuzzer)
  file(CREATE_LINK ${HRISIM_FUZZER_HEADER} ${HRISIM_FUZZER_INCLUDE}/fuzzer/FuzzedDataProvider.h
       SYMBOLIC)
endif()

function(hrisim_add_fuzzer name corpus)
  if(HRISIM_FUZZ)
    add_executable(${name} ${ARGN})
    target_compile_options(${name} PRIVATE ${HRISIM_WARNINGS} -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/seed_driver.cpp)
    target_compile_options(${name} PRIVATE ${HRISIM_WARNINGS})
    target_include_directories(${name} SYSTEM PRIVATE ${HRISIM_FUZZER_INCLUDE})
  endif()
  target_compile_definitions(${name} PRIVATE HRISIM_ASSETS_DIR="${HRISIM_ASSETS_DIR}"
                             HRISIM_WEB_ROOT="${PROJECT_SOURCE_DIR}/web_viewer")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}/*)
  add_test(NAME ${name}_seeds COMMAND ${name} ${seeds})
  set_tests_properties(${name}_seeds PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

hrisim_add_fuzzer(fuzz_scenario scenario fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE hrisim_hri)

# The DDS sample conversion is internal to net/ (net/src/dds_samples.h, generated types).
hrisim_add_fuzzer(fuzz_push push fuzz_push.cpp)
target_include_directories(fuzz_push PRIVATE ${PROJECT_SOURCE_DIR}/net/src
                           ${PROJECT_SOURCE_DIR}/net/viewer/src)
target_link_libraries(fuzz_push PRIVATE hrisim_net_dds hrisim_msgs_types hrisim_net_viewer
                      hrisim_hri)

hrisim_add_fuzzer(fuzz_ws ws fuzz_ws.cpp)
target_include_directories(fuzz_ws PRIVATE ${PROJECT_SOURCE_DIR}/net/viewer/src)
target_link_libraries(fuzz_ws PRIVATE hrisim_net_viewer hrisim_hri nlohmann_json::nlohmann_json)

# The whole server over loopback TCP: Beast's parser with the server's limits, the router, the
# static files, the API and the upgrades, exactly as a browser reaches them.
hrisim_add_fuzzer(fuzz_http http fuzz_http.cpp)
target_include_directories(fuzz_http SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
target_link_libraries(fuzz_http PRIVATE hrisim_net_viewer hrisim_hri)

# The bag reader of `hrisim replay`: bag files (metadata.yaml, the database, CDR payloads) and
# live inputs round-tripped through a recording and the scenario it becomes.
find_package(SQLite3 REQUIRED)
hrisim_add_fuzzer(fuzz_bag bag fuzz_bag.cpp)
target_link_libraries(fuzz_bag PRIVATE hrisim_hri SQLite::SQLite3)

# DDS teleoperation samples through the bridge's conversion, the admission and the reference.
hrisim_add_fuzzer(fuzz_teleop teleop fuzz_teleop.cpp)
target_include_directories(fuzz_teleop PRIVATE ${PROJECT_SOURCE_DIR}/net/src)
target_link_libraries(fuzz_teleop PRIVATE hrisim_net_dds hrisim_msgs_types hrisim_hri)

# The clients' reading of rt/hrisim/status (`hrisim push`, `hrisim target`).
hrisim_add_fuzzer(fuzz_status status fuzz_status.cpp)
target_include_directories(fuzz_status PRIVATE ${PROJECT_SOURCE_DIR}/net/src)
target_link_libraries(fuzz_status PRIVATE hrisim_net_dds hrisim_msgs_types)

# URDF text to the robot model.
find_package(console_bridge REQUIRED)
hrisim_add_fuzzer(fuzz_urdf urdf fuzz_urdf.cpp)
target_link_libraries(fuzz_urdf PRIVATE hrisim_control console_bridge::console_bridge)
