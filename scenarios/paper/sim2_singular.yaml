# Simulation 2a of the paper (Section 4.1, Fig. 6a): the avoidance starts with J_r nearly singular and J_φ
# well conditioned, the obstacle near the end effector. The UR5e stands upright and stretched (elbow at 0):
# no joint can move the top of its wrist vertically, and a ball sits 5 cm above that top, 2 mm off the
# vertical, so the risk Jacobian is nearly singular (σ_min 7·10⁻⁴ < σ_thre) while ‖r₊‖ is large (0.053). A
# Cartesian impedance holds the tool where it is (toward the ball). The paper's sequence: it starts in S_B,
# the risk hardly grows, it passes into S_P as the arm leaves the singular pose, is pushed toward small
# ‖r₊‖ and converges in the boundary layer. The earlier scene (a ball on the base axis above the
# shoulder, a trap) is sim2_singular_base_axis.yaml.
# The NTU arm's parameters are not published: the UR5e (also 6 dof) stands in for it.
name: sim2_singular
description: Simulation 2a, nearly singular J_r at the start
# The paper's Simulation 2 studies the law itself at a singular (or vanishing) start: its accelerations (up
# to 1.6e7 rad/s² here, docs/reproduction.md) are no motion a motor delivers. So the UR5e's acceleration
# limits are lifted and the command is only scaled uniformly into the velocity limits, as the paper's
# simulations did; with the real limits (drop the robot map and the saturation key) the start is
# limit-bound instead (docs/safety.md).
robot:
  model: ur5e
  acceleration_limits: {shoulder_pan_joint: .inf, shoulder_lift_joint: .inf, elbow_joint: .inf, wrist_1_joint: .inf,
                        wrist_2_joint: .inf, wrist_3_joint: .inf}
initial: {q: [0, -pi/2, 0, -pi/2, 0, 0]}
duration: 2.5
rates: {control: 20000, command: 200, sensing: 30, log: 1000}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.1, shaping: paper_cubic, self_collision: false, joint_limits: false}
controller: {type: vic, saturation: uniform, bandwidth_hz: 100, damping_ratio: 1.0, sigma_threshold: 0.001, boundary_layer: smoothstep, qdot_threshold: 10}
nominal: {type: cartesian_impedance, k_x: 10, b_x: 6.3246, orientation: damping}
environment:
  - name: ball
    shape: {type: sphere, radius: 0.03}
    pose: {xyz: [0.002, 0.1333, 1.204]}
