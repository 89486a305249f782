// The closed-loop simulator on the kinematic plant: the integration (critically damped joint impedance),
// the three rates (position commands at the command rate, the environment sensed at the sensing rate with a
// zero-order hold), saturation that keeps the command's direction, scripted bodies that appear and
// disappear, the summary's bookkeeping, bad scene values inside the cycle, no allocation in the loop, and
// determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "alloc_counter.hpp"
#include "planar_arm.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

constexpr double kInf = std::numeric_limits<double>::infinity();

using test::planarArm;

// Joint impedance to `setpoint`, no avoidance, no environment, no self or joint-limit pairs.
SimulationConfig config(const Model& m, const VectorXd& q0, const VectorXd& setpoint, double omega) {
  SimulationConfig c;
  c.name = "simulator_test";
  c.model = m;
  c.q0 = q0;
  c.qd0 = VectorXd::Zero(m.dof());
  c.duration = 1.0;
  c.rates.control = 2000;
  c.rates.command = 200;
  c.rates.sensing = 30;
  c.rates.log = 200;
  c.avoidance = AvoidanceKind::None;
  c.nominal.kind = NominalTask::Kind::JointImpedance;
  c.nominal.joint = JointImpedance::critical(m.dof(), omega);
  c.nominal.joint_setpoint = setpoint;
  c.risk.self_collision = false;
  c.risk.joint_limits = false;
  return c;
}

void addSphere(SimulationConfig& c, const std::string& name, const Vector3d& center, double radius, BodyScript script = {}) {
  EnvironmentBody b;
  b.name = name;
  b.shape = Sphere{Vector3d::Zero(), radius};
  b.pose.translation() = center;
  c.scene.bodies.push_back(b);
  c.scripts.push_back(std::move(script));
}

struct Recorder : SimulationObserver {
  std::vector<Sample> samples;
  std::vector<std::vector<PairSample>> pairs;  // one entry per sample when pairs are recorded
  std::vector<PairKind> kinds;                 // of every pair of the risk space
  int finished = 0;
  void onStart(const SimulationConfig&, const RiskSpace& space) override {
    for (const RiskPair& p : space.pairs()) kinds.push_back(p.kind);
  }
  void onSample(const Sample& s) override { samples.push_back(s); }
  void onPairs(const std::vector<PairSample>& p) override { pairs.push_back(p); }
  void onFinish(const SimulationSummary&) override { ++finished; }
};

long every(double fast, double slow) { return std::lround(fast / slow); }

// ---- (a) the integration -------------------------------------------------------------------------------

// q̈ = ω² (q_ref − q) − 2ω q̇ from rest: e(t) = e₀ e^{−ωt} (1 + ωt). The kinematic plant integrates it by
// semi-implicit Euler at the control rate, a first-order method: the error is O(ω dt |e₀|), and halving dt
// halves it. The logged q is the robot's, which is the integrated command at every command instant.
TEST(Simulator, JointImpedanceIsCriticallyDampedAndIntegratedBySemiImplicitEuler) {
  const Model m = planarArm();
  const VectorXd q0 = Vector3d(0.3, -0.2, 0.5), q_ref = Vector3d(-0.1, 0.1, 0.0);
  const VectorXd e0 = q0 - q_ref;
  const double omega = 4.0;
  double err[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    SimulationConfig c = config(m, q0, q_ref, omega);
    c.duration = 2.0;
    c.rates.control = run == 0 ? 2000 : 4000;
    const double dt = 1.0 / c.rates.control;
    Recorder rec;
    const SimulationSummary s = simulate(c, &rec);
    ASSERT_EQ(rec.samples.size(), 401u);  // 2 s at 200 Hz, both ends
    EXPECT_EQ(s.control_cycles, std::lround(c.duration / dt) + 1);
    EXPECT_EQ(s.saturated_cycles, 0);
    EXPECT_EQ(s.nonfinite_commands, 0);
    EXPECT_EQ(s.safety_violations, 0);
    // The same recurrence, step by step.
    const long log_every = every(c.rates.control, c.rates.log);
    VectorXd q = q0, qd = VectorXd::Zero(3);
    double max_replica = 0, max_overshoot = 0;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const Sample& smp = rec.samples[i];
      const double t = static_cast<double>(i) / c.rates.log;
      EXPECT_NEAR(smp.t, t, 1e-12);
      max_replica = std::max(max_replica, (smp.q - q).cwiseAbs().maxCoeff());
      const VectorXd analytic = q_ref + e0 * std::exp(-omega * t) * (1 + omega * t);
      err[run] = std::max(err[run], (smp.q - analytic).cwiseAbs().maxCoeff() / e0.cwiseAbs().maxCoeff());
      // No overshoot: the error never changes sign.
      max_overshoot = std::max(max_overshoot, -((smp.q - q_ref).array() * e0.array().sign()).minCoeff());
      for (long k = 0; k < log_every; ++k) {
        qd += dt * (omega * omega * (q_ref - q) - 2 * omega * qd);
        q += dt * qd;
      }
    }
    std::printf("[ impedance] control %.0f Hz: max |q - replica| %.2e rad, max |q - analytic| / |e0| %.2e (bound ω dt = %.1e)\n",
                c.rates.control, max_replica, err[run], omega * dt);
    EXPECT_LT(max_replica, 1e-12);
    EXPECT_LT(err[run], omega * dt);
    EXPECT_LT(max_overshoot, 1e-12);
    // It has converged: after 2 s, e^{-8} 9 = 0.3 % of e₀.
    EXPECT_LT((rec.samples.back().q - q_ref).cwiseAbs().maxCoeff(), 0.004 * e0.cwiseAbs().maxCoeff());
  }
  // First order: half the step, half the error.
  EXPECT_NEAR(err[0] / err[1], 2.0, 0.15);
}

