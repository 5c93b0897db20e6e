# hri tests.
hrisim_add_test(scenario_test scenario_test.cpp)
target_link_libraries(scenario_test PRIVATE hrisim_hri)
hrisim_add_test(sweep_test sweep_test.cpp)
target_link_libraries(sweep_test PRIVATE hrisim_hri)
hrisim_add_test(figures_test figures_test.cpp)
target_link_libraries(figures_test PRIVATE hrisim_hri)
hrisim_add_test(case_studies_test case_studies_test.cpp)
target_link_libraries(case_studies_test PRIVATE hrisim_hri)
hrisim_add_test(push_arbiter_test push_arbiter_test.cpp)
target_link_libraries(push_arbiter_test PRIVATE hrisim_hri)
hrisim_add_test(ideal_plant_test ideal_plant_test.cpp)
target_link_libraries(ideal_plant_test PRIVATE hrisim_hri)
hrisim_add_test(teleop_test teleop_test.cpp)
target_link_libraries(teleop_test PRIVATE hrisim_hri)
hrisim_add_test(replay_test replay_test.cpp)
target_link_libraries(replay_test PRIVATE hrisim_hri)
add_dependencies(replay_test hrisim)  # `hrisim replay` reports a recording that is not exact
# hrisim's bags against the strict rosbag2 reader (schema 4, metadata 6, play order).
hrisim_add_test(bag_format_test bag_format_test.cpp)
target_link_libraries(bag_format_test PRIVATE hrisim_hri hrisim_rosbag2_strict)

# Every shipped scenario through the command line: exit 0 means all of its checks passed.
foreach(scenario ideal_tracking ideal_push_kq5 ideal_push_kq0 ideal_long case1 case2 case3
                 teleop_square)
  add_test(NAME run_${scenario}
           COMMAND hrisim run ${HRISIM_ASSETS_DIR}/scenarios/${scenario}.yaml
                   --out ${CMAKE_BINARY_DIR}/test-outputs/${scenario})
endforeach()

# Spinning threads and a CPU-share measurement: label timing, one at a time.
hrisim_add_test(idle_poller_test idle_poller_test.cpp)
target_link_libraries(idle_poller_test PRIVATE hrisim_hri)
set_tests_properties(idle_poller_test PROPERTIES LABELS timing RESOURCE_LOCK hrisim_realtime)

# Not a test: the platform's wake-up lateness floor for a SCHED_FIFO thread (see its header).
add_executable(wakeup_latency wakeup_latency.cpp)
target_link_libraries(wakeup_latency PRIVATE hrisim_hri)
target_compile_options(wakeup_latency PRIVATE ${HRISIM_WARNINGS})
set_target_properties(wakeup_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# Touches on both plants, held and during case 1's motion (HRISIM_TOUCH_TABLE=FILE writes a table).
hrisim_add_test(touch_test touch_test.cpp)
target_link_libraries(touch_test PRIVATE hrisim_hri)
# 1728 closed-loop runs (about 3 minutes): left out of the sanitizer build's run.
set_tests_properties(touch_test PROPERTIES LABELS long)

# Scenario changes and resets built off the sim thread, under pushes and readers.
hrisim_add_test(live_session_test live_session_test.cpp)
target_link_libraries(live_session_test PRIVATE hrisim_hri)

# 1000 scenario changes and resets while four threads push, pick and read snapshots (also run
# under ThreadSanitizer by scripts/run_tsan_tests.sh); and the sim thread's heap allocations and
# frees, counted by the replaced operator new and malloc of counting_allocator.cpp.
hrisim_add_test(live_session_stress_test live_session_stress_test.cpp counting_allocator.cpp)
target_link_libraries(live_session_stress_test PRIVATE hrisim_hri)

# Live teleoperation: the admission, taking control, an owner that goes, the tool wrench.
hrisim_add_test(live_teleop_test live_teleop_test.cpp)
target_link_libraries(live_teleop_test PRIVATE hrisim_hri)
