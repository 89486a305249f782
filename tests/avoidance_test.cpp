// The avoidance cycle object (avoidance.hpp): it composes the pieces exactly as documented (the same
// numbers as calling them by hand), brakes on stale and bad data, refuses a scene state made for another
// scene, classifies every law's region by the same singular values, keeps commands within the limits, and
// honours hidden bodies. Also the streaming cycle-time quantiles (timing.hpp).
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "mannequin.hpp"
#include "planar_arm.hpp"
#include "riskspace/avoidance.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/timing.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

// The UR5e next to a standing person whose limbs move (several pairs active at home).
struct Ur5eNextToAPerson {
  Model model = loadBuiltinRobot("ur5e");
  Scene scene;
  Ur5eNextToAPerson() {
    Isometry3d person = Isometry3d::Identity();
    person.translation() = Vector3d(0.75, 0.1, -0.3);
    person.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitZ()).toRotationMatrix();
    test::addMannequin(scene, person);
  }
  void place(SceneState& st) const {
    for (size_t b = 0; b < scene.bodies.size(); ++b) {
      const auto& c = std::get<Capsule>(scene.bodies[b].shape);
      st.setEnds(static_cast<int>(b), c.a, c.b, Vector3d(-0.3, 0.05, 0), Vector3d(-0.3, 0.0, 0.1));
    }
  }
  AvoidanceConfig config(AvoidanceKind law, NominalTaskParams::Kind nominal = NominalTaskParams::Kind::JointImpedance) const {
    AvoidanceConfig c;
    c.law = law;
    c.nominal.kind = nominal;
    c.nominal.joint = JointImpedance::critical(model.dof(), 4.0);
    return c;
  }
};

VectorXd velocity(int n, double scale, unsigned seed) {
  std::mt19937_64 rng(seed);
  VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = std::uniform_real_distribution<double>(-scale, scale)(rng);
  return v;
}

TEST(Avoidance, VirtualImpedanceCycleIsEvaluateNominalCommandBitForBit) {
  const Ur5eNextToAPerson s;
  for (const auto nominal : {NominalTaskParams::Kind::JointImpedance, NominalTaskParams::Kind::CartesianImpedance}) {
    AvoidanceConfig cfg = s.config(AvoidanceKind::VirtualImpedance, nominal);
    cfg.nominal.orientation_off_while_avoiding = true;
    cfg.limits.saturate = false;  // the pieces as they are (the limits: limits_test.cpp)
    const AvoidanceController ctrl(s.model, s.scene, RiskOptions{}, cfg);
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    s.place(st);
    RobotState state(6);
    References refs(6);
    Command cmd(6);
    state.q = s.model.home();
    state.qd = velocity(6, 0.4, 7);
    refs.q = s.model.home() + VectorXd::Constant(6, 0.05);
    refs.cartesian.position = Vector3d(0.3, 0.2, 0.5);
    // By hand, with the same pieces.
    const VirtualImpedance vic(RiskSpace(s.model, s.scene), cfg.vic);
    VicWorkspace vws(vic);
    CartesianImpedance cart(s.model, cfg.nominal.cartesian);
    VectorXd qdd_o(6), qdd(6);
    for (int k = 0; k < 5; ++k) {
      ASSERT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok);
      evaluate(vic, vws, state.q, state.qd, st);
      if (nominal == NominalTaskParams::Kind::JointImpedance) {
        cfg.nominal.joint.compute(state.q, state.qd, refs.q, refs.qd, refs.qdd, qdd_o);
      } else {
        cart.setOrientationMode(vws.risk.m > 0 ? OrientationMode::Free : cfg.nominal.cartesian.orientation);
        cart.compute(s.model, vws.risk.kinematics, state.qd, refs.cartesian, qdd_o);
      }
      ASSERT_EQ(command(vic, vws, state.qd, qdd_o, qdd), ControlStatus::Ok);
      ASSERT_GT(vws.risk.m, 0);
      EXPECT_EQ(cmd.kind, CommandKind::Acceleration);
      EXPECT_EQ(cmd.telemetry.m, vws.telemetry.m);
      EXPECT_EQ(cmd.telemetry.sigma_min, vws.telemetry.sigma_min);
      EXPECT_EQ(cmd.telemetry.region, vws.telemetry.region);
      EXPECT_EQ(ws.qdd_nominal, qdd_o);
      EXPECT_FALSE(cmd.telemetry.saturated);
      EXPECT_EQ(cmd.qdd, qdd) << "cycle " << k;
      state.q += 1e-3 * state.qd;
    }
  }
}

