# A variant of Simulation 2a (docs/reproduction.md), the scene used before the paper's was built
# (sim2_singular.yaml): a ball just above the shoulder, almost on the base joint's axis. The shoulder's
# closest point can only move sideways to it, so its risk Jacobian stays nearly zero whatever the arm does:
# the arm is trapped at a pair only the base joint can move (σ ≈ 6·10⁻¹⁰, ‖r₊‖ stuck near 0.038, the
# velocity limits saturated for most of the run). A Cartesian impedance holds the tool where it is.
# The NTU arm's parameters are not published: the UR5e (also 6 dof) stands in for it.
name: sim2_singular_base_axis
description: Simulation 2a variant, a ball on the base axis above the shoulder (a trap)
# The paper's Simulation 2 studies the law itself at a singular (or vanishing) start: its accelerations (up
# to 1.6e7 rad/s² here, docs/reproduction.md) are no motion a motor delivers. So the UR5e's acceleration
# limits are lifted and the command is only scaled uniformly into the velocity limits, as the paper's
# simulations did; with the real limits (drop the robot map and the saturation key) the start is
# limit-bound instead (docs/safety.md).
robot:
  model: ur5e
  acceleration_limits: {shoulder_pan_joint: .inf, shoulder_lift_joint: .inf, elbow_joint: .inf, wrist_1_joint: .inf,
                        wrist_2_joint: .inf, wrist_3_joint: .inf}
initial: {q: [0, -0.3, 0.0, -1.2707963, -1.5707963, 0]}
duration: 1.5
rates: {control: 20000, command: 200, sensing: 30, log: 1000}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.1, shaping: paper_cubic, self_collision: false, joint_limits: false}
controller: {type: vic, saturation: uniform, bandwidth_hz: 100, damping_ratio: 1.0, sigma_threshold: 0.001, boundary_layer: smoothstep, qdot_threshold: 10}
nominal: {type: cartesian_impedance, k_x: 10, b_x: 6.3246, orientation: damping}
environment:
  - name: ball
    shape: {type: sphere, radius: 0.03}
    pose: {xyz: [0.004, 0.02, 0.3105]}
