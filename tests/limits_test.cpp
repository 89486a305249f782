// Priority-preserving saturation (avoidance.hpp, Saturation::Priority): with bounds that bind, the avoidance
// rows get exactly the impedance's demand whenever that demand alone fits the bounds; every command lies
// within the bounds; joints never pass their position limits; an avoidance that cannot fit is scaled, not
// dropped; q̈_d stays continuous across a pair's activation. The bounds are recomputed here from the
// documented formula (docs/math.md §6), not read from the code under test.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "planar_arm.hpp"
#include "riskspace/avoidance.hpp"
#include "riskspace/format.hpp"
#include "riskspace/robots.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Bounds {
  VectorXd lo, hi, vlo, vhi;
};

double lim(double v) { return std::isfinite(v) && v > 0 ? v : kInf; }

// The speed from which a joint stops within d at deceleration A reached at jerk J: v²/2A + v A/2J = d.
double braking(double A, double J, double d) {
  d = std::max(0.0, d);
  if (!std::isfinite(J)) return std::sqrt(2 * A * d);
  const double c = A * A / (2 * J);
  return std::sqrt(c * c + 2 * A * d) - c;
}

// v_max = min(V, (q_max − q)/T, braking(A, J, q_max − q)), q̈_max = min(A, (v_max − q̇)/T), and the mirror
// image; past a limit or faster than the window: back / decelerating as fast as allowed. (The jerk window
// around the last command comes on top, where it leaves these non-empty.)
Bounds bounds(const Model& m, const VectorXd& q, const VectorXd& qd, double T) {
  const int n = m.dof();
  Bounds b{VectorXd(n), VectorXd(n), VectorXd(n), VectorXd(n)};
  for (int j = 0; j < n; ++j) {
    const double V = lim(m.velocityLimits()[j]), A = lim(m.accelerationLimits()[j]), J = lim(m.jerkLimits()[j]);
    double vhi = V, vlo = -V;
    if (m.hasPositionLimits(j)) {
      const double up = m.upperLimits()[j] - q[j], dn = q[j] - m.lowerLimits()[j];
      vhi = std::min({vhi, up / T, std::isfinite(A) ? braking(A, J, up) : kInf});
      vlo = std::max({vlo, -dn / T, std::isfinite(A) ? -braking(A, J, dn) : -kInf});
      if (vlo > vhi) vlo = vhi = up < 0 ? vlo : vhi;
    }
    double ahi = std::min(A, (vhi - qd[j]) / T), alo = std::max(-A, (vlo - qd[j]) / T);
    if (alo > ahi) alo = ahi = qd[j] > vhi ? alo : ahi;
    b.lo[j] = alo, b.hi[j] = ahi, b.vlo[j] = vlo, b.vhi[j] = vhi;
  }
  return b;
}

bool within(const VectorXd& x, const VectorXd& lo, const VectorXd& hi, double tol = 1e-9) {
  for (Eigen::Index j = 0; j < x.size(); ++j)
    if (x[j] < lo[j] - tol * (1 + std::abs(lo[j])) || x[j] > hi[j] + tol * (1 + std::abs(hi[j]))) return false;
  return true;
}

// A Panda (Franka's acceleration limits) next to a ball at its elbow; a nominal task that asks for far more
// than the motors give.
struct PandaAtABall {
  Model model = loadBuiltinRobot("panda");
  Scene scene;
  PandaAtABall() {
    KinematicsWorkspace kin(model);
    forwardKinematics(model, kin, model.home());
    const Vector3d elbow = kin.links[static_cast<size_t>(model.linkIndex("panda_link4"))].pose.translation();
    scene.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d(Eigen::Translation3d(elbow + Vector3d(0.0, 0.0, 0.38))), false});
  }
  AvoidanceConfig config(Saturation sat, AvoidanceKind law = AvoidanceKind::VirtualImpedance) const {
    AvoidanceConfig c;
    c.law = law;
    c.nominal.joint = JointImpedance::critical(model.dof(), 20.0);
    c.control_rate = 1000;
    c.limits.saturation = sat;
    return c;
  }
};