// ---- (c) position commands at the command rate --------------------------------------------------------

TEST(Simulator, TheRobotMovesOnlyAtCommandInstants) {
  const Model m = planarArm();
  SimulationConfig c = config(m, Vector3d(0.3, -0.2, 0.5), Vector3d::Zero(), 6.0);
  c.duration = 0.2;
  c.rates.log = c.rates.control;  // every control cycle
  Recorder rec;
  simulate(c, &rec);
  const long command_every = every(c.rates.control, c.rates.command);  // 10
  ASSERT_EQ(rec.samples.size(), 401u);
  int changes = 0, wrong = 0;
  for (size_t k = 1; k < rec.samples.size(); ++k) {
    const bool changed = rec.samples[k].q != rec.samples[k - 1].q;
    const bool command_instant = static_cast<long>(k) % command_every == 0;
    changes += changed;
    wrong += changed != command_instant;
    if (command_instant) {
      // The robot's velocity is the position step over the command period.
      const VectorXd fd = (rec.samples[k].q - rec.samples[k - static_cast<size_t>(command_every)].q) * c.rates.command;
      EXPECT_LT((rec.samples[k].qd - fd).cwiseAbs().maxCoeff(), 1e-9) << k;
    }
  }
  std::printf("[ commands ] %d position changes in %zu control cycles (one per %ld)\n", changes, rec.samples.size() - 1,
              command_every);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(changes, 40);
}

// ---- (b) sensing: a zero-order hold at the sensing rate -------------------------------------------------

