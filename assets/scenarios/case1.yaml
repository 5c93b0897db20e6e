name: case1
description: "Case study 1 (paper section 5): a 0.6 m line at constant height, fixed orientation, K_q = 5; pushes lift the arm over the obstacles through the null space"
duration: 26.0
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
  Kq: 5
  Dq: 1
  Dlambda: 5
trajectory:
  position: {to: [0.55, 0.3, 0.13], start: 1.0, acceleration: 0.15, duration: 20.0}
scene:
  table: true
  obstacles:                        # on the path: without the pushes the tool hits each of them
    - {name: cone, shape: mesh, file: obstacles/cone.obj, scale: 1.0, position: [0.55, -0.2, 0.0]}
    - {name: middle, shape: box, size: [0.08, 0.08, 0.16], position: [0.55, 0.0, 0.08]}
    - {name: post, shape: cylinder, radius: 0.04, length: 0.2, position: [0.55, 0.17, 0.1]}
pushes:                             # lift the wrist over each obstacle; push the elbow aside twice
  - {start: 1.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 6.3, duration: 1.6, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, 6.0, 0.0], profile: half_sine}
  - {start: 8.3, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 13.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 19.5, duration: 2.5, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, -6.0, 0.0], profile: half_sine}
expect:
  max_position_error: 0.02          # m (the paper's case 1 result)
  max_orientation_error_deg: 3.0
  max_final_joint_error: 0.25       # rad: e_q returns towards zero after the pushes (friction keeps a rest)
  max_contact_ticks: 0              # the tool never touches an obstacle
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 0.00309
  max_orientation_error_deg: 1.52
  max_final_position_error: 0.00019
  max_final_orientation_error_deg: 0.0544
  max_final_joint_error: 0.482
  max_observer_error_rms: 2.97