TEST(Limits, TheAvoidanceGetsExactlyItsDemandWheneverThatAloneFits) {
  // The planar arm (acceleration limits 3 rad/s²) with a ball beside its last link, and a nominal task that
  // asks for far more than that.
  const Model model = test::planarArm(Vector3d(3.0, 3.0, 3.0), Vector3d(3.0, 3.0, 3.0));
  Scene scene;
  scene.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d(Eigen::Translation3d(1.1, 0.22, 0)), false});
  RiskOptions ro;
  ro.joint_limits = false;
  ro.self_collision = false;
  AvoidanceConfig cfg;
  cfg.nominal.joint = JointImpedance::critical(3, 20.0);
  cfg.control_rate = 1000;
  const AvoidanceController prio(model, scene, ro, cfg);
  cfg.limits.saturation = Saturation::Uniform;
  const AvoidanceController unif(model, scene, ro, cfg);
  AvoidanceWorkspace wp(prio), wu(unif);
  SceneState st(prio.scene());
  const int n = 3;
  RobotState state(n);
  References refs(n);
  Command cp(n), cu(n);
  std::mt19937_64 rng(test::seed());
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0, saturating = 0, uniform_misses = 0;
  double worst = 0;
  for (int k = 0; k < test::samples(400); ++k) {
    for (int j = 0; j < n; ++j) {
      state.q[j] = 0.15 * u(rng);
      state.qd[j] = 0.3 * u(rng);
      refs.q[j] = 1.5 * u(rng);  // far: q̈_o of hundreds of rad/s²
    }
    ASSERT_EQ(cycle(prio, wp, state, st, refs, cp), ControlStatus::Ok);
    cycle(unif, wu, state, st, refs, cu);
    const RiskWorkspace& r = wp.risk();
    if (r.m == 0 || cp.telemetry.region != Region::Protected) continue;
    // The impedance's demand: r̈_+ = −b_r ṙ_+ − k_r r_+, i.e. J q̈ = y with y = −b_r ṙ_+ − k_r r_+ − h.
    const MatrixXd J = r.J.topRows(r.m);
    const VectorXd y = -wp.vic.telemetry.b_r * r.rdot_plus.head(r.m) - 100.0 * r.r_plus.head(r.m) - r.h.head(r.m);
    // Does it fit alone? The least-norm solution J⁺y within the bounds is a witness.
    const Bounds b = bounds(model, state.q, state.qd, 1e-3);
    const VectorXd a0 = J.completeOrthogonalDecomposition().solve(y);
    if (!within(a0, b.lo, b.hi)) continue;
    ++checked;
    saturating += cp.telemetry.saturated;
    EXPECT_TRUE(within(cp.qdd, b.lo, b.hi)) << "sample " << k;
    const double residual = (J * cp.qdd - y).norm() / (1 + y.norm());
    worst = std::max(worst, residual);
    EXPECT_LT(residual, 1e-8) << "sample " << k << ": the avoidance rows did not get their demand";
    uniform_misses += (J * cu.qdd - y).norm() / (1 + y.norm()) > 1e-3;
  }
  std::printf("[ limits   ] %d states in S_P whose avoidance alone fits (%d saturating): worst |J q'' - y| %.2e (relative); "
              "uniform scaling misses the demand in %d of them\n",
              checked, saturating, worst, uniform_misses);
  EXPECT_GE(checked, 20);
  EXPECT_GE(saturating, 10);       // the bounds did bind
  EXPECT_GE(uniform_misses, 10);   // and scaling everything down would have given up the avoidance
}