TEST(Simulator, TheControllerSeesTheEnvironmentOnlyAtSensingInstants) {
  const Model m = planarArm();
  const VectorXd q0 = VectorXd::Zero(3);  // the arm along x, held still (no avoidance)
  SimulationConfig c = config(m, q0, q0, 4.0);
  c.rates.control = 3000;
  c.rates.command = 300;
  c.rates.log = 300;
  c.duration = 1.0;
  BodyScript s;
  s.path = Trajectory({Vector3d(0.6, 0.3, 0), Vector3d(0.6, 0.12, 0)}, {0.0, 1.0}, TrajectoryBlend::RestToRest);
  addSphere(c, "ball", Vector3d(0.6, 0.3, 0), 0.05, s);
  Recorder rec;
  simulate(c, &rec);
  ASSERT_EQ(rec.samples.size(), 301u);
  ASSERT_EQ(rec.pairs.size(), rec.samples.size());
  const long hold = every(c.rates.log, c.rates.sensing);  // 10 samples per sensing period
  double max_vs_sensed = 0, max_vs_truth = 0;
  int steps = 0;
  double prev = kInf;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    double d_sensed = kInf;
    for (const PairSample& p : rec.pairs[i]) {
      ASSERT_EQ(rec.kinds[static_cast<size_t>(p.pair)], PairKind::Environment);
      d_sensed = std::min(d_sensed, p.distance);
    }
    ASSERT_TRUE(std::isfinite(d_sensed)) << "no active pair at sample " << i;
    // The controller's distance is the true distance at the last sensing instant.
    const size_t i_sensed = i - i % static_cast<size_t>(hold);
    max_vs_sensed = std::max(max_vs_sensed, std::abs(d_sensed - rec.samples[i_sensed].min_distance));
    max_vs_truth = std::max(max_vs_truth, std::abs(d_sensed - rec.samples[i].min_distance));
    if (d_sensed != prev) {
      ++steps;
      EXPECT_EQ(i % static_cast<size_t>(hold), 0u) << "the sensed distance changed between sensing instants, sample " << i;
    }
    prev = d_sensed;
  }
  // Truth moves every sample; the true distance goes from 0.22 m to 0.04 m.
  EXPECT_NEAR(rec.samples.front().min_distance, 0.3 - 0.08, 1e-12);
  EXPECT_NEAR(rec.samples.back().min_distance, 0.12 - 0.08, 1e-12);
  std::printf("[ sensing  ] %d distinct sensed values; |sensed - truth at last sensing| max %.1e m, |sensed - truth now| max %.2e m\n",
              steps, max_vs_sensed, max_vs_truth);
  EXPECT_EQ(steps, 31);  // t = 0, 1/30, ..., 1
  EXPECT_LT(max_vs_sensed, 1e-12);
  // A rest-to-rest quintic over 0.18 m peaks at 1.875 × 0.18 m/s: up to 11 mm behind in 1/30 s.
  EXPECT_GT(max_vs_truth, 0.008);
}

// ---- (d) saturation ------------------------------------------------------------------------------------

// From rest, joint impedance with equal gains on every dof commands q̈ ∥ (q_ref − q); a saturation that
// scales the whole command keeps it so, and the arm moves on the straight line from q0 to q_ref in joint
// space. Clipping each joint on its own would leave the line.
double offLine(const VectorXd& q, const VectorXd& q0, const VectorXd& dir) {
  const VectorXd d = q - q0;
  return (d - d.dot(dir) * dir).norm();
}

// Uniform saturation (controller.saturation: uniform, kept for comparison): one factor for the whole
// command. (Priority saturation, the default: limits_test.cpp.)
TEST(Simulator, UniformAccelerationSaturationScalesTheWholeCommand) {
  const Vector3d a_max(1.0, 2.0, 4.0);
  const Model m = planarArm(Vector3d::Constant(kInf), a_max);
  const VectorXd q0 = Vector3d(0.5, -0.4, 0.3), q_ref = VectorXd::Zero(3);
  const VectorXd dir = (q_ref - q0).normalized();
  const double omega = 10.0;
  for (const bool sat : {true, false}) {
    SimulationConfig c = config(m, q0, q_ref, omega);
    c.saturate = sat;
    c.saturation = Saturation::Uniform;
    Recorder rec;
    const SimulationSummary s = simulate(c, &rec);
    // At t = 0 the nominal command is ω² (q_ref − q0) = (−50, 40, −30): 50 times joint 1's limit.
    const VectorXd nominal0 = omega * omega * (q_ref - q0);
    const Sample& first = rec.samples.front();
    if (!sat) {
      EXPECT_EQ(s.saturated_cycles, 0);
      EXPECT_LT((first.qdd - nominal0).norm(), 1e-12);
      EXPECT_FALSE(first.saturated);
      EXPECT_NEAR(s.max_joint_acc_rad_s2, 50.0, 1e-9);
      continue;
    }
    EXPECT_TRUE(first.saturated);
    EXPECT_LT((first.qdd - nominal0 / 50.0).norm(), 1e-12);
    double max_ratio = 0, max_off = 0;
    long saturated_samples = 0, flips = 0;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const Sample& smp = rec.samples[i];
      max_ratio = std::max(max_ratio, (smp.qdd.cwiseAbs().array() / a_max.array()).maxCoeff());
      max_off = std::max(max_off, offLine(smp.q, q0, dir));
      saturated_samples += smp.saturated;
      if (i > 0) flips += smp.saturated != rec.samples[i - 1].saturated;
    }
    const long log_every = every(c.rates.control, c.rates.log);
    std::printf("[ acc sat  ] %ld saturated cycles of %ld; max |q̈_i| / limit_i %.15f; max distance from the line %.1e rad\n",
                s.saturated_cycles, s.control_cycles, max_ratio, max_off);
    EXPECT_GT(s.saturated_cycles, 0);
    EXPECT_NEAR(max_ratio, 1.0, 1e-12);  // at the limit, never beyond
    EXPECT_LE(s.max_joint_acc_rad_s2, a_max.maxCoeff() * (1 + 1e-12));
    EXPECT_LT(max_off, 1e-10);
    // The summary's count agrees with the logged flags (to the log grid at each switch).
    EXPECT_LE(std::abs(saturated_samples * log_every - s.saturated_cycles), (flips + 1) * log_every);
  }
}

