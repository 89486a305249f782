# Simulation 2b of the paper (Section 4.1, Fig. 6b): the avoidance starts with r_+ near 0: a ball at the
# edge of the tool's buffer (r ≈ 0.03), so J = J_φ J_r ≈ 0. A Cartesian impedance holds the tool.
# The NTU arm's parameters are not published: the UR5e (also 6 dof) stands in for it.
name: sim2_edge
description: Simulation 2b, r_+ near 0 at the start
# The paper's Simulation 2 studies the law itself at a singular (or vanishing) start: its accelerations (up
# to 1.6e7 rad/s² here, docs/reproduction.md) are no motion a motor delivers. So the UR5e's acceleration
# limits are lifted and the command is only scaled uniformly into the velocity limits, as the paper's
# simulations did; with the real limits (drop the robot map and the saturation key) the start is
# limit-bound instead (docs/safety.md).
robot:
  model: ur5e
  acceleration_limits: {shoulder_pan_joint: .inf, shoulder_lift_joint: .inf, elbow_joint: .inf, wrist_1_joint: .inf,
                        wrist_2_joint: .inf, wrist_3_joint: .inf}
initial: {q: home}
# 2.5 s: the robot leaves the buffer within 14 ms and the slow Cartesian nominal brings it back into the
# buffer at 1.44 s, where it settles in S_B (the paper's sequence, S_P -> S_BO, converging); a 1.5 s run
# ended inside that return.
duration: 2.5
rates: {control: 20000, command: 200, sensing: 30, log: 1000}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.1, shaping: paper_cubic, self_collision: false, joint_limits: false}
controller: {type: vic, saturation: uniform, bandwidth_hz: 100, damping_ratio: 1.0, sigma_threshold: 0.001, boundary_layer: smoothstep, qdot_threshold: 10}
nominal: {type: cartesian_impedance, k_x: 10, b_x: 6.3246, orientation: damping}
environment:
  - name: ball
    shape: {type: sphere, radius: 0.03}
    pose: {xyz: [0.4919, 0.1333, 0.3580]}
