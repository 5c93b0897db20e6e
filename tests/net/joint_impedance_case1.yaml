name: joint_impedance_case1
description: "Case 1's first 2 s (the hold at A, the start of the line, the first push) under the built-in joint impedance with the example controller's gains"
duration: 2.0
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
controller:                         # the example controller's law and default gains, built in
  type: joint_impedance
  K: [400, 400, 150, 150, 20, 20, 5]
  D: [50, 50, 20, 20, 3, 3, 1]
trajectory:
  position: {to: [0.55, 0.3, 0.13], start: 1.0, acceleration: 0.15, duration: 20.0}
scene:
  table: true
  obstacles:                        # on the path: without the pushes the tool hits each of them
    - {name: cone, shape: mesh, file: obstacles/cone.obj, scale: 1.0, position: [0.55, -0.2, 0.0]}
    - {name: middle, shape: box, size: [0.08, 0.08, 0.16], position: [0.55, 0.0, 0.08]}
    - {name: post, shape: cylinder, radius: 0.04, length: 0.2, position: [0.55, 0.17, 0.1]}
pushes:
  - {start: 1.0, duration: 1.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
expect:                             # 2.5 times the measured run (5.86 mm, 1.66 deg)
  max_position_error: 0.0147
  max_orientation_error_deg: 4.15
  max_contact_ticks: 0
