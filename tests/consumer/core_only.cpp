// A robot driver's avoidance layer built on riskspace::core alone (no files, no simulator): a planar arm
// made in code, a ball inside its buffer, the avoidance cycle object (virtual impedance law) for a few
// hundred cycles. Exits 0 only
// if every command is finite and the law pushes the arm away: the first command accelerates the arm's
// closest points away from the ball, and the risk ‖r_+‖ falls while the distance grows.
#include <cmath>
#include <cstdio>
#include <string>

#include <riskspace/avoidance.hpp>
#include <riskspace/kinematics.hpp>
#include <riskspace/model.hpp>
#include <riskspace/risk.hpp>
#include <riskspace/scene.hpp>
#include <riskspace/shapes.hpp>

#include "../support/planar_arm.hpp"  // a model built in code (ModelBuilder), as a driver without files would

// The headers need C++20; the exported targets must ask for it (this project does not set a standard).
static_assert(__cplusplus >= 202002L, "riskspace::core did not bring -std=c++20");

namespace {

using namespace riskspace;

int fail(const char* what) {
  std::fprintf(stderr, "core_only: %s\n", what);
  return 1;
}

}  // namespace

int main() {
  const Model arm = test::planarArm(Eigen::Vector3d::Constant(3.0), Eigen::Vector3d::Constant(50.0));
  Scene scene;  // a ball 10 cm from the last link (inside the 25 cm buffer)
  Eigen::Isometry3d at = Eigen::Isometry3d::Identity();
  at.translation() = Eigen::Vector3d(1.0, 0.18, 0.0);
  scene.bodies.push_back({"ball", Sphere{Eigen::Vector3d::Zero(), 0.05}, at, false});
  AvoidanceConfig config;  // the virtual impedance law; no nominal task: the driver's own task is to coast
  config.law = AvoidanceKind::VirtualImpedance;
  config.nominal.kind = NominalTaskParams::Kind::None;
  config.control_rate = 1000.0;
  const AvoidanceController ctrl(arm, scene, RiskOptions{}, config);
  AvoidanceWorkspace ws(ctrl);
  const SceneState sensed(ctrl.scene());  // the ball at rest where the scene puts it
  RobotState state(ctrl.dof());
  const References refs(ctrl.dof());
  Command cmd(ctrl.dof());

  const int n = arm.dof();
  Eigen::VectorXd& q = state.q;
  Eigen::VectorXd& qd = state.qd;
  const Eigen::VectorXd& qdd = cmd.qdd;
  const double dt = 1.0 / config.control_rate;
  double first_risk = 0, first_distance = 0;
  for (int i = 0; i < 300; ++i) {
    if (cycle(ctrl, ws, state, sensed, refs, cmd) != ControlStatus::Ok) return fail("the cycle did not report Ok");
    if (cmd.kind != CommandKind::Acceleration) return fail("the virtual impedance law gave no acceleration command");
    if (!qdd.allFinite()) return fail("non-finite command");
    const RiskWorkspace& risk = ws.risk();
    if (i == 0) {
      if (risk.m == 0) return fail("the ball is inside the buffer but no pair is active");
      first_risk = risk.r_plus.head(risk.m).norm();
      first_distance = risk.min_evaluated_distance;
      // At rest (q̇ = 0) a point's acceleration is J q̈: every active pair's closest point on the arm must
      // accelerate away from the ball (against the normal from the arm to the ball).
      Eigen::Matrix3Xd J(3, n);
      for (int k = 0; k < risk.m; ++k) {
        const int pair = risk.active[static_cast<size_t>(k)];
        const RiskPair& p = ctrl.space().pairs()[static_cast<size_t>(pair)];
        if (p.kind != PairKind::Environment) continue;
        const DistanceResult& g = risk.pairs[static_cast<size_t>(pair)].geometry;
        pointJacobian(arm, risk.kinematics, ctrl.space().robotBodies()[static_cast<size_t>(p.body_a)].link, g.point_a, J);
        const double towards = g.normal.dot(J * qdd);
        std::printf("pair %s: distance %.3f m, closest point accelerates %.3f m/s^2 towards the ball\n", p.name.c_str(),
                    g.distance, towards);
        if (!(towards < 0)) return fail("the command accelerates the arm towards the ball");
      }
    }
    qd += dt * qdd;  // a double-integrator plant
    q += dt * qd;
  }
  const RiskWorkspace& risk = ws.risk();
  const double last_risk = risk.r_plus.head(risk.m).norm();
  std::printf("|r_+| %.4f -> %.4f, distance %.3f -> %.3f m after 300 cycles\n", first_risk, last_risk, first_distance,
              risk.min_evaluated_distance);
  if (!(last_risk < 0.5 * first_risk)) return fail("the risk did not fall");
  if (!(risk.min_evaluated_distance > first_distance)) return fail("the arm did not move away from the ball");
  if (!q.allFinite() || !qd.allFinite()) return fail("non-finite state");
  return 0;
}