TEST(Simulator, UniformVelocitySaturationScalesTheWholeCommand) {
  const Vector3d v_max(0.2, 0.5, 1.0);
  const Model m = planarArm(v_max);
  const VectorXd q0 = Vector3d(0.5, -0.4, 0.3), q_ref = VectorXd::Zero(3);
  const VectorXd dir = (q_ref - q0).normalized();
  for (const bool sat : {true, false}) {
    SimulationConfig c = config(m, q0, q_ref, 10.0);
    c.duration = 1.5;
    c.saturate = sat;
    c.saturation = Saturation::Uniform;
    Recorder rec;
    const SimulationSummary s = simulate(c, &rec);
    double max_ratio = 0, max_off = 0;
    for (const Sample& smp : rec.samples) {
      max_ratio = std::max(max_ratio, (smp.qd.cwiseAbs().array() / v_max.array()).maxCoeff());
      max_off = std::max(max_off, offLine(smp.q, q0, dir));
    }
    std::printf("[ vel sat  ] saturate %d: %ld saturated cycles; max |q̇_i| / limit_i %.6f; max distance from the line %.1e rad\n",
                sat, s.saturated_cycles, max_ratio, max_off);
    if (sat) {
      EXPECT_GT(s.saturated_cycles, 0);
      EXPECT_LE(max_ratio, 1 + 1e-9);
      EXPECT_GT(max_ratio, 0.999);  // it does run at the limit
      EXPECT_LT(max_off, 1e-10);
      // Joint 1 at 0.2 rad/s covers its 0.5 rad in 2.5 s: still on the way after 1.5 s.
      EXPECT_GT(std::abs(rec.samples.back().q[0] - q_ref[0]), 0.15);
    } else {
      EXPECT_EQ(s.saturated_cycles, 0);
      // Unsaturated, the peak speed is ω |e₀| / e = 1.84 rad/s on joint 1, 9 times its limit.
      EXPECT_GT(max_ratio, 8.0);
    }
  }
}

// ---- (e) appearing and disappearing bodies ------------------------------------------------------------

