// A robot driver's control loop: the UR5e holds its pose with a joint impedance while a ball flies at its
// elbow; the avoidance cycle (the virtual impedance law) keeps the risk on a critically damped response and
// the ball never touches the arm. Here the "robot" is a double integrator and the "sensor" a script; on a
// real robot those two lines are the robot's state and a tracker's latest frame.
#include <cstdio>
#include <riskspace/avoidance.hpp>
#include <riskspace/robots.hpp>

int main() {
  using namespace riskspace;
  const Model robot = loadRobot("ur5e");
  Scene scene;
  scene.bodies.push_back({"ball", Sphere{Eigen::Vector3d::Zero(), 0.05}, Eigen::Isometry3d::Identity(), false});

  // Set-up (allocates; may throw InputError): the controller, and everything a cycle writes, sized once.
  AvoidanceConfig config;  // the paper's k_r = 100, b_r = 20, σ_thre = 0.01
  config.law = AvoidanceKind::VirtualImpedance;
  config.nominal.kind = NominalTaskParams::Kind::JointImpedance;
  config.nominal.joint = JointImpedance::critical(robot.dof(), 4.0);
  config.control_rate = 1000.0;
  const AvoidanceController ctrl(robot, scene, RiskOptions{}, config);
  AvoidanceWorkspace ws(ctrl);
  SceneState sensed(ctrl.scene());
  const int ball = ctrl.scene().body("ball");  // indices by name, once
  RobotState state(ctrl.dof());
  References refs(ctrl.dof());
  Command cmd(ctrl.dof());
  refs.q = robot.home();  // hold the home pose
  state.q = robot.home();
  Eigen::VectorXd qd_command = state.qd;

  // The loop (allocates nothing, throws nothing).
  const double dt = 1.0 / config.control_rate;
  double closest = 1e9;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * dt;  // the ball moves from 1 m away towards the elbow at 0.4 m/s
    const Eigen::Vector3d ball_at(0.4 * t - 1.0, 0.13, 0.62), ball_velocity(0.4, 0, 0);
    sensed.time = t;
    sensed.setRigid(ball, Eigen::Isometry3d(Eigen::Translation3d(ball_at)), ball_velocity, Eigen::Vector3d::Zero());
    if (cycle(ctrl, ws, state, sensed, refs, cmd) != ControlStatus::Ok) return 1;  // q̈_d (braking if not Ok)
    integrateVelocity(ctrl, cmd, dt, qd_command);  // the velocity command a robot takes, within its limits
    state.qd = qd_command;                          // the "robot": a double integrator
    state.q += dt * state.qd;
    closest = std::min(closest, ws.risk().min_evaluated_distance);
  }
  std::printf("closest approach %.3f m, final region %s\n", closest, regionName(cmd.telemetry.region));
  return closest > 0.0 ? 0 : 1;
}
