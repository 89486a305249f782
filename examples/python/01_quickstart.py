"""Load a robot, compute its kinematics for one state, and use a point Jacobian (twin of 01_quickstart.cpp)."""
import numpy as np

import riskspace as rs

robot = rs.load_robot("ur5e")  # built-in, or a URDF / DH YAML path
kin = rs.Kinematics(robot)  # sized once
q, qd = robot.home, np.full(robot.dof, 0.1)
kin.update(q, qd)  # poses, velocities, bias accelerations
flange = robot.flange
p = kin.position(flange)
J = kin.point_jacobian(flange, p)  # dp/dt = J dq/dt, shape (3, n)
bias = kin.point_bias_acceleration(flange, p)  # p'' = J q'' + bias
print(f"flange at {p} m\nJ =\n{J}\nJdot qdot = {bias}")
mismatch = np.linalg.norm(J @ qd - kin.point_velocity(flange, p))
raise SystemExit(0 if mismatch < 1e-12 else 1)