TEST(Limits, EveryCommandLiesWithinTheBounds) {
  const PandaAtABall s;
  std::mt19937_64 rng(test::seed() + 1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const AvoidanceKind law : {AvoidanceKind::VirtualImpedance, AvoidanceKind::TransposeJacobian, AvoidanceKind::VelocityLevel,
                                  AvoidanceKind::None}) {
    AvoidanceConfig cfg = s.config(Saturation::Priority, law);
    cfg.nominal.kind = NominalTaskParams::Kind::CartesianImpedance;
    cfg.nominal.cartesian.k_x = 400.0;
    const AvoidanceController ctrl(s.model, s.scene, RiskOptions{}, cfg);
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    RobotState state(7);
    References refs(7);
    Command cmd(7);
    int n = 0, saturated = 0;
    for (int k = 0; k < test::samples(300); ++k) {
      for (int j = 0; j < 7; ++j) {
        const double lo = s.model.lowerLimits()[j], hi = s.model.upperLimits()[j];
        // Anywhere in range, sometimes right at or just past a limit, at up to 1.5 times the velocity limit.
        const double w = u(rng);
        state.q[j] = k % 5 == 0 ? (w > 0 ? hi + 0.01 * w : lo + 0.01 * w) : lo + (hi - lo) * (0.5 + 0.5 * w);
        state.qd[j] = 1.5 * s.model.velocityLimits()[j] * u(rng);
      }
      refs.cartesian.position = Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.5 + 0.3 * u(rng));
      cycle(ctrl, ws, state, st, refs, cmd);
      const Bounds b = bounds(s.model, state.q, state.qd, 1e-3);
      ASSERT_TRUE(cmd.qdd.allFinite());
      if (cmd.kind == CommandKind::Velocity)
        EXPECT_TRUE(within(cmd.qd, b.vlo, b.vhi)) << avoidanceKindName(law) << " sample " << k;
      else
        EXPECT_TRUE(within(cmd.qdd, b.lo, b.hi)) << avoidanceKindName(law) << " sample " << k << ": " << cmd.qdd.transpose();
      ++n;
      saturated += cmd.telemetry.saturated;
    }
    std::printf("[ limits   ] %-18s %d random states, %d saturated: every command within the bounds\n", avoidanceKindName(law), n,
                saturated);
    EXPECT_GT(saturated, n / 4);
  }
}

// The planar arm driven at its upper limit (joint 1, ±3 rad) by a nominal task that wants 3.5 rad, with no
// joint-limit risk pairs to help: the hard bounds alone stop it at the limit. Uniform scaling does not.
TEST(Limits, JointsNeverPassTheirPositionLimits) {
  const Model m = test::planarArm(Vector3d(2.0, 2.0, 2.0), Vector3d(5.0, 5.0, 5.0));
  Scene scene;
  RiskOptions ro;
  ro.joint_limits = false;
  double peak[2] = {0, 0};
  for (const Saturation sat : {Saturation::Priority, Saturation::Uniform}) {
    AvoidanceConfig cfg;
    cfg.nominal.joint = JointImpedance::critical(3, 4.0);
    cfg.control_rate = 1000;
    cfg.limits.saturation = sat;
    const AvoidanceController ctrl(m, scene, ro, cfg);
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    RobotState state(3);
    References refs(3);
    Command cmd(3);
    state.q = Vector3d(1.0, 0.5, -0.5);
    refs.q = Vector3d(3.5, -1.0, 0.5);
    VectorXd qd_c = state.qd;
    double max_q = -kInf, max_acc = 0;
    for (int k = 0; k < 5000; ++k) {
      cycle(ctrl, ws, state, st, refs, cmd);
      integrateVelocity(ctrl, cmd, 1e-3, qd_c);
      state.qd = qd_c;
      state.q += 1e-3 * qd_c;
      max_q = std::max(max_q, state.q[0]);
      max_acc = std::max(max_acc, cmd.qdd.cwiseAbs().maxCoeff());
      if (sat == Saturation::Priority) {
        ASSERT_LE(state.q[0], 3.0 + 1e-12) << "step " << k;
        ASSERT_LE(cmd.qdd.cwiseAbs().maxCoeff(), 5.0 + 1e-9);
        ASSERT_LE(state.qd.cwiseAbs().maxCoeff(), 2.0 + 1e-9);
      }
    }
    peak[sat == Saturation::Uniform] = max_q;
    std::printf("[ limits   ] %-8s joint 1 peaks at %.4f rad (limit 3), |q''| up to %.2f rad/s^2, ends at %.4f rad\n",
                saturationName(sat), max_q, max_acc, state.q[0]);
  }
  EXPECT_GT(peak[0], 3.0 - 1e-3);  // it does reach the limit (the test is not vacuous)
  EXPECT_GT(peak[1], 3.1);         // uniform scaling lets the task drive it past
}

