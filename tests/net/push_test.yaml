name: net_push_test
description: "Ideal plant holding the tool pose with K_q = 5, no scripted push: for pushes over DDS"
duration: 30.0             # the live session holds the pose past it
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
controller:
  Kq: 5
expect:
  max_position_error: 2.0e-3        # m, through every push of the tests
  max_orientation_error_deg: 1.0   # step pushes (DDS pushes have no ramp): ~0.54 deg at 5.2 N
