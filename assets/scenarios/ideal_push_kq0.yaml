name: ideal_push_kq0
description: "Ideal plant: hold the tool pose, push the elbow for 3 s; with K_q = 0 the arm stays where it was pushed"
duration: 10.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kq: 0
pushes:
  - {start: 1.0, duration: 3.0, link: link_4, point: [0.0, 0.0, 0.0], force: [3.0, 3.0, -3.0], profile: ramp}
expect:
  max_position_error: 1.0e-3
  max_orientation_error_deg: 0.5
  min_final_joint_error: 0.1        # rad: it stays pushed (K_q = 5 returns below 1e-3)
  max_observer_error_rms: 0.2
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 0.000607
  max_orientation_error_deg: 0.232
  max_final_position_error: 2.72e-09
  max_final_orientation_error_deg: 1e-06
  min_final_joint_error: 0.265
  max_observer_error_rms: 0.329
