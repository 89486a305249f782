// Speed and separation monitoring (ISO/TS 15066): the protective separation distance against hand
// computations, the margin measured in a run (summary.json against timeseries.csv), the ssm law stopping
// before a person who walks into the task at 1.6 m/s and resuming once they leave, and bad parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planar_arm.hpp"
#include "riskspace/controller.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"
#include "riskspace/ssm.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

SsmParams params(double t_r, double a, double c, double z_d, double z_r) {
  SsmParams p;
  p.reaction_time = t_r;
  p.deceleration = a;
  p.intrusion = c;
  p.sensor_uncertainty = z_d;
  p.robot_uncertainty = z_r;
  return p;
}

// ---- the formula ---------------------------------------------------------------------------------------

TEST(SsmSeparation, TermsByHand) {
  const SsmParams p = params(0.1, 2.0, 0.1, 0.05, 0.02);
  // Static person, robot at rest: only C + Z_d + Z_r.
  EXPECT_DOUBLE_EQ(ssmSeparation(p, 0, 0, 0).separation, 0.17);
  // A person at 1.6 m/s toward a robot at rest: S_h = 1.6 · 0.1.
  SsmTerms t = ssmSeparation(p, 1.6, 0, 0);
  EXPECT_NEAR(t.s_h, 0.16, 1e-15);
  EXPECT_NEAR(t.separation, 0.33, 1e-15);
  // Both moving: v_r = 0.5, T_s = 0.5 / 2 = 0.25; S_h = 1.6 · 0.35 = 0.56, S_r = 0.05, S_s = 0.0625.
  Model none = test::planarArm();
  const double ts = ssmStopTime(p, none, VectorXd::Zero(3), 0.5);
  EXPECT_DOUBLE_EQ(ts, 0.25);
  t = ssmSeparation(p, 1.6, 0.5, ts);
  EXPECT_NEAR(t.s_h, 0.56, 1e-15);
  EXPECT_NEAR(t.s_r, 0.05, 1e-15);
  EXPECT_NEAR(t.s_s, 0.0625, 1e-15);
  EXPECT_NEAR(t.separation, 0.8425, 1e-14);
  // Speeds away from each other count as 0.
  EXPECT_DOUBLE_EQ(ssmSeparation(p, -1.0, -1.0, 0.3).separation, 0.17 + 0.0);
}

TEST(SsmSeparation, StopTimeFromTheJointLimits) {
  SsmParams p;  // deceleration from the limits
  const Model m = test::planarArm(Vector3d::Constant(kInf), Vector3d(5.0, 10.0, kInf));
  // max(|0.5| / 5, |2| / 10); the joint without a limit is left out.
  EXPECT_DOUBLE_EQ(ssmStopTime(p, m, Vector3d(0.5, -2.0, 100.0), 0.0), 0.2);
}

TEST(SsmSeparation, AllowedSpeedLeavesNoMargin) {
  // At v_max (with T_s = v_max / a) the separation equals the distance: the closed form solves it.
  for (double v_h : {0.0, 0.5, 1.6})
    for (double d : {0.5, 0.8, 2.0}) {
      const SsmParams p = params(0.1, 2.5, 0.1, 0.03, 0.01);
      const double v = ssmAllowedSpeed(p, d, v_h, 2.5);
      ASSERT_GT(v, 0) << d;
      EXPECT_NEAR(ssmSeparation(p, v_h, v, v / 2.5).separation, d, 1e-12) << "v_h " << v_h << " d " << d;
    }
  // Closer than C + Z + v_h T_r: no speed is allowed.
  const SsmParams p = params(0.1, 2.5, 0.1, 0, 0);
  EXPECT_LT(ssmAllowedSpeed(p, 0.1 + 1.6 * 0.1 - 1e-3, 1.6, 2.5), 0);
  EXPECT_GT(ssmAllowedSpeed(p, 0.1 + 1.6 * 0.1 + 1e-3, 1.6, 2.5), 0);
}

// ---- the metric in the measurement path ----------------------------------------------------------------

// The planar arm stretched along x (its tip capsule ends at x = 1.2 + 0.03) and a ball of radius 0.1.
SimulationConfig armAndBall(const Vector3d& ball, const SsmParams& p) {
  SimulationConfig c;
  c.name = "ssm_test";
  c.model = test::planarArm(Vector3d::Constant(kInf), Vector3d(5.0, 5.0, 5.0));
  c.q0 = c.qd0 = VectorXd::Zero(3);
  c.avoidance = AvoidanceKind::None;
  c.nominal.kind = NominalTask::Kind::JointImpedance;
  c.nominal.joint = JointImpedance::critical(3, 4.0);
  c.nominal.joint_setpoint = c.q0;
  c.risk.self_collision = false;
  c.risk.joint_limits = false;
  c.ssm = p;
  EnvironmentBody b;
  b.name = "ball";
  b.shape = Sphere{Vector3d::Zero(), 0.1};
  b.pose.translation() = ball;
  c.scene.bodies.push_back(b);
  c.scripts.push_back({});
  return c;
}

