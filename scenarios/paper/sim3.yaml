# Simulation 3 of the paper (Section 4.2, Fig. 7): the virtual impedance law (VIC) against the transpose
# Jacobian (TJ, Eq. 34) and the velocity level (VL, Eq. 35-36) on one scene: the tool tracks a line that
# passes a ball; avoidance first, tracking second. Run the three with
#   riskspace sweep scenarios/paper/sim3.yaml --set controller.type=vic,transpose_jacobian,velocity_level -o DIR
# K_x = 10, B_x = 6.3246 (critically damped), d_C = 34.67 cm, VL with v_0 = 1, d_m = 15 cm, n = 7 as in the
# paper (with n = 7, λ = 0.15 at 19.7 cm, not at 34.67 cm as the paper says: docs/math.md, erratum 7);
# k_r, b_r for VIC and TJ: critically damped at "bandwidth 100 Hz", read as in Simulations 1-2 (ω = 2π·100
# rad/s; the paper states it for its simulations, §4.1). The experiments' k_r = 100, b_r = 20 (used here
# before) and the 100 rad/s reading give the same ordering: docs/reproduction.md shows all three.
# The NTU arm's parameters are not published: the UR5e (also 6 dof) stands in for it.
name: sim3
description: Simulation 3, VIC vs TJ vs VL
robot: ur5e
initial: {q: home}
duration: 5.0
rates: {control: 20000, command: 200, sensing: 30, log: 500}
# The ball starts inside every law's buffer (19.5 cm from the forearm, d_C = 34.67 cm) and each first pushes
# the arm out; the comparison is of the tool passing the ball, so the summary measures from 0.5 s on.
metrics: {from: 0.5}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.3467, shaping: paper_cubic, self_collision: false, joint_limits: false}
controller: {type: vic, bandwidth_hz: 100, damping_ratio: 1.0, sigma_threshold: 0.01, k_x: 10, b_x: 6.3246, v0: 1.0, d_m: 0.15, n: 7}
nominal:
  type: cartesian_impedance
  k_x: 10
  b_x: 6.3246
  orientation: free
  trajectory:
    waypoints: [[0.4919, 0.1333, 0.4879], [0.4919, -0.4667, 0.4879]]
    times: [0.2, 3.2]
    blend: rest_to_rest
environment:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: {xyz: [0.60, -0.17, 0.49]}
