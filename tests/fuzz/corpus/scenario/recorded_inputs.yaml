name: recorded_inputs
duration: 3.0
plant: ideal
robot:
  initial_q: [0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0]
inputs:
  - {t: 0.5, push: {id: 4294967297, client: 4294967297, link: link_4, point: [0, 0, 0.02], force: [0, 12, 0], torque: [0, 0, 0], duration: 0.4, profile: step}}
  - {t: 0.6, end_client: 4294967297}
  - {t: 1.0, take_control: true}
  - {t: 1.0, target: {id: 1, position: [0.55, 0.05, 0.35], orientation: [0.0, 1.0, 0.0, 0.0]}}
  - {t: 1.5, twist: {id: 2, linear: [0.0, 0.05, 0.0], angular: [0, 0, 0.1], frame: tool, hold: 0.1}}
  - {t: 2.0, teleop_stop: true}
expect:
  max_position_error: 0.05