RobotMeasurement measure(const SimulationConfig& c, const VectorXd& q, const VectorXd& qd, const Vector3d& ball_v) {
  const AvoidanceController ctrl(c.model, c.scene, c.risk, controllerConfig(c));
  KinematicsWorkspace kin(c.model), kin_ref(c.model);
  SceneState scene(ctrl.space().scene());
  scene.setRigid(0, c.scene.bodies[0].pose, ball_v, Vector3d::Zero());
  References refs(3);
  refs.q = q;
  RobotMeasurement m;
  measureRobot(c, ctrl.space(), ctrl.cartesianTask(), kin, kin_ref, {true}, q, qd, scene, refs, m);
  return m;
}

TEST(SsmMetric, ConstructedCases) {
  // The ball 0.3 m beside the tip (x = 1.2): distance 0.3 − 0.03 − 0.1 = 0.17.
  SsmParams p = params(0.1, 2.0, 0.05, 0.0, 0.0);
  const SimulationConfig c = armAndBall(Vector3d(1.2, 0.3, 0), p);
  const VectorXd q = VectorXd::Zero(3);
  // Static person, static robot.
  RobotMeasurement m = measure(c, q, VectorXd::Zero(3), Vector3d::Zero());
  EXPECT_NEAR(m.ssm_distance, 0.17, 1e-12);
  EXPECT_NEAR(m.ssm_separation, 0.05, 1e-12);
  EXPECT_NEAR(m.ssm_margin, 0.12, 1e-12);
  // The person approaching at 1.6 m/s (−y, toward the tip): + 1.6 · 0.1.
  m = measure(c, q, VectorXd::Zero(3), Vector3d(0, -1.6, 0));
  EXPECT_NEAR(m.ssm_separation, 0.05 + 0.16, 1e-12);
  // Moving away: as if static.
  m = measure(c, q, VectorXd::Zero(3), Vector3d(0, 1.6, 0));
  EXPECT_NEAR(m.ssm_separation, 0.05, 1e-12);
  // The robot turning toward the ball about joint 1 at 0.5 rad/s: the tip's witness point (1.2, 0.03)
  // moves at 0.5 · 1.2 = 0.6 m/s toward it; T_s = 0.6 / 2 = 0.3, S_r = 0.06, S_s = 0.09.
  m = measure(c, q, Vector3d(0.5, 0, 0), Vector3d::Zero());
  EXPECT_NEAR(m.ssm_separation, 0.05 + 0.06 + 0.09, 1e-12);
  // Turning away: nothing of the robot's.
  m = measure(c, q, Vector3d(-0.5, 0, 0), Vector3d::Zero());
  EXPECT_NEAR(m.ssm_separation, 0.05, 1e-12);
  // Both, with the stopping time from the joints' limits (5 rad/s²): T_s = 0.5 / 5 = 0.1;
  // S_h = 1.6 · (0.1 + 0.1), S_r = 0.06, S_s = 0.6 · 0.1 / 2.
  p.deceleration = std::numeric_limits<double>::quiet_NaN();
  const SimulationConfig cl = armAndBall(Vector3d(1.2, 0.3, 0), p);
  m = measure(cl, q, Vector3d(0.5, 0, 0), Vector3d(0, -1.6, 0));
  EXPECT_NEAR(m.ssm_separation, 0.05 + 0.32 + 0.06 + 0.03, 1e-12);
  EXPECT_NEAR(m.ssm_margin, 0.17 - 0.46, 1e-12);
  // The standard's 1.6 m/s whatever the person does (here: at rest).
  p.human_speed = 1.6;
  const SimulationConfig cf = armAndBall(Vector3d(1.2, 0.3, 0), p);
  m = measure(cf, q, VectorXd::Zero(3), Vector3d::Zero());
  EXPECT_NEAR(m.ssm_separation, 0.05 + 0.16, 1e-12);
}

// ---- the summary against the time series ---------------------------------------------------------------

std::vector<std::vector<std::string>> readCsv(const fs::path& p, std::vector<std::string>& header) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    return out;
  };
  header = split(line);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(f, line)) rows.push_back(split(line));
  return rows;
}

