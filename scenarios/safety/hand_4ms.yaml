# A fast approach: a hand (a forearm capsule, r = 4.5 cm) reaches for the UR5e's elbow at up to 4 m/s
# (a quintic rest-to-rest reach of 0.85 m in 0.4 s, peak speed 4.0 m/s) while the arm holds its home pose,
# and stays there. A reaching hand moves at 1-2 m/s; ISO/TS 15066 assumes 1.6 m/s for a walking person,
# 2 m/s for an arm. The robot has the UR5e's real limits (15 rad/s² shoulder and elbow, 25 wrists, π rad/s).
# With d_C = 25 cm the arm has about 0.1 s from the hand entering the buffer to the hand reaching it: this
# scenario measures what the limits let the robot escape, and is expected to touch when they do not
# (docs/safety.md). hand_2ms.yaml: the same at 2 m/s.
name: hand_4ms
description: a hand reaches for the UR5e's elbow at up to 4 m/s
robot: ur5e
initial: {q: home}
duration: 2.5
rates: {control: 20000, command: 200, sensing: 30, log: 200}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.25}
controller: {type: vic, k_r: 100, b_r: 20, sigma_threshold: 0.01}
nominal: {type: joint_impedance, omega: 4}
environment:
  - name: hand
    shape: {type: capsule, a: [0, 0, 0], b: [0, 0.2, 0], radius: 0.045}
    pose: {xyz: [0.0, 1.0, 0.6]}
    motion:
      type: path
      waypoints: [[0.0, 1.0, 0.6], [0.0, 0.15, 0.6]]
      times: [0.5, 0.9]
      blend: rest_to_rest
