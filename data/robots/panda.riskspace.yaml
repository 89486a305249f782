# riskspace sidecar for panda.urdf (Franka Emika Panda with hand).
#
# The URDF's collision geometry is already primitive: each cylinder with a sphere on each end becomes one
# capsule, so no collision bodies are given here.
description: Franka Emika Panda, 7 dof; fingers locked open
flange: panda_link8          # Franka's flange frame (the Craig DH table's "flange" row)
# The fingers are not controlled by riskspace: lock them fully open (the mimic joint follows).
locked_joints: {panda_finger_joint1: 0.04}
# Franka's "ready" pose.
home: [0, -pi/4, 0, -3*pi/4, 0, pi/2, pi/4]
# Joint acceleration limits from Franka's documentation (control parameters), rad/s^2.
acceleration_limits:
  panda_joint1: 15
  panda_joint2: 7.5
  panda_joint3: 10
  panda_joint4: 12.5
  panda_joint5: 15
  panda_joint6: 20
  panda_joint7: 20
# Joint jerk limits from the same documentation, rad/s^3 (the priority saturation keeps the command's
# change per cycle within them, docs/math.md §6).
jerk_limits:
  panda_joint1: 7500
  panda_joint2: 3750
  panda_joint3: 5000
  panda_joint4: 6250
  panda_joint5: 7500
  panda_joint6: 10000
  panda_joint7: 10000