TEST(Avoidance, BaselinesAreTheirLawsAndAreClassifiedByTheSameSingularValues) {
  const Ur5eNextToAPerson s;
  for (const AvoidanceKind law : {AvoidanceKind::TransposeJacobian, AvoidanceKind::VelocityLevel, AvoidanceKind::None}) {
    AvoidanceConfig cfg = s.config(law, NominalTaskParams::Kind::CartesianImpedance);
    cfg.control_rate = 1000;
    cfg.limits.saturate = false;  // the laws as they are (the limits: limits_test.cpp)
    const AvoidanceController ctrl(s.model, s.scene, RiskOptions{}, cfg);
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    s.place(st);
    RobotState state(6);
    References refs(6);
    Command cmd(6);
    state.q = s.model.home();
    state.qd = velocity(6, 0.3, 11);
    refs.cartesian.position = Vector3d(0.3, 0.2, 0.5);
    refs.cartesian.velocity = Vector3d(0.1, 0, 0);
    ASSERT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok);
    const RiskWorkspace& risk = ws.risk();
    ASSERT_GT(risk.m, 0);
    // The law by hand.
    const CartesianImpedance& task = ctrl.cartesianTask();
    const Vector3d x = task.toolPosition(risk.kinematics);
    Eigen::Matrix3Xd Jx(3, 6);
    pointJacobian(s.model, risk.kinematics, task.link(), x, Jx);
    VectorXd expect(6);
    if (law == AvoidanceKind::TransposeJacobian) {
      TransposeJacobianWorkspace tws(ctrl.transposeJacobian());
      command(ctrl.transposeJacobian(), tws, risk, Jx, x - refs.cartesian.position,
              task.toolVelocity(risk.kinematics) - refs.cartesian.velocity, expect);
      EXPECT_EQ(cmd.kind, CommandKind::Acceleration);
      EXPECT_EQ(cmd.qdd, expect);
    } else if (law == AvoidanceKind::VelocityLevel) {
      VelocityLevelWorkspace vws(ctrl.velocityLevel());
      command(ctrl.velocityLevel(), vws, risk, Jx, x - refs.cartesian.position, expect);
      EXPECT_EQ(cmd.kind, CommandKind::Velocity);
      EXPECT_EQ(cmd.qd, expect);
      // The acceleration it implies: reached in one control period.
      EXPECT_LT((cmd.qdd - (expect - state.qd) * 1000.0).cwiseAbs().maxCoeff(), 1e-9 * (1 + cmd.qdd.norm()));
    } else {
      EXPECT_EQ(cmd.qdd, ws.qdd_nominal);
    }
    // σ_min of an independent SVD of J; the region by σ_thre.
    const MatrixXd J = risk.J.topRows(risk.m);
    Eigen::JacobiSVD<MatrixXd> svd(J);
    const double smin = svd.singularValues()[std::min(risk.m, 6) - 1];
    EXPECT_NEAR(cmd.telemetry.sigma_min, smin, 1e-12 * (1 + svd.singularValues()[0]));
    EXPECT_EQ(cmd.telemetry.m, risk.m);
    EXPECT_EQ(cmd.telemetry.region, smin >= cfg.vic.sigma_threshold ? Region::Protected : Region::Boundary);
    EXPECT_EQ(cmd.telemetry.in_layer, 0);  // no boundary layer of their own
    EXPECT_DOUBLE_EQ(cmd.telemetry.r_plus_norm, risk.r_plus.head(risk.m).norm());
  }
}