TEST(Simulator, ABodyCountsOnlyWhileItIsThereAsSensed) {
  const Model m = planarArm();
  const VectorXd q0 = VectorXd::Zero(3);
  SimulationConfig c = config(m, q0, q0, 4.0);
  c.rates.control = 3000;
  c.rates.command = 300;
  c.rates.log = 300;
  c.duration = 0.8;
  BodyScript s;
  s.appear_at = 0.21;
  s.disappear_at = 0.49;
  addSphere(c, "ball", Vector3d(0.6, 0.15, 0), 0.05, s);  // 7 cm from link 2 when there
  Recorder rec;
  const SimulationSummary sum = simulate(c, &rec);
  const long sensing_every = every(c.rates.control, c.rates.sensing);  // 100 cycles
  const long log_every = every(c.rates.control, c.rates.log);          // 10 cycles
  const double dt = 1.0 / c.rates.control;
  int wrong_active = 0, wrong_visible = 0, active = 0;
  double first_active = kInf, last_active = -kInf;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const Sample& smp = rec.samples[i];
    const long k = static_cast<long>(i) * log_every;
    const double t = static_cast<double>(k) * dt;
    const double t_sensed = static_cast<double>(k - k % sensing_every) * dt;
    const bool there = t >= s.appear_at && t < s.disappear_at;
    const bool sensed_there = t_sensed >= s.appear_at && t_sensed < s.disappear_at;
    wrong_visible += smp.body_visible[0] != there;
    wrong_active += (smp.m > 0) != sensed_there;
    if (smp.m > 0) {
      ++active;
      first_active = std::min(first_active, smp.t);
      last_active = std::max(last_active, smp.t);
      EXPECT_EQ(smp.m, 3);  // 7 cm from link 2, 17 cm from links 1 and 3: all within the 25 cm buffer
    }
    // The truth ignores a hidden body.
    if (there) {
      EXPECT_NEAR(smp.min_distance, 0.07, 1e-12);
    } else {
      EXPECT_EQ(smp.min_distance, kInf);
    }
  }
  std::printf("[ appear   ] active from %.4f s to %.4f s (body there from %.2f s to %.2f s); in buffer %.4f s\n", first_active,
              last_active, s.appear_at, s.disappear_at, sum.time_in_buffer_s);
  EXPECT_EQ(wrong_visible, 0);
  EXPECT_EQ(wrong_active, 0);
  // The delay is at most one sensing period at either end.
  EXPECT_GE(first_active, s.appear_at);
  EXPECT_LE(first_active, s.appear_at + 1 / c.rates.sensing);
  EXPECT_GE(last_active + 1 / c.rates.log, s.disappear_at);
  EXPECT_LE(last_active, s.disappear_at + 1 / c.rates.sensing);
  // The summary's time in the buffer is the truth's: the 0.28 s the body is there, to a command period.
  EXPECT_NEAR(sum.time_in_buffer_s, s.disappear_at - s.appear_at, 1 / c.rates.command);
  EXPECT_NEAR(sum.min_distance_m, 0.07, 1e-12);
}

// ---- (f) the summary ----------------------------------------------------------------------------------

// The arm swings joint 1 from 0 to 1 rad through a ball on its way.
SimulationConfig swingIntoABall(AvoidanceKind avoidance) {
  const Model m = planarArm();
  SimulationConfig c = config(m, VectorXd::Zero(3), Vector3d(1.0, 0, 0), 4.0);
  c.avoidance = avoidance;
  c.duration = 2.5;
  addSphere(c, "ball", 0.9 * Vector3d(std::cos(0.5), std::sin(0.5), 0), 0.05);
  return c;
}

TEST(Simulator, ContactsAreTheCommandRateSamplesWithNegativeDistance) {
  SimulationConfig c = swingIntoABall(AvoidanceKind::None);
  ASSERT_EQ(c.rates.log, c.rates.command);  // then every metric instant is logged
  Recorder rec;
  const SimulationSummary s = simulate(c, &rec);
  long negative = 0, episodes = 0;
  double first = -1, min_d = kInf, min_t = -1;
  bool was = false;
  for (const Sample& smp : rec.samples) {
    const bool in = smp.min_distance < 0;
    episodes += in && !was;
    was = in;
    if (in) {
      ++negative;
      if (first < 0) first = smp.t;
    }
    if (smp.min_distance < min_d) {
      min_d = smp.min_distance;
      min_t = smp.t;
    }
  }
  const SafetyCount& e = s.environment_contact;
  std::printf("[ collide  ] none: %ld contact(s), %ld samples (%.3f s) from %.3f s, %.4f m deep; min distance %.4f m at %.3f s\n",
              e.events, e.samples, e.time_s, e.first_s, e.worst, s.min_distance_m, s.min_distance_time_s);
  EXPECT_GT(e.samples, 10);
  EXPECT_EQ(e.samples, negative);
  EXPECT_EQ(e.events, episodes);
  EXPECT_EQ(s.safety_violations, e.events + s.self_contact.events + s.joint_limit.events);
  EXPECT_NEAR(e.time_s, static_cast<double>(negative) / c.rates.command, 1e-9);
  EXPECT_DOUBLE_EQ(e.first_s, first);
  EXPECT_DOUBLE_EQ(e.worst, -min_d);
  EXPECT_EQ(s.min_distance_m, min_d);
  EXPECT_DOUBLE_EQ(s.min_distance_time_s, min_t);
  EXPECT_LT(s.min_distance_m, -0.03);  // well into the ball
  EXPECT_EQ(s.nonfinite_commands, 0);
  // Without avoidance it reaches the setpoint through the ball.
  EXPECT_NEAR(rec.samples.back().q[0], 1.0, 0.01);
}

