# The moving half of the tests' touch study as a sweep: case 1's motion and scripted pushes over the
# bare table (a touch that holds the tool down while the path crosses an obstacle steers it into
# that obstacle, whatever the controller does) takes one touch at 6 s on links 3 to 7 (at their
# centres of mass) or on the tool tip: forces of 5, 20 and 50 N along world x, y and z, torques of
# 0.5, 1 and 3 N m about them; step and half-sine profiles, 1 and 3 s long; on the Bullet and the
# ideal plant (case 1's scripted pushes that start before the run ends come along). A run passes when it trips no reflex and the tool is within the paper's case 1
# bounds (20 mm, 3 deg) of its moving reference 2 s after the touch ends.
# 6 places x 18 loads x 2 lengths x 2 profiles x 2 plants = 864 runs (docs/SWEEP.md).
name: touch_study_moving
base: case1
set:
  scene.obstacles: []
  pushes:
    - {start: 1.0, duration: 5.0, link: link_6, point: [0, 0, 0], force: [0, 0, 6], profile: ramp}
    - {start: 6.3, duration: 1.6, link: link_4, point: [0, 0, 0], force: [0, 6, 0], profile: half_sine}
    - {start: 8.3, duration: 5.0, link: link_6, point: [0, 0, 0], force: [0, 0, 6], profile: ramp}
    - {start: 6.0, duration: 1.0, link: link_4, point: [0, 0, 0], force: [0, 0, 0], profile: step}
  expect:
    max_final_position_error: 0.02
    max_final_orientation_error_deg: 3.0
  regression: {}
parameters:
  # where: the link and the point on it (its centre of mass; the tool tip on link 7)
  - {path: "pushes[3].link", group: where,
     values: [link_3, link_4, link_5, link_6, link_7, link_7]}
  - {path: "pushes[3].point", group: where,
     values: [[0, -0.02333, 0.11815], [0, 0.03275, 0.07366], [0, 0.0208, 0.08617],
              [0, -0.00447, -0.00299], [0, 0, -0.01579], [0, 0, 0.12]]}
  # what: a force along one axis or a torque about one
  - {path: "pushes[3].force", group: load,
     values: [[5, 0, 0], [0, 5, 0], [0, 0, 5], [20, 0, 0], [0, 20, 0], [0, 0, 20],
              [50, 0, 0], [0, 50, 0], [0, 0, 50],
              [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
              [0, 0, 0], [0, 0, 0], [0, 0, 0]]}
  - {path: "pushes[3].torque", group: load,
     values: [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
              [0, 0, 0], [0, 0, 0], [0, 0, 0],
              [0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5], [1, 0, 0], [0, 1, 0], [0, 0, 1],
              [3, 0, 0], [0, 3, 0], [0, 0, 3]]}
  # how long: the touch, and the run (2 s to settle after it)
  - {path: "pushes[3].duration", group: length, values: [1.0, 3.0]}
  - {path: duration, group: length, values: [9.0, 11.0]}
  - {path: "pushes[3].profile", values: [step, half_sine]}
  - {path: plant, values: [bullet, ideal]}
collect: [max_position_error_m, max_orientation_error_deg, final_position_error_m,
          final_orientation_error_deg, tool_contact_ticks, contact_ticks, tool_table_contact_ticks,
          max_joint_limit_excess_rad, non_finite_ticks]
figures:
  - {kind: heatmap, figure: max_position_error_m, x: "pushes[3].force", y: "pushes[3].link", by: plant}
  - {kind: pass, x: "pushes[3].force", y: "pushes[3].point", by: plant}
timeout: 120
