# control: the robot model, the paper's controller, planner and inverse kinematics (Eigen + urdfdom only).
add_library(hrisim_control
  src/robot_description.cpp
  src/robot_model.cpp
  src/dynamics.cpp
  src/planner.cpp
  src/controller.cpp
  src/null_space_compliance.cpp
  src/impedance_laws.cpp
  src/symmetric_eigen.cpp
  src/task_analysis.cpp
  src/task_rows.cpp
  src/joint_trajectory.cpp
  src/online_reference.cpp
)
target_include_directories(hrisim_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrisim_control PUBLIC Eigen3::Eigen PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2)
target_compile_options(hrisim_control PRIVATE ${HRISIM_WARNINGS})
