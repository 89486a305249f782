// The risk space: which pairs exist, which are excluded and why, stable identities, the broad phase,
// risk values and shaping, non-finite input, and the real-time contract.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "alloc_counter.hpp"
#include "mannequin.hpp"
#include "random_model.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/robots.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

Isometry3d at(double x, double y, double z, double yaw = 0) {
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(x, y, z);
  t.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Scene humanAndTable() {
  Scene sc;
  test::addMannequin(sc, at(0.75, 0.1, -0.3, M_PI));
  EnvironmentBody table;
  table.name = "table";
  table.shape = Box{at(0, 0, -0.05), Vector3d(0.5, 0.5, 0.05)};
  table.fixed = true;
  sc.bodies.push_back(table);
  return sc;
}

TEST(RiskPairs, BuiltFromRobotAndScene) {
  const Model m = loadBuiltinRobot("ur5e");
  const Scene sc = humanAndTable();
  const RiskSpace rs(m, sc);
  ASSERT_EQ(rs.robotBodies().size(), 8u);
  int env = 0, self = 0, joint = 0;
  std::set<std::string> names;
  for (const RiskPair& p : rs.pairs()) {
    EXPECT_TRUE(names.insert(p.name).second) << "duplicate pair " << p.name;
    if (p.kind == PairKind::Environment) ++env;
    else if (p.kind == PairKind::Self) {
      ++self;
      // Never on the same or adjacent links.
      const int la = rs.robotBodies()[static_cast<size_t>(p.body_a)].link, lb = rs.robotBodies()[static_cast<size_t>(p.body_b)].link;
      EXPECT_NE(la, lb);
      EXPECT_NE(m.link(la).parent, lb) << p.name;
      EXPECT_NE(m.link(lb).parent, la) << p.name;
    } else {
      ++joint;
    }
  }
  // 8 bodies x 21 environment bodies, less the base's (it is fixed to the world: no joint acts on its risk).
  EXPECT_EQ(env, 7 * 21);
  EXPECT_EQ(joint, 12);  // two per limited dof
  EXPECT_GT(self, 10);
  int fixed_base = 0, disabled = 0;
  for (const auto& e : rs.excluded()) {
    fixed_base += e.a == "base_link_inertia/base" && e.reason.find("fixed to the world") != std::string::npos;
    disabled += e.reason.find("disabled by the robot description") != std::string::npos;
  }
  EXPECT_EQ(fixed_base, 21);
  EXPECT_EQ(disabled, 4);  // the sidecar's three link pairs: base|upper arm (2 bodies), wrist 1|3, forearm|wrist 2
  EXPECT_EQ(rs.excluded().size(), 25u);
}

TEST(RiskPairs, OverlapAtRestAndOptionsExclude) {
  const Model m = loadBuiltinRobot("panda");
  Scene sc;
  EnvironmentBody table;
  table.name = "table";
  table.shape = Box{at(0, 0, -0.05), Vector3d(0.6, 0.6, 0.05)};
  table.fixed = true;
  sc.bodies.push_back(table);
  RiskOptions opt;
  const RiskSpace rs(m, sc, opt);
  // The Panda's hand and fingers, and link6 against link8's hand, overlap at home: excluded and reported.
  int overlaps = 0;
  for (const auto& e : rs.excluded()) overlaps += e.reason.find("overlap at rest") != std::string::npos;
  EXPECT_GT(overlaps, 0);
  for (const auto& e : rs.excluded())
    for (const RiskPair& p : rs.pairs()) EXPECT_NE(p.name, e.a + " | " + e.b);
  // Without auto-exclusion there are more pairs; with a named exclusion fewer.
  RiskOptions keep = opt;
  keep.exclude_overlapping = false;
  const RiskSpace all(m, sc, keep);
  EXPECT_GT(all.pairs().size(), rs.pairs().size());
  RiskOptions named = opt;
  named.excluded = {{"panda_link4", "table"}};
  const RiskSpace fewer(m, sc, named);
  EXPECT_EQ(fewer.pairs().size() + 1, rs.pairs().size());
  bool reported = false;
  for (const auto& e : fewer.excluded())
    reported |= e.a == "panda_link4/0" && e.b == "table" && e.reason == "excluded by the options";
  EXPECT_TRUE(reported);
  RiskOptions bad = opt;
  bad.excluded = {{"panda_link9", "table"}};
  EXPECT_THROW(RiskSpace(m, sc, bad), InputError);
  bad = opt;
  bad.cartesian_buffer = 0;
  EXPECT_THROW(RiskSpace(m, sc, bad), InputError);
}

// Pair k is the same physical pair in every cycle, whatever else is active.
TEST(RiskPairs, IdentitiesAreStableAcrossCycles) {
  const Model m = loadBuiltinRobot("ur5e");
  const Scene sc = humanAndTable();
  const RiskSpace rs(m, sc);
  RiskWorkspace ws(rs);
  SceneState st(sc);
  std::mt19937_64 rng(test::seed());
  const int k_probe = 17;  // some environment pair
  const RiskPair& probe = rs.pairs()[k_probe];
  for (int s = 0; s < 50; ++s) {
    const VectorXd q = test::randomConfiguration(m, rng);
    evaluateRisk(rs, ws, q, VectorXd::Zero(6), st);
    // The state of pair k always describes the same two bodies.
    const PairState& ps = ws.pairs[k_probe];
    if (ps.evaluated) {
      const DistanceResult direct =
          distance(robotWorldShape(rs, ws.kinematics, probe.body_a), environmentWorldShape(rs, st, probe.body_b));
      EXPECT_DOUBLE_EQ(ps.distance, direct.distance);
    }
    for (int i = 1; i < ws.m; ++i) EXPECT_LT(ws.active[i - 1], ws.active[i]);
  }
}

TEST(RiskEvaluation, BroadPhaseSkipsOnlyPairsBeyondTheirBuffer) {
  const Model m = loadBuiltinRobot("ur5e");
  const Scene sc = humanAndTable();
  const RiskSpace rs(m, sc);
  RiskWorkspace ws(rs);
  SceneState st(sc);
  std::mt19937_64 rng(test::seed());
  long skipped = 0, total = 0;
  for (int s = 0; s < test::samples(200); ++s) {
    const VectorXd q = test::randomConfiguration(m, rng);
    evaluateRisk(rs, ws, q, VectorXd::Zero(6), st);
    for (size_t k = 0; k < rs.pairs().size(); ++k) {
      const RiskPair& p = rs.pairs()[k];
      if (p.kind != PairKind::Environment && p.kind != PairKind::Self) continue;
      ++total;
      if (ws.pairs[k].evaluated) continue;
      ++skipped;
      const WorldShape a = robotWorldShape(rs, ws.kinematics, p.body_a);
      const WorldShape b = p.kind == PairKind::Self ? robotWorldShape(rs, ws.kinematics, p.body_b) : environmentWorldShape(rs, st, p.body_b);
      const double exact = distance(a, b).distance;
      EXPECT_GE(exact, p.buffer) << p.name;
      EXPECT_LE(ws.pairs[k].distance, exact + 1e-12) << p.name;  // a lower bound
    }
  }
  // The cost follows the near pairs: most pairs are skipped.
  EXPECT_GT(skipped, total / 2);
}

TEST(RiskEvaluation, RiskValuesAndPenetration) {
  const Model m = loadBuiltinRobot("ur5e");
  Scene sc;
  EnvironmentBody ball;
  ball.name = "ball";
  ball.shape = Sphere{Vector3d::Zero(), 0.05};
  sc.bodies.push_back(ball);
  RiskOptions opt;
  opt.cartesian_buffer = 0.2;
  const RiskSpace rs(m, sc, opt);
  RiskWorkspace ws(rs);
  SceneState st(sc);
  KinematicsWorkspace kin(m);
  forwardKinematics(m, kin, m.home());
  // Put the ball at a known distance from the flange's capsule (wrist_3: core segment, radius 0.042).
  int body = -1;
  for (size_t i = 0; i < rs.robotBodies().size(); ++i)
    if (rs.robotBodies()[i].name == "wrist_3_link/wrist_3") body = static_cast<int>(i);
  ASSERT_GE(body, 0);
  const WorldShape w3 = robotWorldShape(rs, kin, body);
  const Vector3d axis = (w3.b - w3.a).normalized();
  const Vector3d side = axis.cross(Vector3d::UnitX()).normalized();
  for (double d : {0.15, 0.05, 0.0, -0.03}) {
    st.setStill(0, at(0, 0, 0) * Eigen::Translation3d(0.5 * (w3.a + w3.b) + side * (w3.radius + 0.05 + d)));
    evaluateRisk(rs, ws, m.home(), VectorXd::Zero(6), st);
    int k_found = -1;
    for (int i = 0; i < ws.m; ++i)
      if (rs.pairs()[static_cast<size_t>(ws.active[i])].body_a == body && rs.pairs()[static_cast<size_t>(ws.active[i])].kind == PairKind::Environment)
        k_found = i;
    ASSERT_GE(k_found, 0) << d;
    EXPECT_NEAR(ws.pairs[static_cast<size_t>(ws.active[k_found])].distance, d, 1e-12);
    EXPECT_NEAR(ws.r[k_found], (0.2 - d) / 0.2, 1e-12);  // Eq. 5; r > 1 in penetration, not clamped
    EXPECT_NEAR(ws.r_plus[k_found], std::pow((0.2 - d) / 0.2, 3), 1e-12);
    EXPECT_LE(ws.min_evaluated_distance, d + 1e-12);
  }
}

TEST(RiskShaping, SatisfiesEq4AndItsDerivatives) {
  for (RiskShaping s : {RiskShaping::Cubic, RiskShaping::PaperCubic, RiskShaping::Quartic}) {
    EXPECT_EQ(shapeRisk(s, 0).phi, 0.0);
    EXPECT_EQ(shapeRisk(s, 0).dphi, 0.0);  // J_phi -> 0 at the buffer edge: smooth activation
    EXPECT_NEAR(shapeRisk(s, 1).phi, s == RiskShaping::PaperCubic ? 1.0 / 3 : 1.0, 1e-15);
    for (double r : {0.1, 0.5, 0.9, 1.3}) {
      const double h = 1e-6;
      EXPECT_NEAR(shapeRisk(s, r).dphi, (shapeRisk(s, r + h).phi - shapeRisk(s, r - h).phi) / (2 * h), 1e-8);
      EXPECT_NEAR(shapeRisk(s, r).ddphi, (shapeRisk(s, r + h).dphi - shapeRisk(s, r - h).dphi) / (2 * h), 1e-8);
      EXPECT_GT(shapeRisk(s, r).dphi, 0.0);  // monotone
    }
  }
  EXPECT_EQ(shapeRisk(RiskShaping::Quartic, 0).ddphi, 0.0);
}

TEST(RiskEvaluation, NonFiniteInputGivesAStatusAndNoActivePairs) {
  const Model m = loadBuiltinRobot("ur5e");
  const Scene sc = humanAndTable();
  const RiskSpace rs(m, sc);
  RiskWorkspace ws(rs);
  SceneState st(sc);
  VectorXd q = m.home();
  EXPECT_EQ(evaluateRisk(rs, ws, q, VectorXd::Zero(6), st), RiskStatus::Ok);
  EXPECT_GT(ws.m, 0);
  q[2] = std::nan("");
  EXPECT_EQ(evaluateRisk(rs, ws, q, VectorXd::Zero(6), st), RiskStatus::NonFiniteState);
  EXPECT_EQ(ws.m, 0);
  q = m.home();
  st.bodies[3].pose.translation().x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(evaluateRisk(rs, ws, q, VectorXd::Zero(6), st), RiskStatus::NonFiniteScene);
  EXPECT_EQ(ws.m, 0);
}

TEST(RiskEvaluation, AllocatesNothing) {
  for (const char* robot : {"ur5e", "panda"}) {
    const Model m = loadBuiltinRobot(robot);
    Scene sc = humanAndTable();
    EnvironmentBody hull;
    hull.name = "hull";
    hull.shape = Convex{{Vector3d(0.3, 0.3, 0.3), Vector3d(0.4, 0.3, 0.3), Vector3d(0.3, 0.45, 0.3), Vector3d(0.3, 0.3, 0.5)}};
    sc.bodies.push_back(hull);
    const RiskSpace rs(m, sc);
    RiskWorkspace ws(rs);
    SceneState st(sc);
    std::mt19937_64 rng(test::seed());
    const VectorXd q = test::randomConfiguration(m, rng), qd = test::randomVelocity(m, rng);
    st.setEnds(0, Vector3d(0.5, 0, 1.6), Vector3d(0.5, 0, 1.7), Vector3d(0.1, 0, 0), Vector3d(0.1, 0, 0));
    int active = 0;
    {
      test::AllocationCounter counter;
      for (int rep = 0; rep < 20; ++rep) {
        evaluateRisk(rs, ws, q, qd, st);
        active += ws.m;
      }
      EXPECT_EQ(counter.count(), 0u) << robot;
    }
    EXPECT_GT(active, 0);
  }
}

}  // namespace
}  // namespace riskspace
