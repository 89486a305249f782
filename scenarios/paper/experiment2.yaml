# Experiment 2 of the paper (Section 4.3, Fig. 10): a person tries to touch the robot while it holds its
# task, and the robot evades. As in the paper the person is tracked by a Kinect: the demo's Kinect v2
# recording (data/humans/kinect2_reach_toward_sensor.csv, provenance in data/SOURCES.md), placed as in
# scenarios/demo.yaml (the sensor behind the robot, 0.62 m up, looking along +x at the person), reaches
# twice with the right hand up and forward to the tool, which the Cartesian impedance holds at its home
# position. The run is the recording's 1.2 to 9.7 s (the person then steps toward the sensor, through the
# robot's base). The experiments' settings (Section 4.3): d_C = 25 cm, d_J = 10 degrees, k_r = 100,
# b_r = 20, sigma_thre = 0.01. The scripted forearm used before is experiment2_scripted.yaml. The NTU arm's
# parameters are not published: the UR5e (also 6 dof) stands in for it.
name: experiment2
description: a Kinect-recorded person reaches for the held tool twice
robot: ur5e
initial: {q: home}
duration: 8.5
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
  - name: person
    human:
      file: ../../data/humans/kinect2_reach_toward_sensor.csv
      format: kinect2_csv
      sensor: {xyz: [-0.2, -0.2, 0.62], axes: [+y, +z, +x]}
      time_offset: -1.2
      prediction: hold
      inferred: inflate
      inflate_by: 0.05
      timeout: 0.2
