name: ideal_tracking
description: "Ideal plant: track a 0.3 m line at constant height and fixed orientation (x, y, orientation constrained)"
duration: 14.0
control_period: 0.002
physics_substeps: 2
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
trajectory:
  position: {delta: [0.0, 0.3, 0.0], start: 1.0, acceleration: 0.15, duration: 10.0}
expect:
  max_position_error: 1.0e-4        # m; the 2 ms sampled loop leaves ~1e-6 m
  max_orientation_error_deg: 0.01
  max_final_joint_error: 1.0e-3     # rad: q follows q_d
  max_observer_error_rms: 0.05      # N m: no push, gamma stays near zero
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 2.59e-05
  max_orientation_error_deg: 0.000374
  max_final_position_error: 1e-09
  max_final_orientation_error_deg: 1e-06
  max_final_joint_error: 2.26e-05
  max_observer_error_rms: 1e-06