// A ball passes the tip at 1.6 m/s, into the margin and out of it twice (there and back).
constexpr const char* kPassYaml = R"(
name: ssm_pass
robot: ur5e
initial: {q: home}
duration: 3.0
rates: {control: 2000, command: 200, sensing: 30, log: 200}
plant: {type: kinematic}
controller: {type: none}
ssm: {reaction_time: 0.1, intrusion: 0.05, human_speed: measured}
nominal:
  type: cartesian_impedance
  k_x: 100
  b_x: 20
  orientation: free
  trajectory:
    waypoints: [[0.4919, 0.1333, 0.4879], [0.4919, 0.3333, 0.4879], [0.4919, 0.1333, 0.4879]]
    times: [0.2, 1.2, 2.2]
    blend: rest_to_rest
environment:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: {xyz: [0.6, 1.2, 0.5]}
    motion:
      type: path
      waypoints: [[0.6, 1.2, 0.5], [0.6, 0.2, 0.5], [0.6, 1.2, 0.5]]
      times: [0.2, 1.2, 2.2]
      blend: rest_to_rest
)";

TEST(SsmMetric, SummaryAgreesWithTheTimeSeries) {
  const SimulationConfig c = loadScenarioString(kPassYaml, "ssm_pass.yaml", ".");
  const fs::path dir = fs::temp_directory_path() / "riskspace_ssm_test_run";
  fs::remove_all(dir);
  {
    RunWriter w(dir.string(), kPassYaml);
    simulate(c, &w);
  }
  std::vector<std::string> header;
  const auto rows = readCsv(dir / "timeseries.csv", header);
  const auto col = [&](const char* name) {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return size_t{0};
  };
  const size_t t_col = col("t"), m_col = col("ssm_margin");
  std::vector<size_t> qd_cols;
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i].rfind("qd_", 0) == 0) qd_cols.push_back(i);
  ASSERT_EQ(qd_cols.size(), 6u);
  // A violation: the margin below 0 while some joint moves at 0.01 rad/s or faster (not at standstill).
  double least = kInf, least_t = -1, time = 0, shortfall = 0;
  long episodes = 0, standstill_rows = 0;
  bool in = false;
  for (const auto& r : rows) {
    const double m = std::stod(r[m_col]);
    double speed = 0;
    for (size_t q : qd_cols) speed = std::max(speed, std::abs(std::stod(r[q])));
    if (m < least) {
      least = m;
      least_t = std::stod(r[t_col]);
    }
    const bool violating = m < 0 && speed >= 0.01;
    standstill_rows += m < 0 && !violating;
    if (violating) {
      if (!in) ++episodes;
      time += 1.0 / 200;
      shortfall = std::max(shortfall, -m);
    }
    in = violating;
  }
  std::ifstream sf(dir / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(sf);
  const nlohmann::json& ssm = s.at("ssm");
  ASSERT_LT(least, 0) << "the ball should come closer than the margin allows";
  EXPECT_GT(episodes, 0);
  EXPECT_NEAR(ssm.at("least_margin_m").get<double>(), least, 1e-9 * (1 + std::abs(least)));
  EXPECT_NEAR(ssm.at("least_margin_time_s").get<double>(), least_t, 1e-9);
  EXPECT_EQ(ssm.at("violation").at("events").get<long>(), episodes);
  EXPECT_NEAR(ssm.at("violation").at("time_s").get<double>(), time, 1e-9);
  EXPECT_NEAR(ssm.at("violation").at("max_shortfall_m").get<double>(), shortfall, 1e-9);
  std::printf("margin below 0 in %ld rows at standstill (no violation)\n", standstill_rows);
  fs::remove_all(dir);
}

