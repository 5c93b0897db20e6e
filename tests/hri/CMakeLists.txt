# hri tests.
hrisim_add_test(scenario_test scenario_test.cpp)
target_link_libraries(scenario_test PRIVATE hrisim_hri)
hrisim_add_test(figures_test figures_test.cpp)
target_link_libraries(figures_test PRIVATE hrisim_hri)