TEST(Avoidance, OutsideTheBufferEveryLawGivesItsTask) {
  const Ur5eNextToAPerson s;
  Scene far;
  far.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d(Eigen::Translation3d(3, 3, 3)), false});
  const AvoidanceController ctrl(s.model, far, RiskOptions{}, s.config(AvoidanceKind::VirtualImpedance));
  AvoidanceWorkspace ws(ctrl);
  SceneState st(ctrl.scene());
  RobotState state(6);
  References refs(6);
  Command cmd(6);
  state.q = s.model.home();
  refs.q = s.model.home() + VectorXd::Constant(6, 0.1);
  ASSERT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok);
  EXPECT_EQ(cmd.telemetry.region, Region::Outside);
  EXPECT_EQ(cmd.telemetry.m, 0);
  EXPECT_FALSE(cmd.telemetry.avoiding);
  EXPECT_EQ(cmd.qdd, ws.qdd_nominal);
  EXPECT_LT((cmd.qdd - 16.0 * VectorXd::Constant(6, 0.1)).norm(), 1e-12);  // K (q_r − q), K = ω² = 16
}

TEST(Avoidance, StaleSceneBrakes) {
  const Ur5eNextToAPerson s;
  for (const AvoidanceKind law : {AvoidanceKind::None, AvoidanceKind::VirtualImpedance, AvoidanceKind::TransposeJacobian,
                                  AvoidanceKind::VelocityLevel}) {
    const AvoidanceController ctrl(s.model, s.scene, RiskOptions{}, s.config(law));
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    s.place(st);
    st.stale = true;
    RobotState state(6);
    References refs(6);
    Command cmd(6);
    state.q = s.model.home();
    state.qd = velocity(6, 0.5, 3);
    EXPECT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok) << avoidanceKindName(law);
    EXPECT_TRUE(cmd.telemetry.stale);
    EXPECT_EQ(cmd.kind, CommandKind::Acceleration);
    EXPECT_LT((cmd.qdd + 10.0 * state.qd).norm(), 1e-12) << avoidanceKindName(law);  // q̈ = −B q̇, B = 10
    EXPECT_GT(cmd.telemetry.m, 0);  // the risk is still evaluated and reported
  }
}

TEST(Avoidance, BadValuesGiveAStatusAndTheBrakingCommand) {
  const Ur5eNextToAPerson s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const AvoidanceKind law : {AvoidanceKind::None, AvoidanceKind::VirtualImpedance, AvoidanceKind::TransposeJacobian,
                                  AvoidanceKind::VelocityLevel}) {
    const AvoidanceController ctrl(s.model, s.scene, RiskOptions{}, s.config(law));
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    s.place(st);
    RobotState state(6);
    References refs(6);
    Command cmd(6);
    state.q = s.model.home();
    state.qd = velocity(6, 0.5, 5);
    const char* name = avoidanceKindName(law);
    // A NaN in a visible body.
    st.bodies[3].p0.x() = nan;
    EXPECT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::NonFiniteScene) << name;
    EXPECT_EQ(cmd.kind, CommandKind::Acceleration);
    EXPECT_LT((cmd.qdd + 10.0 * state.qd).norm(), 1e-12) << name;
    // The same body hidden: its values do not matter.
    st.setVisible(3, false);
    EXPECT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok) << name;
    EXPECT_TRUE(cmd.qdd.allFinite());
    // A NaN velocity: nothing can be braked against, the command is zero.
    state.qd[2] = nan;
    EXPECT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::NonFiniteState) << name;
    EXPECT_EQ(cmd.qdd, VectorXd::Zero(6)) << name;
    state.qd[2] = 0.1;
    // A NaN reference: the nominal is not finite.
    refs.q[1] = nan;
    const ControlStatus bad = cycle(ctrl, ws, state, st, refs, cmd);
    if (law == AvoidanceKind::VirtualImpedance || law == AvoidanceKind::None || law == AvoidanceKind::TransposeJacobian) {
      // (the transpose Jacobian runs the joint impedance nominal as its task term)
      EXPECT_EQ(bad, ControlStatus::NonFiniteNominal) << name;
      EXPECT_LT((cmd.qdd + 10.0 * state.qd).norm(), 1e-12) << name;
    } else {
      EXPECT_EQ(bad, ControlStatus::Ok) << name;  // the velocity level's task term is Cartesian: the joint reference is unused
    }
    EXPECT_TRUE(cmd.qdd.allFinite()) << name;
    refs.q.setZero();
    // A scene state made for another scene.
    Scene other = s.scene;
    other.bodies.pop_back();
    SceneState wrong(other);
    EXPECT_EQ(cycle(ctrl, ws, state, wrong, refs, cmd), ControlStatus::SceneMismatch) << name;
    EXPECT_LT((cmd.qdd + 10.0 * state.qd).norm(), 1e-12) << name;
    Scene renamed = s.scene;
    renamed.bodies[0].name = "someone_else";
    SceneState wrong2(renamed);
    EXPECT_EQ(cycle(ctrl, ws, state, wrong2, refs, cmd), ControlStatus::SceneMismatch) << name;
  }
}