// A table the UR5e stands on overlaps its base housing (the base capsule reaches 3 cm below the mounting
// face): a constant of the set-up that no joint can change, so it is not a collision of the run. The same
// table moving is measured.
TEST(Simulator, AStaticBodyAgainstTheBaseIsNotACollision) {
  const std::string yaml = "robot: ur5e\nduration: 0.1\ncontroller: {type: none}\n"
                           "environment:\n  - name: table\n    shape: {type: box, size: [1.0, 1.0, 0.1]}\n"
                           "    pose: {xyz: [0, 0, -0.05]}\n";
  const SimulationSummary still = simulate(loadScenarioString(yaml, "table.yaml", "."));
  EXPECT_EQ(still.environment_contact.events, 0);
  EXPECT_EQ(still.safety_violations, 0);
  EXPECT_NEAR(still.min_distance_m, 0.1625 - 0.068, 1e-9);  // the shoulder housing, the lowest moving body
  const std::string moving = yaml + "    motion: {type: path, waypoints: [[0, 0, -0.05], [0, 0, -0.06]], times: [0, 1]}\n";
  const SimulationSummary shifting = simulate(loadScenarioString(moving, "table.yaml", "."));
  EXPECT_GT(shifting.environment_contact.events, 0);
  EXPECT_LT(shifting.min_distance_m, -0.02);
}

TEST(Simulator, TheVirtualImpedanceAvoidsTheBallAndTheRegionTimesAddUp) {
  SimulationConfig c = swingIntoABall(AvoidanceKind::VirtualImpedance);
  Recorder rec;
  const SimulationSummary s = simulate(c, &rec);
  const RegionTimes& r = s.time_in_region_s;
  const double dt = 1 / c.rates.control;
  std::printf("[ vic      ] min distance %.4f m; S_O %.4f + S_P %.4f + S_B %.4f = %.6f s of %.1f; %d transitions\n",
              s.min_distance_m, r.outside, r.protected_, r.boundary, r.outside + r.protected_ + r.boundary, c.duration,
              s.region_transitions);
  EXPECT_EQ(s.environment_contact.events, 0);
  EXPECT_EQ(s.environment_contact.first_s, -1);
  EXPECT_EQ(s.safety_violations, 0);
  EXPECT_GT(s.min_distance_m, 0.0);
  // It entered the buffer (the avoidance acted) and was held there, far from the ball: the risk dynamics
  // keep r near zero, and the nominal task only acts in the null space of the risk Jacobian.
  EXPECT_LT(s.min_distance_m, c.risk.cartesian_buffer);
  EXPECT_EQ(s.nonfinite_commands, 0);
  EXPECT_NEAR(r.outside + r.protected_ + r.boundary, c.duration, 0.5 * dt);
  EXPECT_GT(r.protected_ + r.boundary, 0.5);
  EXPECT_GT(r.outside, 0.05);
  // The logged regions agree with the times, to a log period at each transition.
  double logged[3] = {0, 0, 0};
  for (size_t i = 0; i + 1 < rec.samples.size(); ++i) logged[static_cast<int>(rec.samples[i].region)] += 1 / c.rates.log;
  const double slack = (s.region_transitions + 1) / c.rates.log;
  EXPECT_NEAR(logged[0], r.outside, slack);
  EXPECT_NEAR(logged[1], r.protected_, slack);
  EXPECT_NEAR(logged[2], r.boundary, slack);
  // Stopped short of the ball: joint 1 does not get past it.
  EXPECT_LT(rec.samples.back().q[0], 0.5);
}

// ---- (g) bad values inside the cycle -------------------------------------------------------------------

