name: video_clip
description: "Browser video test: 3 s of case 1's arm on the Bullet plant, the tool moving 0.1 m along y while a push acts on the elbow"
duration: 3.0
robot:
  joint_friction: true
  initial_q: [-0.18100, -0.96429, -0.53841, 1.31714, 0.51620, -0.98822, 1.60179]
controller:
  Kq: 5
trajectory:
  position: {delta: [0.0, 0.1, 0.0], start: 0.3, duration: 2.4}
pushes:
  - {start: 0.5, duration: 1.5, link: link_4, force: [0.0, 0.0, 12.0], profile: half_sine}
expect:
  max_position_error: 0.01