// The Panda (Franka's jerk limits, 3750-10000 rad/s³) driven hard towards far setpoints with a ball in the
// way: each cycle's q̈ stays within J·dt of the last one wherever that leaves the position, velocity and
// acceleration bounds room, and no joint passes its limit.
TEST(Limits, TheCommandKeepsTheJerkLimits) {
  const PandaAtABall s;
  const double T = 1e-3;
  const AvoidanceController ctrl(s.model, s.scene, RiskOptions{}, s.config(Saturation::Priority));
  AvoidanceWorkspace ws(ctrl);
  SceneState st(ctrl.scene());
  RobotState state(7);
  References refs(7);
  Command cmd(7);
  state.q = s.model.home();
  for (int j = 0; j < 7; ++j) refs.q[j] = j % 2 ? s.model.upperLimits()[j] + 0.3 : s.model.lowerLimits()[j] - 0.3;  // past the limits
  VectorXd qd_c = state.qd, prev = VectorXd::Zero(7);
  const VectorXd& J = s.model.jerkLimits();
  ASSERT_TRUE(J.allFinite());
  long checked = 0, at_jerk = 0, overridden = 0;
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {
    const Bounds b = bounds(s.model, state.q, state.qd, T);
    cycle(ctrl, ws, state, st, refs, cmd);
    for (int j = 0; j < 7; ++j) {
      const double lo = std::max(b.lo[j], prev[j] - J[j] * T), hi = std::min(b.hi[j], prev[j] + J[j] * T);
      if (k == 0 || lo > hi) {  // the first cycle has no last command; an empty window: the hard bounds win
        overridden += k > 0;
        continue;
      }
      ++checked;
      worst = std::max(worst, std::abs(cmd.qdd[j] - prev[j]) / (J[j] * T));
      EXPECT_LE(std::abs(cmd.qdd[j] - prev[j]), J[j] * T * (1 + 1e-9) + 1e-12) << "cycle " << k << " joint " << j;
      at_jerk += std::abs(std::abs(cmd.qdd[j] - prev[j]) - J[j] * T) < 1e-9 * J[j] * T;
    }
    prev = cmd.qdd;
    integrateVelocity(ctrl, cmd, T, qd_c);
    state.qd = qd_c;
    state.q += T * qd_c;
    for (int j = 0; j < 7; ++j) {
      ASSERT_LE(state.q[j], s.model.upperLimits()[j] + 1e-12) << "cycle " << k << " joint " << j;
      ASSERT_GE(state.q[j], s.model.lowerLimits()[j] - 1e-12) << "cycle " << k << " joint " << j;
    }
  }
  std::printf("[ limits   ] jerk: %ld joint-cycles checked, largest change %.3f of J·dt, %ld at the jerk limit, %ld where the "
              "hard bounds overrode it\n", checked, worst, at_jerk, overridden);
  EXPECT_GT(at_jerk, 50);  // the jerk limit did bind
  EXPECT_LE(worst, 1.0 + 1e-9);
}

// A ball thrown at the planar arm faster than its acceleration limits can escape: the avoidance does not fit;
// it is scaled (joints that reach a bound held at it), not dropped, and what is left still pushes the risk
// down.
TEST(Limits, AnAvoidanceThatCannotFitIsScaledNotDropped) {
  const Model m = test::planarArm(Vector3d(3.0, 3.0, 3.0), Vector3d(2.0, 2.0, 2.0));
  Scene scene;
  scene.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d::Identity(), false});
  RiskOptions ro;
  ro.joint_limits = false;
  ro.self_collision = false;
  AvoidanceConfig cfg;
  cfg.nominal.joint = JointImpedance::critical(3, 4.0);
  cfg.control_rate = 1000;
  const AvoidanceController ctrl(m, scene, ro, cfg);
  AvoidanceWorkspace ws(ctrl);
  SceneState st(ctrl.scene());
  RobotState state(3);
  References refs(3);
  Command cmd(3);
  st.setRigid(0, Isometry3d(Eigen::Translation3d(1.0, 0.12, 0)), Vector3d(0, -3.0, 0), Vector3d::Zero());
  ASSERT_EQ(cycle(ctrl, ws, state, st, refs, cmd), ControlStatus::Ok);
  const RiskWorkspace& r = ws.risk();
  ASSERT_GT(r.m, 0);
  const MatrixXd J = r.J.topRows(r.m);
  const VectorXd y = -ws.vic.telemetry.b_r * r.rdot_plus.head(r.m) - 100.0 * r.r_plus.head(r.m) - r.h.head(r.m);
  const VectorXd a0 = J.completeOrthogonalDecomposition().solve(y);
  std::printf("[ limits   ] the avoidance asks %s rad/s^2 (limits 2); kept %.3f of it: q'' = %s\n",
              formatVector(a0.head<3>(), 1).c_str(), cmd.telemetry.avoidance_scale, formatVector(cmd.qdd.head<3>(), 3).c_str());
  EXPECT_GT(a0.cwiseAbs().maxCoeff(), 2.0 * 1.5);  // far beyond the limits
  EXPECT_TRUE(cmd.telemetry.saturated);
  EXPECT_EQ(cmd.telemetry.task_scale, 0.0);
  EXPECT_GT(cmd.telemetry.avoidance_scale, 0.0);
  EXPECT_LT(cmd.telemetry.avoidance_scale, 1.0);
  EXPECT_LE(cmd.qdd.cwiseAbs().maxCoeff(), 2.0 + 1e-12);
  EXPECT_GT(y.dot(J * cmd.qdd), 0.0);  // the risk acceleration it gets points the way the impedance asks
  // Nearly the direction the law asks for: the joints that reach a bound are held there and the rest scaled
  // as little as needed.
  EXPECT_GT(cmd.qdd.normalized().dot(a0.normalized()), 0.95);
}

