# Experiment 2 of the paper (Section 4.3, Fig. 10), the scripted variant: a forearm capsule reaches toward
# the held tool at 0.5 m/s, stays, and withdraws (a quintic path: smooth in position, velocity and
# acceleration). The paper's experiment had a person tracked by a Kinect: experiment2.yaml. This variant
# is the one claim 6 (a continuous acceleration command) is measured on: a recorded person's joints are
# interpolated linearly between frames, so their velocity, and with it the law's damping term, steps at
# every frame whatever the law does. The NTU arm's parameters are not published: the UR5e stands in for it.
name: experiment2_scripted
description: a scripted forearm reaches for the tool, stays, and withdraws
robot: ur5e
initial: {q: home}
duration: 6.0
rates: {control: 20000, command: 200, sensing: 30, log: 200}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.25, joint_buffer_deg: 10, shaping: paper_cubic}   # φ(r) = r³/3 (§4.1)
controller: {type: vic, k_r: 100, b_r: 20, sigma_threshold: 0.01}
nominal:
  type: cartesian_impedance
  k_x: 100
  b_x: 20
  orientation: damping
  orientation_off_while_avoiding: true
environment:
  - name: forearm
    shape: {type: capsule, a: [0, 0, 0], b: [0.25, 0, 0], radius: 0.045}
    pose: {xyz: [1.2, 0.1333, 0.45]}
    motion:
      type: path
      waypoints: [[1.2, 0.1333, 0.45], [0.62, 0.1333, 0.45], [0.62, 0.1333, 0.45], [1.2, 0.1333, 0.45]]
      times: [0.5, 1.7, 3.2, 4.4]
      blend: rest_to_rest
