# riskspace sidecar for panda_meshes.urdf (Franka Emika Panda without hand, collision geometry meshes only).
#
# The URDF's collision geometry is Franka's STL meshes (package://franka_description/...): riskspace fits one
# capsule to each (docs/robots.md, "Collision meshes"). The meshes are in meshes/ next to this file.
description: Franka Emika Panda, 7 dof, no hand; capsules fitted to Franka's collision meshes
package_path: [meshes]
flange: panda_link8
# The mounting plate (a zero-length cylinder of radius 0.2 on the world link) is not part of the arm: no bodies.
collision:
  panda_mount: []
home: [0, -pi/4, 0, -3*pi/4, 0, pi/2, pi/4]
acceleration_limits:
  panda_joint1: 15
  panda_joint2: 7.5
  panda_joint3: 10
  panda_joint4: 12.5
  panda_joint5: 15
  panda_joint6: 20
  panda_joint7: 20
