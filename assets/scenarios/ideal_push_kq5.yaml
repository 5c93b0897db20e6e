name: ideal_push_kq5
description: "Ideal plant: hold the tool pose, push the elbow for 3 s; with K_q = 5 the arm returns to q_d"
duration: 16.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kq: 5
pushes:
  - {start: 1.0, duration: 3.0, link: link_4, point: [0.0, 0.0, 0.0], force: [3.0, 3.0, -3.0], profile: ramp}
expect:
  max_position_error: 1.0e-3        # m, through the whole push
  max_orientation_error_deg: 0.5
  max_final_joint_error: 1.0e-3     # rad: back at q_d 12 s after the push (the drives make it heavy)
  max_observer_error_rms: 0.2       # N m
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 0.000655
  max_orientation_error_deg: 0.222
  max_final_position_error: 1e-09
  max_final_orientation_error_deg: 1e-06
  max_final_joint_error: 0.000115
  max_observer_error_rms: 0.261
