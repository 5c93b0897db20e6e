name: case2
description: "Case study 2 (paper section 5): the same line with K_q = 0: the arm stays wherever it is pushed; pushes lift it over the obstacles and lower it again"
duration: 30.0
control_period: 0.002
physics_substeps: 2
plant: bullet
robot:
  joint_friction: true            # the residue the torque-controlled LWR4 leaves on the link side
  friction_scale: 0.05
  # tool tip at A = (0.55, -0.3, 0.13), orientation alpha_init (docs/CONTROLLER.md, section 10),
  # by 6-D inverse kinematics
  initial_q: [-0.18100, -0.96429, -0.53841, 1.31714, 0.51620, -0.98822, 1.60179]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kp: 150
  Ko: 150
  Dv: [20, 20, 10, 10, 10]
  KI: 10
  Kq: 0
  Dq: 1
  Dlambda: 5
trajectory:
  position: {to: [0.55, 0.3, 0.13], start: 1.0, acceleration: 0.15, duration: 24.0}
scene:
  table: true
  obstacles:                        # on the path: without the pushes the tool hits each of them
    - {name: cone, shape: mesh, file: obstacles/cone.obj, scale: 1.0, position: [0.55, -0.2, 0.0]}
    - {name: middle, shape: box, size: [0.08, 0.08, 0.16], position: [0.55, 0.04, 0.08]}
pushes:                             # up before an obstacle, down after it; the elbow aside in between
  - {start: 2.0, duration: 1.5, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 8.0], profile: half_sine}
  - {start: 8.0, duration: 1.5, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -8.0], profile: half_sine}
  - {start: 11.0, duration: 1.5, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 8.0], profile: half_sine}
  - {start: 13.0, duration: 1.5, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, 5.0, 0.0], profile: half_sine}
  - {start: 17.0, duration: 1.5, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -8.0], profile: half_sine}
  - {start: 22.0, duration: 1.5, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, -5.0, 0.0], profile: half_sine}
  - {start: 26.0, duration: 1.5, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, 10.0, 0.0], profile: half_sine}
expect:
  max_position_error: 0.015         # m (the paper's case 2 result)
  max_orientation_error_deg: 2.0
  min_final_joint_error: 0.05       # rad: with K_q = 0 the arm stays where it was pushed
  max_contact_ticks: 0
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 0.00308
  max_orientation_error_deg: 1.54
  max_final_position_error: 3.28e-05
  max_final_orientation_error_deg: 0.0516
  min_final_joint_error: 0.55
  max_observer_error_rms: 2.78
