name: ideal_long
description: "Ideal plant, 20 s: track a 0.3 m line and hold the pose (the speed benchmark of the ideal plant)"
duration: 20.0
control_period: 0.002
# One RK4 step of 2 ms per tick: without contacts or pushes the substep only sets the integration
# error, and ideal_plant_test measures it against two 1 ms substeps over this run.
physics_substeps: 1
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
task:
  axes: [x, y, rx, ry, rz]
trajectory:
  position: {delta: [0.0, 0.3, 0.0], start: 1.0, acceleration: 0.15, duration: 10.0}
expect:
  max_position_error: 1.0e-4        # m; the 2 ms sampled loop leaves ~1e-5 m
  max_orientation_error_deg: 0.01
  max_final_joint_error: 1.0e-3     # rad: q follows q_d
  max_observer_error_rms: 0.05      # N m: no push, gamma stays near zero
regression:                         # 2.5 times this scenario's measured run (hrisim run), to catch what the paper's bounds let through
  max_position_error: 2.59e-05
  max_orientation_error_deg: 0.000374
  max_final_position_error: 1e-09
  max_final_orientation_error_deg: 1e-06
  max_final_joint_error: 1e-06
  max_observer_error_rms: 1e-06
