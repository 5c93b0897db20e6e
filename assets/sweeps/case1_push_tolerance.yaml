# How hard and when can a person push case 1's elbow sideways before the tool leaves the paper's
# tolerance (20 mm, 3 deg)? Case 1 with its scripted pushes, plus one half-sine push of 1 s on
# link 4 along world y: its peak force against its start, for K_q = 0 and K_q = 5.
# 9 forces x 10 starts x 2 K_q = 180 runs of 26 s each (docs/SWEEP.md).
name: case1_push_tolerance
base: case1
set:
  pushes:
    # case 1's own pushes (they lift the wrist over the obstacles and push the elbow aside)
    - {start: 1.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
    - {start: 6.3, duration: 1.6, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, 6.0, 0.0], profile: half_sine}
    - {start: 8.3, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
    - {start: 13.0, duration: 5.0, link: link_6, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 6.0], profile: ramp}
    - {start: 19.5, duration: 2.5, link: link_4, point: [0.0, 0.0, 0.0], force: [0.0, -6.0, 0.0], profile: half_sine}
    # the push under study, at link 4's centre of mass
    - {start: 2.0, duration: 1.0, link: link_4, point: [0.0, 0.03275, 0.07366], force: [0.0, 0.0, 0.0], profile: half_sine}
  expect:
    max_position_error: 0.02        # m, the paper's case 1 bound
    max_orientation_error_deg: 3.0
    max_contact_ticks: 0            # the tool never touches an obstacle
  regression: {}
parameters:
  - {path: "pushes[5].start", range: {start: 2.0, stop: 20.0, step: 2.0}}
  - {path: "pushes[5].force[1]", range: {start: 0.0, stop: 80.0, step: 10.0}}
  - {path: controller.Kq, values: [0.0, 5.0]}
collect: [max_position_error_m, max_orientation_error_deg, final_joint_error_norm_rad,
          tool_contact_ticks, contact_ticks, max_push_force_n]
figures:
  - {kind: heatmap, figure: max_position_error_m, x: "pushes[5].start", y: "pushes[5].force[1]", by: controller.Kq}
  - {kind: pass, x: "pushes[5].start", y: "pushes[5].force[1]", by: controller.Kq}
  - {kind: line, figure: max_position_error_m, x: "pushes[5].force[1]", by: controller.Kq}
timeout: 120
