name: demo_hold
description: "Browser test: hold the tool pose over the table on the ideal plant; K_q = 5 brings the arm back after a drag"
duration: 120.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
scene:
  table: true
