# Simulation 1 of the paper (Section 4.1, Figs. 4-5), pose A: a joint impedance holds the initial pose
# while a ball sits in front of the tool. Poses A and B start with (almost) the same risk, as in the paper
# (r_+ = 0.0466559 and 0.0466565): the ball's position was solved for it (φ = r³/3, d_C = 0.1 m, the ball's
# radius 0.03 m; only the tool's body is within the buffer). Vary the boundary layer with
#   riskspace sweep scenarios/paper/sim1_pose_a.yaml --set controller.sigma_threshold=0.1,0.001,0.00001 -o DIR
# The NTU arm's parameters are not published: the UR5e (also 6 dof) stands in for it.
name: sim1_pose_a
description: Simulation 1, pose A (initial r_+ = 0.0466559)
robot: ur5e
initial: {q: [0, -pi/2, pi/2, -pi/2, -pi/2, 0]}
duration: 1.5
rates: {control: 20000, command: 200, sensing: 30, log: 1000}
# The paper's Simulation 1 studies the law itself at 100 Hz bandwidth: its accelerations (about 7000
# rad/s²) are no motion a motor delivers, so the robot's limits are off here (the law alone, as the paper
# simulated it; docs/safety.md for what the UR5e's limits make of it).
plant: {type: kinematic, saturate: false}
risk:
  cartesian_buffer: 0.1
  shaping: paper_cubic           # φ(r) = r³/3 as in the paper's simulations
  self_collision: false
  joint_limits: false
controller:
  type: vic
  bandwidth_hz: 100              # "bandwidth 100 Hz", read as ω = 2π·100 rad/s, critically damped
  damping_ratio: 1.0
  sigma_threshold: 0.001
  # ψ and the nominal's gains are not in the paper. Its Fig. 5 has the robot travel between S_B and S_P
  # (σ_thre 1e-3) and chatter (1e-5): that needs a nominal that pulls the arm back into the buffer as hard
  # as the avoidance pushes (here ω = 2π·100 rad/s, the avoidance's bandwidth) and a ψ with a kink at
  # σ_thre (linear) rather than a smooth one. The previous choice (smoothstep, ω = 10 rad/s: the arm
  # settles in the layer without returning) is the variant
  #   --set controller.boundary_layer=smoothstep --set nominal.omega=10   (docs/reproduction.md)
  boundary_layer: linear
  qdot_threshold: 10
nominal:
  type: joint_impedance
  omega: 628.3185                # holds the initial pose, as stiff as the avoidance (2π·100 rad/s)
environment:
  - name: ball
    shape: {type: sphere, radius: 0.03}
    pose: {xyz: [0.491899999963, 0.133300000030, 0.407820947409]}
