// The virtual impedance law: the risk dynamics it imposes (Eq. 16, 24), the null space, the boundary
// layer's continuity and boundedness, safe commands, no allocation, and a closed loop.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "alloc_counter.hpp"
#include "mannequin.hpp"
#include "random_model.hpp"
#include "riskspace/controller.hpp"
#include "riskspace/nominal.hpp"
#include "riskspace/robots.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

// ---- the SVD the law uses ---------------------------------------------------------------------------

TEST(ThinSvd, MatchesADenseSvdOnTallWideAndDeficientMatrices) {
  std::mt19937_64 rng(test::seed());
  std::normal_distribution<double> g(0, 1);
  double max_rec = 0, max_sv = 0;
  for (int s = 0; s < test::samples(500); ++s) {
    const int n = 6 + s % 3, m = 1 + s % 15;
    RowMatrix J(20, n);
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < n; ++j) J(i, j) = g(rng);
    if (s % 5 == 0 && m > 1) J.row(1) = 2.0 * J.row(0);  // rank deficient
    if (s % 7 == 0) J.row(0).setZero();                  // a zero row
    ThinSvd svd(20, n);
    svd.compute(J, m);
    const int k = std::min(m, n);
    ASSERT_EQ(svd.rank(), k);
    MatrixXd U(m, k);
    svd.U(U);
    const MatrixXd Jm = J.topRows(m);
    const MatrixXd rec = U * svd.singularValues().asDiagonal() * svd.V().transpose();
    max_rec = std::max(max_rec, (rec - Jm).cwiseAbs().maxCoeff());
    EXPECT_LT((U.transpose() * U - MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((svd.V().transpose() * svd.V() - MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::JacobiSVD<MatrixXd> ref(Jm);
    max_sv = std::max(max_sv, (ref.singularValues().head(k) - svd.singularValues()).cwiseAbs().maxCoeff());
    // applyUt agrees with the explicit U.
    const VectorXd y = VectorXd::Random(20);
    VectorXd uty(n);
    svd.applyUt(y, uty);
    EXPECT_LT((uty.head(k) - U.transpose() * y.head(m)).cwiseAbs().maxCoeff(), 1e-12);
  }
  std::printf("[ svd      ] max |U S Vᵀ - J| %.2e, max |σ - σ_ref| %.2e\n", max_rec, max_sv);
  EXPECT_LT(max_rec, 1e-12);
  EXPECT_LT(max_sv, 1e-12);
}

// A column whose entries are so small that their squares are subnormal (a Jacobian column of a joint that
// moves no active pair's point, up to rounding: 1e-18 and smaller after the other columns' reflections):
// its Householder reflector's 2 / vᵀv overflowed to inf and made U non-finite, and the law's command NaN
// (found by the soak test, docs/soak.md; the cycle then braked, status numerical_failure).
TEST(ThinSvd, StaysFiniteOnAColumnOfSubnormalSquares) {
  for (const double tiny : {1e-155, 1e-158, 1e-160, 3e-162}) {
    for (const int m : {10, 3}) {  // tall (QR of J) and wide (QR of Jᵀ)
      RowMatrix J = RowMatrix::Zero(10, 6);
      J(0, 0) = -7.4e-5, J(1, 0) = -1.9e-4, J(3, 0) = 5.4e-3, J(6, 0) = -3.2e-2, J(6, 1) = 3.9e-2;
      J(2, 3) = 1.1e-2, J(1, 4) = 1.0e-2, J(m - 1, 5) = 0.02;
      J(0, 2) = tiny;  // the column (tall) or row entry (wide) with subnormal squares
      J(2, 2) = 0.5 * tiny;
      ThinSvd svd(10, 6);
      svd.compute(J, m);
      const int k = svd.rank();
      MatrixXd U(m, k);
      svd.U(U);
      ASSERT_TRUE(U.allFinite()) << "tiny " << tiny << " m " << m << "\n" << U;
      ASSERT_TRUE(svd.V().allFinite()) << "tiny " << tiny << " m " << m;
      ASSERT_TRUE(svd.singularValues().allFinite()) << "tiny " << tiny << " m " << m;
      const MatrixXd rec = U * svd.singularValues().asDiagonal() * svd.V().transpose();
      EXPECT_LT((rec - MatrixXd(J.topRows(m))).cwiseAbs().maxCoeff(), 1e-15) << "tiny " << tiny << " m " << m;
      const VectorXd y = VectorXd::Ones(10);
      VectorXd uty(6);
      svd.applyUt(y, uty);
      EXPECT_TRUE(uty.head(k).allFinite()) << "tiny " << tiny << " m " << m;
    }
  }
}

// ---- a robot, a few obstacles --------------------------------------------------------------------------

struct Rig {
  Model model = loadBuiltinRobot("ur5e");
  Scene scene;
  std::unique_ptr<VirtualImpedance> vic;
  std::unique_ptr<VicWorkspace> ws;
  KinematicsWorkspace kin{model};
  VectorXd q;

  // Obstacles (spheres) at `gap` from the surface of some robot bodies at configuration q.
  Rig(const std::vector<std::pair<std::string, double>>& near, RiskOptions ropt = {}, VicParams vp = {}) {
    q = model.home();
    q[1] += 0.3;
    q[2] -= 0.4;
    forwardKinematics(model, kin, q);
    const RiskSpace probe(model, Scene{});
    int k = 0;
    for (const auto& [body_name, gap] : near) {
      int body = -1;
      for (size_t i = 0; i < probe.robotBodies().size(); ++i)
        if (probe.robotBodies()[i].name == body_name) body = static_cast<int>(i);
      EXPECT_GE(body, 0) << body_name;
      const WorldShape w = robotWorldShape(probe, kin, body);
      const Vector3d mid = 0.5 * (w.a + w.b);
      const Vector3d axis = (w.b - w.a).norm() > 0 ? Vector3d((w.b - w.a).normalized()) : Vector3d::UnitZ();
      const Vector3d out = axis.cross(Vector3d(0.3, 0.5, 0.8).normalized()).normalized();
      EnvironmentBody eb;
      eb.name = "ball" + std::to_string(k++);
      eb.shape = Sphere{Vector3d::Zero(), 0.02};
      eb.pose = Isometry3d(Eigen::Translation3d(mid + out * (w.radius + 0.02 + gap)));
      scene.bodies.push_back(eb);
    }
    vic = std::make_unique<VirtualImpedance>(RiskSpace(model, scene, ropt), vp);
    ws = std::make_unique<VicWorkspace>(*vic);
  }
};

// Obstacles only, and a buffer small enough that each obstacle is near the body it is placed by.
RiskOptions onlyEnvironment(double buffer = 0.1) {
  RiskOptions o;
  o.self_collision = false;
  o.joint_limits = false;
  o.cartesian_buffer = buffer;
  return o;
}

// r̈_+ = J q̈_d + h for the commanded q̈_d.
VectorXd riskAcceleration(const VicWorkspace& ws, const VectorXd& qdd) {
  const int m = ws.risk.m;
  return ws.risk.J.topRows(m) * qdd + ws.risk.h.head(m);
}

TEST(VirtualImpedance, OnePairFollowsTheImpedanceExactly) {
  Rig s({{"upper_arm_link/upper_arm_tube", 0.04}}, onlyEnvironment());
  SceneState st(s.scene);
  std::mt19937_64 rng(test::seed());
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const VectorXd qd = test::randomVelocity(s.model, rng) * 0.3;
    const VectorXd qdd_o = VectorXd::Random(6) * 5;
    VectorXd qdd(6);
    ASSERT_EQ(step(*s.vic, *s.ws, s.q, qd, st, qdd_o, qdd), ControlStatus::Ok);
    ASSERT_EQ(s.ws->telemetry.m, 1);
    ASSERT_EQ(s.ws->telemetry.region, Region::Protected);
    const VectorXd lhs = riskAcceleration(*s.ws, qdd);
    const double rhs = -s.ws->telemetry.b_r * s.ws->risk.rdot_plus[0] - s.vic->params().gains.k_r * s.ws->risk.r_plus[0];
    worst = std::max(worst, std::abs(lhs[0] - rhs) / (1 + std::abs(rhs)));
  }
  std::printf("[ vic      ] one pair: max |J q̈_d + h + b_r ṙ_+ + k_r r_+| / (1 + |rhs|) = %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(VirtualImpedance, SeveralPairsFollowTheProjectedImpedance) {
  // m <= n with σ_min >= σ_thre: U Uᵀ (r̈_+ + b_r ṙ_+ + k_r r_+) = 0 (Eq. 24), and with full row rank the
  // impedance itself holds.
  Rig s({{"forearm_link/forearm_tube", 0.02}, {"wrist_3_link/wrist_3", 0.025}, {"upper_arm_link/upper_arm_tube", 0.02}},
          onlyEnvironment(0.04));
  SceneState st(s.scene);
  // A moving obstacle too: ṙ_env enters ṙ_+ and h.
  st.setRigid(1, s.scene.bodies[1].pose, Vector3d(0.2, -0.1, 0.3), Vector3d::Zero(), Vector3d(1, 2, -1));
  std::mt19937_64 rng(test::seed());
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const VectorXd qd = test::randomVelocity(s.model, rng) * 0.3;
    const VectorXd qdd_o = VectorXd::Random(6) * 5;
    VectorXd qdd(6);
    ASSERT_EQ(step(*s.vic, *s.ws, s.q, qd, st, qdd_o, qdd), ControlStatus::Ok);
    const int m = s.ws->telemetry.m;
    ASSERT_GE(m, 3);
    ASSERT_LE(m, 6);
    if (s.ws->telemetry.region != Region::Protected)
      for (int a = 0; a < m; ++a)
        std::printf("active %s r=%g J=%s\n", s.vic->space().pairs()[static_cast<size_t>(s.ws->risk.active[static_cast<size_t>(a)])].name.c_str(),
                    s.ws->risk.r[a], (std::ostringstream() << s.ws->risk.J.row(a)).str().c_str());
    ASSERT_EQ(s.ws->telemetry.region, Region::Protected) << "σ_min " << s.ws->telemetry.sigma_min;
    const VectorXd residual = riskAcceleration(*s.ws, qdd) + s.ws->telemetry.b_r * s.ws->risk.rdot_plus.head(m) +
                              s.vic->params().gains.k_r * s.ws->risk.r_plus.head(m);
    MatrixXd U(m, s.ws->telemetry.k);
    s.ws->svd.U(U);
    worst = std::max(worst, (U * (U.transpose() * residual)).cwiseAbs().maxCoeff());
    worst = std::max(worst, residual.cwiseAbs().maxCoeff() / (1 + s.ws->risk.r_plus.head(m).norm() * 100));
    EXPECT_GT(s.ws->risk.rdot_env.head(m).cwiseAbs().maxCoeff(), 0.0);
  }
  std::printf("[ vic      ] several pairs, moving obstacle: max |U Uᵀ(r̈_+ + b_r ṙ_+ + k_r r_+)| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(VirtualImpedance, MorePairsThanJointsKeepTheProjectedForm) {
  Rig s({{"forearm_link/forearm_tube", 0.02},
           {"forearm_link/forearm_tube", 0.05},
           {"wrist_1_link/wrist_1", 0.04},
           {"wrist_2_link/wrist_2", 0.03},
           {"wrist_3_link/wrist_3", 0.06},
           {"upper_arm_link/upper_arm_tube", 0.05},
           {"upper_arm_link/elbow", 0.04},
           {"shoulder_link/shoulder", 0.1}},
          onlyEnvironment());
  SceneState st(s.scene);
  const VectorXd qd = VectorXd::Constant(6, 0.1), qdd_o = VectorXd::Constant(6, 1.0);
  VectorXd qdd(6);
  step(*s.vic, *s.ws, s.q, qd, st, qdd_o, qdd);
  const int m = s.ws->telemetry.m;
  ASSERT_GT(m, 6);
  const VectorXd residual = riskAcceleration(*s.ws, qdd) + s.ws->telemetry.b_r * s.ws->risk.rdot_plus.head(m) +
                            s.vic->params().gains.k_r * s.ws->risk.r_plus.head(m);
  MatrixXd U(m, s.ws->telemetry.k);
  s.ws->svd.U(U);
  // Only the directions with ψ = 1 are exact; project onto those.
  MatrixXd Up(m, 0);
  for (int i = 0; i < s.ws->telemetry.k; ++i)
    if (s.ws->psi[i] == 1.0) {
      Up.conservativeResize(m, Up.cols() + 1);
      Up.col(Up.cols() - 1) = U.col(i);
    }
  ASSERT_GT(Up.cols(), 0);
  EXPECT_LT((Up.transpose() * residual).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(VirtualImpedance, NominalControllerHasNoEffectOnTheRisk) {
  // With Ψ = I: J (q̈_d − P̄ q̈_r) = J N̄ q̈_o = 0, q̈_r from Eq. 19 (static scene: h = J̇q̇).
  Rig s({{"forearm_link/forearm_tube", 0.03}, {"upper_arm_link/upper_arm_tube", 0.04}}, onlyEnvironment());
  SceneState st(s.scene);
  std::mt19937_64 rng(test::seed());
  for (int trial = 0; trial < 20; ++trial) {
    const VectorXd qd = test::randomVelocity(s.model, rng) * 0.3;
    const VectorXd qdd_o = VectorXd::Random(6) * 10;
    VectorXd qdd(6);
    step(*s.vic, *s.ws, s.q, qd, st, qdd_o, qdd);
    ASSERT_EQ(s.ws->telemetry.region, Region::Protected);
    const int m = s.ws->telemetry.m, k = s.ws->telemetry.k;
    MatrixXd U(m, k);
    s.ws->svd.U(U);
    const MatrixXd V = s.ws->svd.V();
    const VectorXd sig = s.ws->svd.singularValues();
    const double br = s.ws->telemetry.b_r, kr = s.vic->params().gains.k_r;
    const VectorXd qdd_r = -V * sig.cwiseInverse().asDiagonal() * U.transpose() * (kr * s.ws->risk.r_plus.head(m) + s.ws->risk.h.head(m)) - br * qd;
    const MatrixXd P = V * V.transpose();
    const MatrixXd J = s.ws->risk.J.topRows(m);
    EXPECT_LT((J * (qdd - P * qdd_r)).cwiseAbs().maxCoeff(), 1e-9);
    // And the same q̈_d from the paper's Eq. 22 term by term.
    const VectorXd eq22 = qdd_o - V * (sig.cwiseInverse().asDiagonal() * U.transpose() * (kr * s.ws->risk.r_plus.head(m) + s.ws->risk.h.head(m)) +
                                       V.transpose() * (qdd_o + br * qd));
    EXPECT_LT((eq22 - qdd).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(VirtualImpedance, NoActivePairGivesTheNominalCommandExactly) {
  Rig s({{"forearm_link/forearm_tube", 0.5}}, onlyEnvironment());
  SceneState st(s.scene);
  const VectorXd qdd_o = VectorXd::Random(6);
  VectorXd qdd(6);
  step(*s.vic, *s.ws, s.q, VectorXd::Constant(6, 0.2), st, qdd_o, qdd);
  EXPECT_EQ(s.ws->telemetry.m, 0);
  EXPECT_EQ(s.ws->telemetry.region, Region::Outside);
  EXPECT_TRUE((qdd.array() == qdd_o.array()).all());
}

TEST(VirtualImpedance, ContinuousAsAPairActivates) {
  // Move the obstacle in from beyond the buffer: q̈_d − q̈_o → 0 as r → 0+, monotonically.
  Rig s({{"upper_arm_link/upper_arm_tube", 0.15}}, onlyEnvironment());
  SceneState st(s.scene);
  const VectorXd qd = VectorXd::Constant(6, 0.3), qdd_o = VectorXd::Constant(6, 2.0);
  const Vector3d p0 = s.scene.bodies[0].pose.translation();
  forwardKinematics(s.model, s.kin, s.q);
  const WorldShape w = robotWorldShape(s.vic->space(), s.kin, 4);
  (void)w;
  double prev = -1;
  VectorXd qdd(6);
  for (double r : {1e-1, 1e-2, 1e-3, 1e-4, 1e-5}) {
    // Find the obstacle position with this r by bisection along the approach direction.
    const Vector3d dir = (p0 - s.kin.links[5].pose.translation()).normalized();
    (void)dir;
    double lo = -0.3, hi = 0.0;  // shift toward the robot
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      st.setStill(0, Isometry3d(Eigen::Translation3d(p0 + mid * Vector3d(s.scene.bodies[0].pose.translation() - s.kin.links[4].pose.translation()).normalized())));
      evaluate(*s.vic, *s.ws, s.q, qd, st);
      const double rr = s.ws->risk.m ? s.ws->risk.r[0] : 0.0;
      (rr > r ? lo : hi) = mid;
    }
    st.setStill(0, Isometry3d(Eigen::Translation3d(p0 + hi * Vector3d(s.scene.bodies[0].pose.translation() - s.kin.links[4].pose.translation()).normalized())));
    step(*s.vic, *s.ws, s.q, qd, st, qdd_o, qdd);
    ASSERT_EQ(s.ws->telemetry.m, 1);
    const double delta = (qdd - qdd_o).norm();
    if (prev >= 0) {
      EXPECT_LT(delta, prev);
    }
    prev = delta;
  }
  EXPECT_LT(prev, 1e-9);
}

// The law on a hand-made risk workspace: J with chosen singular values.
struct Synthetic {
  Rig s{{{"forearm_link/forearm_tube", 0.05}, {"wrist_2_link/wrist_2", 0.05}, {"wrist_3_link/wrist_3", 0.05}}, onlyEnvironment()};
  MatrixXd Ux, Vx;
  Synthetic() {
    std::mt19937_64 rng(3);
    Eigen::HouseholderQR<MatrixXd> qu(MatrixXd::Random(3, 3)), qv(MatrixXd::Random(6, 3));
    Ux = qu.householderQ() * MatrixXd::Identity(3, 3);
    Vx = qv.householderQ() * MatrixXd::Identity(6, 3);
  }
  VectorXd run(const Vector3d& sigma, double sigma_thre, BoundaryLayer layer) {
    VicParams p;
    p.sigma_threshold = sigma_thre;
    p.layer = layer;
    VirtualImpedance vic(RiskSpace(s.model, s.scene, onlyEnvironment()), p);
    VicWorkspace ws(vic);
    SceneState st(s.scene);
    evaluate(vic, ws, s.q, VectorXd::Zero(6), st);
    ws.risk.m = 3;
    ws.risk.J.topRows(3) = Ux * sigma.asDiagonal() * Vx.transpose();
    ws.risk.r_plus.head(3) << 0.3, 0.2, 0.1;
    ws.risk.rdot_plus.head(3) << 0.5, -0.5, 0.2;
    ws.risk.h.head(3) << 1, 2, 3;
    VectorXd qdd(6);
    command(vic, ws, VectorXd::Zero(6), VectorXd::Constant(6, 1.0), qdd);
    return qdd;
  }
};

TEST(VirtualImpedance, ContinuousAsASingularValueCrossesTheThreshold) {
  Synthetic syn;
  for (BoundaryLayer layer : {BoundaryLayer::Linear, BoundaryLayer::Smoothstep, BoundaryLayer::Smootherstep}) {
    double prev_jump = 1e300;
    for (double eps : {1e-2, 1e-4, 1e-6, 1e-8}) {
      const double s3 = 0.05;
      const VectorXd below = syn.run(Vector3d(2, 1, s3), s3 * (1 + eps), layer);
      const VectorXd above = syn.run(Vector3d(2, 1, s3), s3 * (1 - eps), layer);
      const double jump = (below - above).norm();
      EXPECT_LT(jump, prev_jump + 1e-12) << boundaryLayerName(layer);
      prev_jump = jump;
    }
    EXPECT_LT(prev_jump, 1e-5) << boundaryLayerName(layer);
  }
}

TEST(VirtualImpedance, BoundedAsASingularValueVanishes) {
  Synthetic syn;
  for (BoundaryLayer layer : {BoundaryLayer::Linear, BoundaryLayer::Smoothstep, BoundaryLayer::Smootherstep}) {
    double largest = 0;
    for (double s3 : {1e-2, 1e-4, 1e-6, 1e-9, 1e-12, 0.0}) {
      const VectorXd qdd = syn.run(Vector3d(2, 1, s3), 0.05, layer);
      ASSERT_TRUE(qdd.allFinite());
      largest = std::max(largest, qdd.norm());
    }
    // |y| / σ_thre + |q̈_o| bounds the linear layer (ψ/σ = 1/σ_thre); the smooth ones are smaller.
    const double y = (VectorXd(3) << -20 * 0.5 - 100 * 0.3 - 1, -20 * -0.5 - 100 * 0.2 - 2, -20 * 0.2 - 100 * 0.1 - 3).finished().norm();
    EXPECT_LT(largest, y / 0.05 + 2 * std::sqrt(6.0)) << boundaryLayerName(layer);
  }
}

TEST(VirtualImpedance, NonFiniteInputsGiveAStatusAndABrakingCommand) {
  Rig s({{"forearm_link/forearm_tube", 0.05}}, RiskOptions{});
  SceneState st(s.scene);
  const VectorXd qd = VectorXd::Constant(6, 0.5);
  VectorXd qdd(6), brake(6);
  brakingCommand(s.model, s.vic->params().brake_gain, qd, brake);
  VectorXd q = s.q;
  q[0] = std::nan("");
  EXPECT_EQ(step(*s.vic, *s.ws, q, qd, st, VectorXd::Zero(6), qdd), ControlStatus::NonFiniteState);
  EXPECT_TRUE(qdd.isApprox(brake));
  EXPECT_EQ(step(*s.vic, *s.ws, s.q, qd, st, VectorXd::Constant(6, std::nan("")), qdd), ControlStatus::NonFiniteNominal);
  EXPECT_TRUE(qdd.isApprox(brake));
  st.bodies[0].v.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(step(*s.vic, *s.ws, s.q, qd, st, VectorXd::Zero(6), qdd), ControlStatus::NonFiniteScene);
  EXPECT_TRUE(qdd.allFinite());
  VectorXd bad_qd = qd;
  bad_qd[3] = std::nan("");
  st = SceneState(s.scene);
  EXPECT_EQ(step(*s.vic, *s.ws, s.q, bad_qd, st, VectorXd::Zero(6), qdd), ControlStatus::NonFiniteState);
  EXPECT_TRUE(qdd.isZero());  // no finite velocity to brake against: hold
  // Braking respects the acceleration limits and keeps the direction (Panda has limits).
  const Model panda = loadBuiltinRobot("panda");
  const VectorXd fast = VectorXd::Constant(7, 2.0);
  VectorXd b7(7);
  brakingCommand(panda, 10.0, fast, b7);
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(b7[i]), panda.accelerationLimits()[i] + 1e-12);
  EXPECT_NEAR(b7.normalized().dot(-fast.normalized()), 1.0, 1e-12);
}

TEST(VirtualImpedance, CycleAllocatesNothing) {
  for (const char* robot : {"ur5e", "panda"}) {
    const Model model = loadBuiltinRobot(robot);
    Scene scene;
    Isometry3d person = Isometry3d::Identity();
    person.translation() = Vector3d(0.75, 0.1, -0.3);
    person.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitZ()).toRotationMatrix();
    test::addMannequin(scene, person);
    const VirtualImpedance vic(RiskSpace(model, scene), VicParams{});
    VicWorkspace ws(vic);
    SceneState st(scene);
    CartesianImpedance cart(model);
    CartesianTarget target;
    target.position = Vector3d(0.4, 0.1, 0.5);
    const VectorXd q = model.home(), qd = VectorXd::Constant(model.dof(), 0.2);
    VectorXd qdd_o(model.dof()), qdd(model.dof());
    int active = 0;
    {
      test::AllocationCounter counter;
      for (int rep = 0; rep < 20; ++rep) {
        evaluate(vic, ws, q, qd, st);
        cart.compute(model, ws.risk.kinematics, qd, target, qdd_o);
        command(vic, ws, qd, qdd_o, qdd);
        active += ws.telemetry.m;
      }
      EXPECT_EQ(counter.count(), 0u) << robot;
    }
    EXPECT_GT(active, 0) << robot;
    EXPECT_TRUE(qdd.allFinite());
  }
}

// Closed loop: a double-integrator plant, a static sphere near the UR5e's elbow inside the buffer, joint
// impedance holding the pose. The robot never reaches the obstacle and, critically damped, the risk decays
// without overshoot.
TEST(VirtualImpedance, ClosedLoopNeverEntersTheObstacleAndDecaysWithoutOvershoot) {
  Rig s({{"upper_arm_link/elbow", 0.06}}, RiskOptions{});
  SceneState st(s.scene);
  const VirtualImpedance& vic = *s.vic;
  VicWorkspace& ws = *s.ws;
  const JointImpedance hold = JointImpedance::critical(6, 4.0);
  VectorXd q = s.q, qd = VectorXd::Zero(6), qdd_o(6), qdd(6);
  const double dt = 1e-3;
  double min_d = 1e9, r_max = 0, r_prev = 1e9, rise = 0;
  int steps_active = 0;
  for (int i = 0; i < 4000; ++i) {
    evaluate(vic, ws, q, qd, st);
    hold.compute(q, qd, s.q, VectorXd::Zero(6), VectorXd::Zero(6), qdd_o);
    ASSERT_EQ(command(vic, ws, qd, qdd_o, qdd), ControlStatus::Ok);
    // The obstacle pair's risk.
    double r_obstacle = 0;
    for (int a = 0; a < ws.risk.m; ++a)
      if (vic.space().pairs()[static_cast<size_t>(ws.risk.active[static_cast<size_t>(a)])].kind == PairKind::Environment)
        r_obstacle = std::max(r_obstacle, ws.risk.r_plus[a]);
    min_d = std::min(min_d, ws.risk.min_evaluated_distance);
    r_max = std::max(r_max, r_obstacle);
    if (i > 0 && r_obstacle > r_prev) rise = std::max(rise, r_obstacle - r_prev);
    r_prev = r_obstacle;
    steps_active += ws.risk.m > 0;
    // Semi-implicit Euler.
    qd += dt * qdd;
    q += dt * qd;
  }
  std::printf("[ loop     ] min distance %.4f m, initial r_+ %.4f, final r_+ %.3g, largest rise of r_+ per step %.2e\n",
              min_d, r_max, r_prev, rise);
  EXPECT_GT(min_d, 0.0);
  EXPECT_LT(r_prev, 0.2 * r_max);
  EXPECT_LT(rise, 1e-6);  // no overshoot: once decaying, the risk does not come back up
}

}  // namespace
}  // namespace riskspace
