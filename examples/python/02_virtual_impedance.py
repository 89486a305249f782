"""A robot driver's control loop (twin of 02_virtual_impedance.cpp): the UR5e holds its pose with a joint
impedance while a ball flies at its elbow; the avoidance cycle (the virtual impedance law) keeps the risk on a
critically damped response and the ball never touches the arm. The "robot" is a double integrator, the
"sensor" a script."""
import numpy as np

import riskspace as rs

robot = rs.load_robot("ur5e")
scene = rs.Scene()
scene.add(rs.EnvironmentBody("ball", rs.Sphere(np.zeros(3), 0.05)))

config = rs.AvoidanceConfig()  # the paper's k_r = 100, b_r = 20, sigma_thre = 0.01
config.law = "vic"
config.nominal.kind = "joint_impedance"
config.nominal.joint = rs.JointImpedance.critical(robot.dof, 4.0)
config.control_rate = 1000.0
ctrl = rs.AvoidanceController(robot, scene, rs.RiskOptions(), config)
sensed = rs.SceneState(ctrl.scene)

q, qd = robot.home.copy(), np.zeros(robot.dof)
qd_command = qd.copy()
dt = 1.0 / config.control_rate
closest = np.inf
pose = np.eye(4)
for i in range(3000):
    t = i * dt  # the ball moves from 1 m away towards the elbow at 0.4 m/s
    pose[:3, 3] = [0.4 * t - 1.0, 0.13, 0.62]
    sensed.time = t
    sensed.set_rigid("ball", pose, [0.4, 0.0, 0.0])
    res = ctrl.cycle(q, qd, sensed, q_ref=robot.home)
    if res.status != rs.ControlStatus.ok:
        raise SystemExit(1)
    qd_command = ctrl.integrate_velocity(dt, qd_command)  # within the robot's limits
    qd = qd_command  # the "robot": a double integrator
    q = q + dt * qd
    closest = min(closest, res.risk.min_evaluated_distance)
print(f"closest approach {closest:.3f} m, final region {res.region}")
raise SystemExit(0 if closest > 0 else 1)