TEST(SsmMetric, APersonInsideTheSeparationOfAStoppedRobotIsNoViolation) {
  // The same ball passing a robot that stands still (no task): its margin goes below 0, but ISO/TS 15066
  // lets a person approach a robot at standstill.
  const std::string still = R"(
name: ssm_still
robot: ur5e
initial: {q: home}
duration: 3.0
rates: {control: 2000, command: 200, sensing: 30, log: 200}
plant: {type: kinematic}
controller: {type: none}
nominal: {type: joint_impedance, omega: 4}
ssm: {reaction_time: 0.1, intrusion: 0.05, human_speed: measured}
environment:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: {xyz: [0.6, 1.2, 0.5]}
    motion:
      type: path
      waypoints: [[0.6, 1.2, 0.5], [0.6, 0.2, 0.5], [0.6, 1.2, 0.5]]
      times: [0.2, 1.2, 2.2]
      blend: rest_to_rest
)";
  SimulationConfig c = loadScenarioString(still, "ssm_still.yaml", ".");
  struct Least : SimulationObserver {
    double least = kInf;
    double fastest = 0;
    void onSample(const Sample& x) override {
      least = std::min(least, x.ssm_margin);
      fastest = std::max(fastest, x.qd.cwiseAbs().maxCoeff());
    }
  } rec;
  const SimulationSummary sum = simulate(c, &rec);
  EXPECT_LT(rec.least, 0.0) << "the ball should come inside the separation";
  EXPECT_LT(rec.fastest, 0.01) << "the robot should stand still";
  EXPECT_EQ(sum.ssm_violation.events, 0);
  EXPECT_NEAR(sum.ssm_least_margin_m, rec.least, 1e-9 * (1 + std::abs(rec.least)));
  // A standstill threshold of 0 counts every row again.
  c.ssm.standstill_speed = 0.0;
  EXPECT_GT(simulate(c).ssm_violation.events, 0);
}

// ---- the ssm law ---------------------------------------------------------------------------------------

// The tool runs along a line; a person (a ball) walks into the line at up to 1.6 m/s (a quintic reach of
// 1.15 m in 1.35 s), stands on it, and leaves at 4 s. The standard's 1.6 m/s is assumed throughout.
constexpr const char* kWalkInYaml = R"(
name: ssm_walk_in
robot: ur5e
initial: {q: home}
duration: 8.0
rates: {control: 2000, command: 200, sensing: 30, log: 200}
plant: {type: kinematic}
risk: {self_collision: false, joint_limits: false}
controller: {type: ssm}
ssm: {reaction_time: 0.1, intrusion: 0.05, human_speed: 1.6, resume_rate: 2}
nominal:
  type: cartesian_impedance
  k_x: 100
  b_x: 20
  orientation: free
  trajectory:
    waypoints: [[0.4919, 0.1333, 0.4879], [0.4919, -0.4667, 0.4879]]
    times: [0.2, 3.2]
    blend: rest_to_rest
environment:
  - name: person
    shape: {type: sphere, radius: 0.1}
    pose: {xyz: [0.4919, -1.4, 0.4879]}
    disappear_at: 4.0
    motion:
      type: path
      waypoints: [[0.4919, -1.4, 0.4879], [0.4919, -0.25, 0.4879]]
      times: [0.0, 1.35]
      blend: rest_to_rest
)";

struct Samples : SimulationObserver {
  std::vector<Sample> s;
  void onSample(const Sample& x) override { s.push_back(x); }
};

TEST(SsmLaw, StopsBeforeAPersonWalkingInAndResumesAfter) {
  SimulationConfig c = loadScenarioString(kWalkInYaml, "ssm_walk_in.yaml", ".");
  // Without the law the tool runs into the person: the case is not trivial.
  SimulationConfig none = c;
  none.avoidance = AvoidanceKind::None;
  EXPECT_GT(simulate(none).environment_contact.events, 0);

  Samples rec;
  const SimulationSummary sum = simulate(c, &rec);
  EXPECT_EQ(sum.controller, "ssm");
  EXPECT_EQ(sum.environment_contact.events, 0);
  EXPECT_GT(sum.min_distance_m, 0.0);
  EXPECT_GT(sum.task_stopped_s, 0.0);
  // Stopped while the person stands there: the override is 0 and the robot at rest.
  bool stopped_near = false, resumed = false;
  for (const Sample& x : rec.s) {
    if (x.t > 1.0 && x.t < 3.9 && x.speed_scale == 0.0 && x.qd.norm() < 1e-3) stopped_near = true;
    if (x.t > 4.5 && x.speed_scale == 1.0) resumed = true;
  }
  EXPECT_TRUE(stopped_near);
  EXPECT_TRUE(resumed);
  // The task finishes after all: the tool at the line's end, later than planned.
  const Sample& last = rec.s.back();
  EXPECT_NEAR(last.tool.y(), -0.4667, 0.01);
  EXPECT_GT(sum.task_delay_s, 0.5);
}

