# hri tests.
hrisim_add_test(scenario_test scenario_test.cpp)
target_link_libraries(scenario_test PRIVATE hrisim_hri)
