# riskspace sidecar for ur5e.urdf (Universal Robots UR5e).
#
# The URDF's collision geometry is STL meshes only, which riskspace does not use: the capsules below
# replace them. Each capsule is written in its link's URDF frame. The URDF frames are DH-aligned: every
# link frame sits on its joint axis with z along the axis, and the links run along -x:
#   upper_arm_link: shoulder (0,0,0) to elbow (-0.425,0,0); the arm tube is offset +0.138 along z
#   forearm_link:   elbow (0,0,0) to wrist 1 (-0.3922,0,0.1333); the forearm tube is offset +0.007 along z
#   wrist_1/2/3:    offsets d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 (UR5e DH table)
# Lengths come from the UR5e's published DH parameters (d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333,
# d5 0.0997, d6 0.0996) and the tube offsets of the ros-industrial model; radii cover the housings seen in
# the UR5e datasheet (base and shoulder/elbow joints about 0.13 m across, wrist joints about 0.09 m,
# forearm tube about 0.08 m) with a few millimetres of margin. They are approximations: a capsule is
# convex and covers its housing, so the robot is slightly larger to riskspace than it is.
description: UR5e, 6 dof; capsules replace the URDF's mesh collision geometry
flange: tool0
home: [0, -pi/2, pi/2, -pi/2, -pi/2, 0]
# Joint acceleration limits, rad/s^2. Universal Robots publishes the UR5e's joint torques (size 3 joints,
# base, shoulder and elbow: 150 N m; size 1 joints, the wrists: 28 N m; the URDF's effort limits) and joint
# speeds (180 deg/s, the URDF's velocity limits), not joint accelerations. These are derived from the
# torques and the mass matrix: with A = (15, 15, 15, 25, 25, 25), |M(q) a + g(q)|_j <= tau_max,j for every
# |a_k| <= A_k, joint by joint, holds at 50000 configurations across the joint ranges with 27 % to spare
# (the unloaded arm, the URDF's inertials; tests/mujoco_plant_test.cpp checks it on MuJoCo's M and g). With
# the rated 5 kg payload at the flange only 0.22 A holds: a scenario with a payload sets its own
# (robot: {model: ur5e, acceleration_limits: {...}}).
acceleration_limits:
  shoulder_pan_joint: 15
  shoulder_lift_joint: 15
  elbow_joint: 15
  wrist_1_joint: 25
  wrist_2_joint: 25
  wrist_3_joint: 25
# Self pairs that cannot collide by the UR5e's design, but whose capsules stay within centimetres of each
# other (the shortest distance over 2000 random configurations is given): checking them would keep the arm
# in the risk space permanently.
disable_collisions:
  - {links: [base_link_inertia, upper_arm_link], reason: "the upper arm passes beside the base (0.138 m offset); closest 3 mm"}
  - {links: [wrist_1_link, wrist_3_link], reason: "the wrist housings sit side by side; closest 13 mm"}
  - {links: [forearm_link, wrist_2_link], reason: "wrist 2 sits at the forearm's end; closest 36 mm"}
collision:
  base_link_inertia:
    # base housing, diameter 0.15 m, from the mounting face to the shoulder motor
    - {type: capsule, a: [0, 0, 0.045], b: [0, 0, 0.075], radius: 0.075, name: base}
  shoulder_link:
    # shoulder-lift motor housing along the lift axis (shoulder frame -y); covers the pan housing below it
    - {type: capsule, a: [0, 0.03, 0], b: [0, -0.10, 0], radius: 0.068, name: shoulder}
  upper_arm_link:
    # upper arm tube, shoulder to elbow, 0.138 m off the DH line along the lift axis
    - {type: capsule, a: [0, 0, 0.138], b: [-0.425, 0, 0.138], radius: 0.06, name: upper_arm_tube}
    # elbow motor housing at the end of the upper arm, along the elbow axis back toward the forearm
    - {type: capsule, a: [-0.425, 0, 0.138], b: [-0.425, 0, 0.04], radius: 0.06, name: elbow}
  forearm_link:
    # forearm tube, elbow to wrist 1, 0.007 m off the DH line
    - {type: capsule, a: [0, 0, 0.007], b: [-0.3922, 0, 0.007], radius: 0.045, name: forearm_tube}
  wrist_1_link:
    # wrist 1 housing along its axis, from the forearm tube (z = -0.127) to the wrist 2 axis (z = 0)
    - {type: capsule, a: [0, 0, -0.09], b: [0, 0, 0], radius: 0.045, name: wrist_1}
  wrist_2_link:
    # wrist 2 housing along its axis, from the wrist 1 axis (z = -0.0997) to its end cap
    - {type: capsule, a: [0, 0, -0.06], b: [0, 0, 0], radius: 0.045, name: wrist_2}
  wrist_3_link:
    # wrist 3 housing, from the wrist 2 axis (z = -0.0996) to the tool flange face (z = 0)
    - {type: capsule, a: [0, 0, -0.08], b: [0, 0, -0.04], radius: 0.042, name: wrist_3}
