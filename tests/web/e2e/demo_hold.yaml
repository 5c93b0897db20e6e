name: demo_hold
description: "Browser drag test: hold the tool pose on the ideal plant; K_q = 5 brings the arm back"
duration: 120.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