TEST(Avoidance, HiddenBodiesAreNotRisks) {
  const Model m = test::planarArm();
  Scene scene;
  scene.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d::Identity(), false});
  AvoidanceConfig cfg;
  cfg.nominal.joint = JointImpedance::critical(3, 4.0);
  RiskOptions ro;
  ro.self_collision = false;
  ro.joint_limits = false;
  const AvoidanceController ctrl(m, scene, ro, cfg);
  AvoidanceWorkspace ws(ctrl);
  SceneState st(ctrl.scene());
  RobotState state(3);
  References refs(3);
  Command cmd(3);
  const int ball = ctrl.scene().body("ball");
  st.setStill(ball, Isometry3d(Eigen::Translation3d(0.6, 0.0, 0.0)));  // on the second link: penetrating
  cycle(ctrl, ws, state, st, refs, cmd);
  EXPECT_GT(cmd.telemetry.m, 0);
  EXPECT_GT(cmd.telemetry.r_plus_norm, 1.0);
  st.setVisible(ball, false);
  cycle(ctrl, ws, state, st, refs, cmd);
  EXPECT_EQ(cmd.telemetry.m, 0);
  EXPECT_EQ(cmd.telemetry.region, Region::Outside);
  for (const PairState& p : ws.risk().pairs) {
    EXPECT_TRUE(p.hidden);
    EXPECT_FALSE(p.active);
    EXPECT_EQ(p.distance, std::numeric_limits<double>::infinity());
  }
  st.setVisible(ball, true);
  cycle(ctrl, ws, state, st, refs, cmd);
  EXPECT_GT(cmd.telemetry.m, 0);
  EXPECT_THROW(ctrl.scene().body("cube"), InputError);
  try {
    ctrl.scene().body("cube");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ball"), std::string::npos) << e.what();  // says which bodies there are
  }
}

