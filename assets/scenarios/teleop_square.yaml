name: teleop_square
description: "Ideal plant, teleoperation: the tool is sent round a 0.2 m square in the air, turning 45 degrees about the vertical and back, while a push lifts the elbow through the null space"
duration: 13.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]   # tool at (0.627, 0, 0.132), pointing down
task:
  axes: [x, y, z, rx, ry, rz]                          # the whole pose: the elbow stays compliant
teleop:
  limits: {linear_velocity: 0.25, linear_acceleration: 1.0, angular_velocity: 1.0, angular_acceleration: 4.0}
  workspace: {min: [0.2, -0.6, 0.05], max: [0.9, 0.6, 0.9]}
  commands:                                           # targets: position m, orientation w x y z
    - {t: 0.5, position: [0.727, -0.1, 0.132]}
    - {t: 3.0, position: [0.727, 0.1, 0.132], orientation: [-0.00388, -0.38268, 0.92387, -0.00161]}
    - {t: 5.5, position: [0.527, 0.1, 0.132]}
    - {t: 8.0, position: [0.527, -0.1, 0.132], orientation: [-0.0042037, 0.0, 0.9999912, 0.0]}
pushes:
  - {start: 6.0, duration: 1.5, link: link_4, force: [0.0, 0.0, 12.0], profile: half_sine}
expect:
  max_position_error: 1.0e-3        # m, against the generated reference
  max_orientation_error_deg: 1.0
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 0.00143
  max_orientation_error_deg: 0.277
  max_final_position_error: 2.18e-09
  max_final_orientation_error_deg: 1e-06
  max_final_joint_error: 0.000285
  max_observer_error_rms: 0.377