// A ball approaching the moving arm: the pair activates while the limits bind. A continuous command changes
// per cycle in proportion to the cycle time; a jump does not. So the largest change of q̈_d between two
// cycles around the activation must fall by at least a quarter when the cycle halves.
TEST(Limits, TheCommandStaysContinuousAcrossActivation) {
  const Model m = test::planarArm(Vector3d(3.0, 3.0, 3.0), Vector3d(4.0, 4.0, 4.0));
  Scene scene;
  scene.bodies.push_back({"ball", Sphere{Vector3d::Zero(), 0.05}, Isometry3d::Identity(), false});
  RiskOptions ro;
  ro.joint_limits = false;
  ro.self_collision = false;
  auto largestChange = [&](double rate, long* saturated, double* t_on) {
    AvoidanceConfig cfg;
    cfg.nominal.joint = JointImpedance::critical(3, 6.0);
    cfg.control_rate = rate;
    const AvoidanceController ctrl(m, scene, ro, cfg);
    AvoidanceWorkspace ws(ctrl);
    SceneState st(ctrl.scene());
    RobotState state(3);
    References refs(3);
    Command cmd(3);
    refs.q = Vector3d(0.8, -0.6, 0.4);  // the nominal task saturates the joints on its way there
    VectorXd qd_c = state.qd, prev = VectorXd::Zero(3);
    const double dt = 1.0 / rate;
    double largest = 0;
    *t_on = -1;
    *saturated = 0;
    for (long k = 0; k * dt < 1.0; ++k) {
      const double t = k * dt;
      st.setRigid(0, Isometry3d(Eigen::Translation3d(0.9 - 0.2 * t, 0.55, 0)), Vector3d(-0.2, 0, 0), Vector3d::Zero());
      cycle(ctrl, ws, state, st, refs, cmd);
      if (cmd.telemetry.m > 0 && *t_on < 0) *t_on = t;
      if (k > 0 && *t_on >= 0 && t - *t_on < 0.05) largest = std::max(largest, (cmd.qdd - prev).cwiseAbs().maxCoeff());
      *saturated += cmd.telemetry.saturated && *t_on >= 0 && t - *t_on < 0.05;
      prev = cmd.qdd;
      integrateVelocity(ctrl, cmd, dt, qd_c);
      state.qd = qd_c;
      state.q += dt * qd_c;
    }
    return largest;
  };
  long sat1 = 0, sat2 = 0;
  double on1 = 0, on2 = 0;
  const double d1 = largestChange(1000, &sat1, &on1), d2 = largestChange(2000, &sat2, &on2);
  std::printf("[ limits   ] activation at %.3f s: largest change of q'' per cycle %.4f (1 kHz) -> %.4f (2 kHz) rad/s^2, "
              "%ld / %ld saturated cycles in the 50 ms after\n",
              on1, d1, d2, sat1, sat2);
  ASSERT_GT(on1, 0.0);
  EXPECT_GT(sat1, 10);  // the limits did bind around the activation
  EXPECT_LT(d2, 0.75 * d1);
}

}  // namespace
}  // namespace riskspace
