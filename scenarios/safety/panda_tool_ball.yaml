# A Panda holds its tool (position and orientation, Cartesian impedance) while a 6 cm ball crosses its
# workspace at 0.6 m/s, passing between the elbow and the hand. Franka's published limits (acceleration
# 7.5-20 rad/s², velocity 2.175-2.61 rad/s, torque 87/12 N m). The ball is tracked at 100 Hz (a motion
# capture system): the arm gives way by the avoidance's full demand within these limits and keeps 4 cm. At
# 30 Hz (a depth camera, --set rates.sensing=30) the ball is up to 2 cm further than the controller sees
# it, and the arm is hit; with --set controller.saturation=uniform (the earlier uniform scaling) it is
# grazed at 100 Hz too (docs/safety.md).
name: panda_tool_ball
description: a Panda holding its tool while a ball crosses its workspace
robot: panda
initial: {q: home}
duration: 4.0
rates: {control: 20000, command: 200, sensing: 100, log: 200}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.2}
controller: {type: vic, k_r: 100, b_r: 20, sigma_threshold: 0.01}
nominal:
  type: cartesian_impedance
  k_x: 100
  b_x: 20
  orientation: pose
  k_w: 100
  b_w: 20
environment:
  - name: ball
    shape: {type: sphere, radius: 0.03}
    pose: {xyz: [0.15, 0.8, 0.55]}
    motion:
      type: path
      waypoints: [[0.15, 0.8, 0.55], [0.15, -0.8, 0.55]]
      times: [0.3, 3.0]
      blend: spline