// A body whose pose is NaN while it is there: the controller brakes every cycle it sees it and the summary
// counts those cycles; every command stays finite.
TEST(Simulator, ANonFiniteBodyIsCountedAndTheCommandsStayFinite) {
  for (const AvoidanceKind avoidance : {AvoidanceKind::VirtualImpedance, AvoidanceKind::None}) {
    const Model m = planarArm();
    SimulationConfig c = config(m, Vector3d(0.3, -0.2, 0.5), VectorXd::Zero(3), 4.0);
    c.avoidance = avoidance;
    c.rates.control = 3000;
    c.rates.command = 300;
    c.rates.log = 300;
    c.duration = 0.5;
    BodyScript s;
    s.appear_at = 0.105;
    s.disappear_at = 0.205;
    addSphere(c, "ghost", Vector3d(std::nan(""), 0, 0), 0.05, s);
    Recorder rec;
    const SimulationSummary sum = simulate(c, &rec);
    // Sensed from the first sensing instant after 0.105 s (k = 400) to the first after 0.205 s (k = 700).
    const long sensing_every = every(c.rates.control, c.rates.sensing), log_every = every(c.rates.control, c.rates.log);
    int nonfinite = 0, wrong_status = 0;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const Sample& smp = rec.samples[i];
      nonfinite += !smp.q.allFinite() || !smp.qd.allFinite() || !smp.qdd.allFinite();
      const long k = static_cast<long>(i) * log_every;
      const long ks = k - k % sensing_every;
      const bool sensed_nan = ks >= 400 && ks < 700;
      wrong_status += (smp.status == ControlStatus::NonFiniteScene) != sensed_nan;
    }
    // The truth metric skips a body that is nowhere (it used to take the geometry's answer for NaN cores,
    // minus the radii, and report collisions that never happened).
    std::printf("[ nan body ] %s: %ld non-finite cycles (expected 300), %d non-finite logged values; truth: %ld collisions, "
                "min distance %.3f m\n",
                avoidanceKindName(avoidance), sum.nonfinite_commands, nonfinite, sum.environment_contact.events, sum.min_distance_m);
    EXPECT_EQ(nonfinite, 0);
    EXPECT_EQ(wrong_status, 0);
    EXPECT_EQ(sum.nonfinite_commands, 300);
    EXPECT_EQ(sum.environment_contact.events, 0);
    EXPECT_GT(sum.min_distance_m, 0.0);
    EXPECT_TRUE(rec.samples.back().q.allFinite());
    // The braking command while blind: q̈ = −B q̇ opposes the motion (B = 10 by default).
    const Sample& blind = rec.samples[static_cast<size_t>(450 / log_every)];
    EXPECT_LT(blind.qdd.dot(blind.qd), 0.0);
  }
}

// ---- (h) no allocation in the loop ---------------------------------------------------------------------

// Counts the allocations between consecutive samples: everything the loop does between two log instants
// (the scripts, the controller's cycle, the plant, the truth metrics).
struct AllocationWatch : SimulationObserver {
  std::optional<test::AllocationCounter> counter;
  std::vector<std::size_t> counts;
  long active_samples = 0;
  void onSample(const Sample& s) override {
    const std::size_t n = counter ? counter->count() : 0;
    const bool measuring = counter.has_value();
    counter.reset();  // disarmed while this observer records
    if (measuring) counts.push_back(n);
    active_samples += s.m > 0;
    counter.emplace();
  }
  void onFinish(const SimulationSummary&) override { counter.reset(); }
};

TEST(Simulator, TheLoopAllocatesNothing) {
  // The UR5e with its self pairs and joint limits, under the virtual impedance, a ball passing its elbow.
  SimulationConfig c;
  c.name = "alloc";
  c.model = loadBuiltinRobot("ur5e");
  c.q0 = c.model.home();
  c.qd0 = VectorXd::Zero(6);
  c.duration = 0.3;
  c.rates.control = 2000;
  c.rates.log = 200;
  c.record_pairs = false;
  c.nominal.joint = JointImpedance::critical(6, 4.0);
  c.nominal.joint_setpoint = c.q0;
  KinematicsWorkspace kin(c.model);
  forwardKinematics(c.model, kin, c.q0);
  const Vector3d elbow = kin.links[static_cast<size_t>(c.model.linkIndex("forearm_link"))].pose.translation();
  BodyScript s;
  s.path = Trajectory({elbow + Vector3d(0.15, 0.2, 0.1), elbow + Vector3d(0.15, -0.2, 0.1)}, {0.0, 0.3},
                      TrajectoryBlend::RestToRest);
  addSphere(c, "ball", elbow + Vector3d(0.15, 0.2, 0.1), 0.05, s);
  AllocationWatch watch;
  const SimulationSummary sum = simulate(c, &watch);
  std::size_t total = 0;
  for (std::size_t n : watch.counts) total += n;
  std::printf("[ alloc    ] %zu allocations in %zu windows between samples (%ld control cycles, %ld samples with active pairs)\n",
              total, watch.counts.size(), sum.control_cycles, watch.active_samples);
  ASSERT_EQ(watch.counts.size(), 60u);
  EXPECT_EQ(total, 0u);
  EXPECT_GT(watch.active_samples, 10);  // the controller had work to do
}

