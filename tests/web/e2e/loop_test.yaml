name: loop_test
description: "Ideal plant: a 2 s run (a 5 cm move), short enough to watch the viewer finish and restart it"
duration: 2.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
trajectory:
  position: {delta: [0.0, 0.05, 0.0], start: 0.2, acceleration: 0.15, duration: 1.5}
