name: case3
description: "Case study 3 (paper section 5): the line while the tool turns from alpha_init to alpha_fin, K_q = 5, only the middle obstacle"
duration: 28.0
control_period: 0.002
physics_substeps: 2
plant: bullet
robot:
  joint_friction: true            # the residue the torque-controlled LWR4 leaves on the link side
  friction_scale: 0.05
  # tool tip at A = (0.55, 0.3, 0.13), orientation alpha_init (docs/CONTROLLER.md, section 10),
  # by 6-D inverse kinematics
  initial_q: [-0.13925, -1.49910, 1.52158, 1.30645, -1.49747, -1.55314, -2.70966]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kp: 150
  Ko: 150
  Dv: [20, 20, 10, 10, 10]
  KI: 10
  Kq: 5
  Dq: 1
  Dlambda: 5
trajectory:
  position: {to: [0.55, -0.3, 0.13], start: 1.0, acceleration: 0.15, duration: 20.0}
  orientation: {to: [0.7071, 0.7071, 0.0, 0.0], start: 1.0, acceleration: 0.15, duration: 20.0}
scene:
  table: true
  obstacles:                        # near the middle of the path; the tip and later the wrist pass it
    - {name: middle, shape: box, size: [0.08, 0.08, 0.16], position: [0.55, 0.03, 0.08]}
pushes:                             # the elbow aside, then the wrist held up until it has passed
  - {start: 2.0, duration: 2.0, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, 6.0, 0.0], profile: half_sine}
  - {start: 7.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 11.8, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 16.6, duration: 4.4, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
expect:
  max_position_error: 0.01          # m (the paper's case 3 result)
  max_orientation_error_deg: 4.0
  max_final_joint_error: 0.25       # rad: e_q returns towards zero after the pushes (friction keeps a rest)
  max_contact_ticks: 0
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 0.00224
  max_orientation_error_deg: 1.32
  max_final_position_error: 1.19e-05
  max_final_orientation_error_deg: 0.00486
  max_final_joint_error: 0.375
  max_observer_error_rms: 2.81