// ---- (i) determinism ----------------------------------------------------------------------------------

TEST(Simulator, TwoRunsAreBitIdentical) {
  SimulationConfig c = swingIntoABall(AvoidanceKind::VirtualImpedance);
  c.duration = 1.0;
  BodyScript s;
  s.path = Trajectory({Vector3d(1.0, 0.6, 0), Vector3d(1.0, -0.3, 0)}, {0.0, 1.0}, TrajectoryBlend::Spline);
  addSphere(c, "moving", Vector3d(1.0, 0.6, 0), 0.05, s);
  Recorder a, b;
  const SimulationSummary x = simulate(c, &a), y = simulate(c, &b);
  EXPECT_EQ(a.finished, 1);
  // Everything but the wall-clock figures.
  EXPECT_EQ(x.scenario, y.scenario);
  EXPECT_EQ(x.min_distance_m, y.min_distance_m);
  EXPECT_EQ(x.min_distance_time_s, y.min_distance_time_s);
  EXPECT_EQ(x.min_self_distance_m, y.min_self_distance_m);
  EXPECT_EQ(x.min_joint_limit_margin_rad, y.min_joint_limit_margin_rad);
  EXPECT_EQ(x.max_risk_norm, y.max_risk_norm);
  EXPECT_EQ(x.tracking_error_rms_m, y.tracking_error_rms_m);
  EXPECT_EQ(x.tracking_error_max_m, y.tracking_error_max_m);
  EXPECT_EQ(x.time_in_region_s.outside, y.time_in_region_s.outside);
  EXPECT_EQ(x.time_in_region_s.protected_, y.time_in_region_s.protected_);
  EXPECT_EQ(x.time_in_region_s.boundary, y.time_in_region_s.boundary);
  EXPECT_EQ(x.region_transitions, y.region_transitions);
  EXPECT_EQ(x.time_in_buffer_s, y.time_in_buffer_s);
  EXPECT_EQ(x.max_joint_acc_rad_s2, y.max_joint_acc_rad_s2);
  EXPECT_EQ(x.environment_contact.events, y.environment_contact.events);
  EXPECT_EQ(x.environment_contact.first_s, y.environment_contact.first_s);
  EXPECT_EQ(x.nonfinite_commands, y.nonfinite_commands);
  EXPECT_EQ(x.saturated_cycles, y.saturated_cycles);
  EXPECT_EQ(x.control_cycles, y.control_cycles);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  long differing = 0;
  for (size_t i = 0; i < a.samples.size(); ++i)
    differing += a.samples[i].q != b.samples[i].q || a.samples[i].qdd != b.samples[i].qdd ||
                 a.samples[i].r_plus_norm != b.samples[i].r_plus_norm;
  EXPECT_EQ(differing, 0);
  EXPECT_GT(x.region_transitions, 0);  // not a trivial run
  EXPECT_GT(x.max_risk_norm, 0.0);
}

// ---- configurations it cannot run ----------------------------------------------------------------------

TEST(Simulator, RejectsConfigurationsItCannotRun) {
  const Model m = planarArm();
  auto fieldOf = [](const SimulationConfig& c) {
    try {
      simulate(c);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("(no error)");
  };
  SimulationConfig c = config(m, VectorXd::Zero(3), VectorXd::Zero(3), 4.0);
  c.duration = 0.01;
  SimulationConfig bad = c;
  bad.q0 = VectorXd::Zero(2);
  EXPECT_EQ(fieldOf(bad), "initial");
  bad = c;
  addSphere(bad, "ball", Vector3d(1, 1, 0), 0.1);
  bad.scripts.clear();
  EXPECT_EQ(fieldOf(bad), "environment");
  bad = c;
  bad.duration = 0;
  EXPECT_EQ(fieldOf(bad), "duration");
  bad = c;
  bad.rates.sensing = 0;
  EXPECT_EQ(fieldOf(bad), "rates");
  bad = c;
  bad.plant = PlantKind::MuJoCo;  // no URDF
  EXPECT_EQ(fieldOf(bad), "plant");
  EXPECT_EQ(fieldOf(c), "(no error)");
}

}  // namespace
}  // namespace riskspace
