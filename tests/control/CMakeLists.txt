hrisim_add_test(controller_test controller_test.cpp)
target_link_libraries(controller_test PRIVATE hrisim_control)
hrisim_add_test(planner_test planner_test.cpp)
target_link_libraries(planner_test PRIVATE hrisim_control)
hrisim_add_test(robot_model_test robot_model_test.cpp)
target_link_libraries(robot_model_test PRIVATE hrisim_control hrisim_kdl_oracle)
hrisim_add_test(symmetric_eigen_test symmetric_eigen_test.cpp)
target_link_libraries(symmetric_eigen_test PRIVATE hrisim_control)
target_include_directories(symmetric_eigen_test PRIVATE ${PROJECT_SOURCE_DIR}/control/src)
hrisim_add_test(online_reference_test online_reference_test.cpp)
target_link_libraries(online_reference_test PRIVATE hrisim_control)
hrisim_add_test(control_law_test control_law_test.cpp)
target_link_libraries(control_law_test PRIVATE hrisim_control)
# The robot description against the URDF text (tinyxml2), its mesh paths (package://), its errors,
# and the model built from it against reference values of B and g.
hrisim_add_test(robot_description_test robot_description_test.cpp)
target_link_libraries(robot_description_test PRIVATE hrisim_control tinyxml2::tinyxml2)
target_compile_definitions(robot_description_test PRIVATE
                           HRISIM_TESTS_DIR="${PROJECT_SOURCE_DIR}/tests")
# CLIK's damping decision (control/src/clik_damping.h) against the eigenvalues.
hrisim_add_test(clik_damping_test clik_damping_test.cpp)
target_link_libraries(clik_damping_test PRIVATE hrisim_control)
target_include_directories(clik_damping_test PRIVATE ${PROJECT_SOURCE_DIR}/control/src)
