name: fault_out_of_reach
description: "A 3 m line (the arm reaches about 1.2 m): refused before the run"
duration: 26.0
control_period: 0.002
plant: ideal
robot:
  initial_q: [-0.18100, -0.96429, -0.53841, 1.31714, 0.51620, -0.98822, 1.60179]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kq: 5
trajectory:
  position: {to: [0.55, 2.7, 0.13], start: 1.0, acceleration: 0.15, duration: 20.0}
