name: case1_external
description: "Case study 1 (paper section 5) under a controller in another process over DDS (controller.type external); the example answers with joint impedance; the table without the obstacles"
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
controller:                         # the example controller answers (examples/external_controller)
  type: external
trajectory:
  position: {to: [0.55, 0.3, 0.13], start: 1.0, acceleration: 0.15, duration: 20.0}
scene:                              # case 1's table without its obstacles: joint impedance holds the
  table: true                       # tool at its planned height, where they stand
pushes:                             # lift the wrist over each obstacle; push the elbow aside twice
  - {start: 1.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 6.3, duration: 1.6, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, 6.0, 0.0], profile: half_sine}
  - {start: 8.3, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 13.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
  - {start: 19.5, duration: 2.5, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, -6.0, 0.0], profile: half_sine}