TEST(SsmLaw, TheStopBrakesAtTheLimitsInTheStoppingTimeTheSeparationAssumes) {
  // limitBrakingCommand: every joint at a constant deceleration, the most loaded at its limit.
  const Model ur = loadBuiltinRobot("ur5e");
  Eigen::VectorXd qd(6), qdd(6);
  qd << 1.0, -0.5, 0.2, 0.0, 0.8, -1.2;
  limitBrakingCommand(ur, 1e-3, qd, qdd);
  double t_s = 0, worst = 0;
  for (int j = 0; j < 6; ++j) t_s = std::max(t_s, std::abs(qd[j]) / ur.accelerationLimits()[j]);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(qdd[j], -qd[j] / t_s, 1e-12);
    worst = std::max(worst, std::abs(qdd[j]) / ur.accelerationLimits()[j]);
  }
  EXPECT_NEAR(worst, 1.0, 1e-12) << "the most loaded joint brakes at its limit";
  Eigen::VectorXd slow = 1e-6 * qd;
  limitBrakingCommand(ur, 1e-3, slow, qdd);
  EXPECT_LT((slow + 1e-3 * qdd).cwiseAbs().maxCoeff(), 1e-15) << "the last step lands at rest, not beyond";

  // In a run: from the cycle the law stops (α = 0) with the robot moving, it is at rest within the T_s
  // computed then (ssmStopTime), plus the jerk limit's ramp and a log period.
  // A person appears at 1.2 s on the tool's line, 0.28 m ahead of it, while the tool runs at 0.9 rad/s.
  const std::string yaml = R"(
name: ssm_sudden
robot: ur5e
initial: {q: home}
duration: 3.0
rates: {control: 2000, command: 200, sensing: 30, log: 200}
plant: {type: kinematic}
risk: {self_collision: false, joint_limits: false}
controller: {type: ssm}
ssm: {reaction_time: 0.1, intrusion: 0.05, human_speed: 1.6}
nominal:
  type: cartesian_impedance
  k_x: 100
  b_x: 20
  orientation: free
  trajectory:
    waypoints: [[0.4919, 0.1333, 0.4879], [0.4919, -0.4667, 0.4879]]
    times: [0.2, 2.2]
    blend: rest_to_rest
environment:
  - name: person
    shape: {type: sphere, radius: 0.1}
    pose: {xyz: [0.4919, -0.45, 0.4879]}
    appear_at: 1.2
    motion:
      type: path
      waypoints: [[0.4919, -0.45, 0.4879], [0.4919, -0.5, 0.4879]]
      times: [1.2, 3.0]
)";
  SimulationConfig c = loadScenarioString(yaml, "ssm_sudden.yaml", ".");
  Samples rec;
  simulate(c, &rec);
  double stop_at = -1, predicted = 0, rest_at = -1;
  for (const Sample& x : rec.s) {
    if (stop_at < 0 && x.speed_scale == 0.0 && x.qd.cwiseAbs().maxCoeff() > 0.05) {
      stop_at = x.t;
      predicted = ssmStopTime(c.ssm, c.model, x.qd, 0.0);
    }
    if (stop_at >= 0 && rest_at < 0 && x.qd.cwiseAbs().maxCoeff() < 1e-3) rest_at = x.t;
  }
  ASSERT_GE(stop_at, 0) << "the law never stopped a moving robot";
  ASSERT_GE(rest_at, 0) << "never at rest after the stop";
  std::printf("stopped at %.3f s moving; at rest %.3f s later; T_s then %.3f s\n", stop_at, rest_at - stop_at, predicted);
  EXPECT_LE(rest_at - stop_at, predicted + 0.02 + 1.0 / 200);
}

TEST(SsmLaw, BadParametersAreInputErrors) {
  const std::string base = R"(
name: bad
robot: ur5e
initial: {q: home}
duration: 1.0
controller: {type: ssm}
)";
  for (const char* bad : {"ssm: {reaction_time: -0.1}", "ssm: {deceleration: 0}", "ssm: {deceleration: -2}",
                          "ssm: {intrusion: -1}", "ssm: {human_speed: -1.6}", "ssm: {resume_rate: 0}",
                          "ssm: {sensor_uncertainty: -0.01}", "ssm: {reaction: 0.1}"})
    EXPECT_THROW(loadScenarioString(base + bad + "\n", "bad.yaml", "."), InputError) << bad;
  EXPECT_NO_THROW(loadScenarioString(base + "ssm: {deceleration: limits, human_speed: 1.6}\n", "ok.yaml", "."));
  // Built by hand, the controller checks them too.
  SimulationConfig c = armAndBall(Vector3d(1.2, 0.3, 0), params(-0.1, 2.0, 0, 0, 0));
  c.avoidance = AvoidanceKind::Ssm;
  EXPECT_THROW(AvoidanceController(c.model, c.scene, c.risk, controllerConfig(c)), InputError);
  c.ssm = params(0.1, 0.0, 0, 0, 0);
  EXPECT_THROW(AvoidanceController(c.model, c.scene, c.risk, controllerConfig(c)), InputError);
}

}  // namespace
}  // namespace riskspace