// Uniform saturation (the comparison mode): one factor into the acceleration limits, the integrated
// velocity into the velocity limits. (Priority saturation, the default: limits_test.cpp.)
TEST(Avoidance, UniformSaturationScalesIntoTheLimits) {
  const Model m = test::planarArm(Vector3d(1.0, 1.0, 1.0), Vector3d(2.0, 3.0, 4.0));
  Scene scene;
  scene.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d(Eigen::Translation3d(0.6, 0.12, 0)), false});
  AvoidanceConfig cfg;
  cfg.nominal.joint = JointImpedance::critical(3, 20.0);
  cfg.limits.saturation = Saturation::Uniform;
  const AvoidanceController ctrl(m, scene, RiskOptions{}, cfg);
  AvoidanceWorkspace ws(ctrl);
  SceneState st(ctrl.scene());
  RobotState state(3);
  References refs(3);
  Command cmd(3);
  refs.q = Vector3d(1.0, -1.0, 0.5);  // far: the task asks for large accelerations
  VectorXd qd_c = VectorXd::Zero(3);
  long saturated = 0, vsat = 0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok);
    for (int j = 0; j < 3; ++j) EXPECT_LE(std::abs(cmd.qdd[j]), m.accelerationLimits()[j] * (1 + 1e-12));
    saturated += cmd.telemetry.saturated;
    vsat += integrateVelocity(ctrl, cmd, 1e-3, qd_c);
    for (int j = 0; j < 3; ++j) EXPECT_LE(std::abs(qd_c[j]), 1.0 + 1e-12);
    state.qd = qd_c;
    state.q += 1e-3 * qd_c;
  }
  EXPECT_GT(saturated, 0);
  EXPECT_GT(vsat, 0);
  // Without saturation the same task exceeds them.
  cfg.limits.saturate = false;
  const AvoidanceController free_ctrl(m, scene, RiskOptions{}, cfg);
  AvoidanceWorkspace ws2(free_ctrl);
  state = RobotState(3);
  cycle(free_ctrl, ws2, state, st, refs, cmd);
  EXPECT_FALSE(cmd.telemetry.saturated);
  EXPECT_GT(std::abs(cmd.qdd[0]), 2.0);
}

TEST(Avoidance, BadConfigurationsAreInputErrors) {
  const Ur5eNextToAPerson s;
  AvoidanceConfig c = s.config(AvoidanceKind::VirtualImpedance);
  c.nominal.joint = JointImpedance::critical(5, 4.0);  // one gain short
  EXPECT_THROW(AvoidanceController(s.model, s.scene, RiskOptions{}, c), InputError);
  c = s.config(AvoidanceKind::VirtualImpedance);
  c.control_rate = 0;
  EXPECT_THROW(AvoidanceController(s.model, s.scene, RiskOptions{}, c), InputError);
  c = s.config(AvoidanceKind::VirtualImpedance);
  c.velocity_level.d_m = -1;
  EXPECT_THROW(AvoidanceController(s.model, s.scene, RiskOptions{}, c), InputError);
  c = s.config(AvoidanceKind::VirtualImpedance);
  c.vic.sigma_threshold = 1e-9 * -1;
  try {
    AvoidanceController bad(s.model, s.scene, RiskOptions{}, c);
    ADD_FAILURE() << "a negative sigma_threshold was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("-1e-09"), std::string::npos) << e.what();  // the value as written
  }
}

TEST(LatencyHistogram, QuantilesWithinOnePercentAndExactExtremes) {
  std::mt19937_64 rng(test::seed());
  std::lognormal_distribution<double> d(0.7, 0.6);
  LatencyHistogram h;
  std::vector<double> v;
  for (int i = 0; i < 100000; ++i) {
    const double x = d(rng);
    v.push_back(x);
    h.add(x);
  }
  h.add(std::numeric_limits<double>::quiet_NaN());  // ignored
  h.add(-1.0);                                      // ignored
  ASSERT_EQ(h.count(), 100000);
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(h.max(), sorted.back());
  EXPECT_EQ(h.min(), sorted.front());
  for (double p : {0.0, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const double exact = sorted[std::min(sorted.size() - 1, static_cast<size_t>(p * static_cast<double>(sorted.size())))];
    EXPECT_NEAR(h.quantile(p), exact, 0.006 * exact) << "p = " << p;
  }
  h.clear();
  EXPECT_EQ(h.count(), 0);
  EXPECT_EQ(h.quantile(0.5), 0.0);
  h.add(1e9);  // beyond the top bin: still the exact max
  EXPECT_EQ(h.quantile(0.5), 1e9);
}

}  // namespace
}  // namespace riskspace
