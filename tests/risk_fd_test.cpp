// The risk space's derivatives against finite differences of the risk itself:
//   J      against central differences of r_+(q), per pair class, in four distance bands (buffer edge,
//          middle, near contact, penetration), skipping samples where the closest features switch within
//          the difference step (counted);
//   h      (fixed witness) against the second derivative of the distance between the frozen, body-fixed
//          witness points along q(t) = q0 + t q̇, with the difference to the true second derivative
//          reported next to it; h (exact) against the true second derivative (capsule/sphere pairs);
//   ṙ_env  against the derivative of r_+ while only the obstacle moves (rigid and free-end bodies).
// The finite differences use evaluateRisk's distances only (the geometry), never its derivative code.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <map>

#include "mannequin.hpp"
#include "random_model.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/robots.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

enum Band { kEdge, kMiddle, kContact, kPenetration, kBands };
const char* bandName(int b) {
  static const char* names[] = {"buffer edge", "middle", "near contact", "penetration"};
  return names[b];
}
int bandOf(double d, double buffer) {
  if (d < 0) return kPenetration;
  if (d < 0.02) return kContact;
  if (d > 0.8 * buffer) return kEdge;
  return kMiddle;
}

// A scene of obstacles of every shape kind, placed near the robot body `target` at about `gap`.
struct ObstacleSet {
  Scene scene;
};

Scene obstaclesNear(const RiskSpace& base_space, const KinematicsWorkspace& kin, std::mt19937_64& rng, double gap) {
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  Scene sc;
  const int nb = static_cast<int>(base_space.robotBodies().size());
  for (int k = 0; k < 4; ++k) {
    const int body = std::uniform_int_distribution<int>(0, nb - 1)(rng);
    const WorldShape ws = robotWorldShape(base_space, kin, body);
    const Vector3d core = ws.a + u01(rng) * (ws.b - ws.a);
    const Vector3d dir = Vector3d(u(rng), u(rng), u(rng)).normalized();
    EnvironmentBody eb;
    eb.name = "obstacle" + std::to_string(k);
    const double size = 0.03 + 0.07 * u01(rng);
    const Vector3d c = core + dir * (ws.radius + size + gap);
    Isometry3d pose = Isometry3d::Identity();
    pose.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    pose.translation() = c;
    switch (k % 4) {
      case 0: eb.shape = Sphere{Vector3d::Zero(), size}; break;
      case 1: eb.shape = Capsule{Vector3d(0, 0, -0.1), Vector3d(0, 0, 0.1), size}; break;
      case 2: eb.shape = Box{Isometry3d::Identity(), Vector3d(size, 0.6 * size, 1.3 * size)}; break;
      default: {
        Convex cv;
        for (int i = 0; i < 8; ++i) cv.vertices.push_back(size * Vector3d(u(rng), u(rng), u(rng)).normalized());
        eb.shape = cv;
      }
    }
    eb.pose = pose;
    sc.bodies.push_back(eb);
  }
  return sc;
}

struct PairKey {
  int pair;
  FeatureId fa, fb;
  bool overlap;
  bool operator==(const PairKey& o) const { return fa == o.fa && fb == o.fb && overlap == o.overlap; }
};

// r_+ of pair k (or NaN when inactive), with its features.
double rPlusOf(const RiskSpace& space, RiskWorkspace& ws, int k, PairKey* key) {
  for (int i = 0; i < ws.m; ++i)
    if (ws.active[static_cast<size_t>(i)] == k) {
      const PairState& ps = ws.pairs[static_cast<size_t>(k)];
      if (key) *key = {k, ps.geometry.feature_a, ps.geometry.feature_b, ps.geometry.cores_overlap};
      return ws.r_plus[i];
    }
  (void)space;
  return std::numeric_limits<double>::quiet_NaN();
}

struct Tally {
  long checked = 0, skipped = 0;
  double max_err = 0, max_scale = 0;
};

TEST(RiskFiniteDifferences, JacobianPerPairClassAndBand) {
  const Model model = loadBuiltinRobot("ur5e");
  std::mt19937_64 rng(test::seed());
  const int samples = test::samples(300);
  std::map<std::pair<PairKind, int>, Tally> tally;
  const RiskSpace probe(model, Scene{});
  KinematicsWorkspace kin(model);
  for (int s = 0; s < samples; ++s) {
    const VectorXd q = test::randomConfiguration(model, rng);
    forwardKinematics(model, kin, q);
    const double gap = std::vector<double>{-0.03, 0.005, 0.1, 0.22}[static_cast<size_t>(s % 4)];
    const Scene sc = obstaclesNear(probe, kin, rng, gap);
    RiskOptions opt;
    opt.exclude_overlapping = true;
    const RiskSpace space(model, sc, opt);
    RiskWorkspace ws(space), wp(space);
    const SceneState st(sc);
    const VectorXd qd = VectorXd::Zero(model.dof());
    evaluateRisk(space, ws, q, qd, st);
    for (int i = 0; i < ws.m; ++i) {
      const int k = ws.active[static_cast<size_t>(i)];
      const RiskPair& p = space.pairs()[static_cast<size_t>(k)];
      const double d = ws.pairs[static_cast<size_t>(k)].distance;
      Tally& t = tally[{p.kind, bandOf(d, p.buffer)}];
      PairKey key0{}, key{};
      rPlusOf(space, ws, k, &key0);
      bool skip = false;
      Eigen::RowVectorXd fd(model.dof());
      const double hstep = 1e-6;
      for (int j = 0; j < model.dof() && !skip; ++j) {
        VectorXd qp = q, qm = q;
        qp[j] += hstep;
        qm[j] -= hstep;
        evaluateRisk(space, wp, qp, qd, st);
        const double rp = rPlusOf(space, wp, k, &key);
        if (std::isnan(rp) || !(key == key0)) skip = true;
        evaluateRisk(space, wp, qm, qd, st);
        const double rm = rPlusOf(space, wp, k, &key);
        if (std::isnan(rm) || !(key == key0)) skip = true;
        fd[j] = (rp - rm) / (2 * hstep);
      }
      if (skip) {
        ++t.skipped;
        continue;
      }
      ++t.checked;
      const double err = (ws.J.row(i) - fd).cwiseAbs().maxCoeff();
      t.max_err = std::max(t.max_err, err);
      t.max_scale = std::max(t.max_scale, fd.cwiseAbs().maxCoeff());
      EXPECT_LT(err, 1e-6 * (1 + fd.cwiseAbs().maxCoeff())) << p.name << " d=" << d;
    }
  }
  long checked_env = 0, checked_self = 0, checked_joint = 0;
  for (const auto& [key, t] : tally) {
    std::printf("[ fd J     ] %-11s %-12s checked %5ld skipped (feature switch) %4ld  max |J - fd| %.2e  (|J| up to %.3g)\n",
                pairKindName(key.first), bandName(key.second), t.checked, t.skipped, t.max_err, t.max_scale);
    if (key.first == PairKind::Environment) checked_env += t.checked;
    if (key.first == PairKind::Self) checked_self += t.checked;
    if (key.first == PairKind::JointUpper || key.first == PairKind::JointLower) checked_joint += t.checked;
  }
  // Every environment band was exercised, and the other classes too.
  for (int b = 0; b < kBands; ++b) EXPECT_GT((tally[std::make_pair(PairKind::Environment, b)].checked), 0) << bandName(b);
  EXPECT_GT(checked_self, 0);
  EXPECT_GT(checked_joint, 0);
}

// Obstacle motion along t: constant linear and angular acceleration (rigid), or constant end-point
// accelerations (free ends).
struct Trajectory {
  Isometry3d pose0;
  Vector3d v, a, axis;
  double w, dw;
  bool free_ends;
  Vector3d p0, p1, v0, v1, a0, a1;
  void apply(SceneState& st, int body, double t) const {
    if (free_ends) {
      st.setEnds(body, p0 + v0 * t + 0.5 * a0 * t * t, p1 + v1 * t + 0.5 * a1 * t * t, v0 + a0 * t, v1 + a1 * t, a0, a1);
    } else {
      Isometry3d pose = pose0;
      pose.translation() += v * t + 0.5 * a * t * t;
      pose.linear() = Eigen::AngleAxisd(w * t + 0.5 * dw * t * t, axis).toRotationMatrix() * pose0.linear();
      st.setRigid(body, pose, v + a * t, axis * (w + dw * t), a, axis * dw);
    }
  }
};

struct BiasTally {
  long checked = 0, skipped = 0;
  double fixed_vs_frozen = 0, exact_vs_true = 0, fixed_vs_true = 0, scale = 0, env_rate = 0;
  long env_checked = 0;
};

TEST(RiskFiniteDifferences, BiasTermsAndEnvironmentRate) {
  const Model model = loadBuiltinRobot("ur5e");
  std::mt19937_64 rng(test::seed() + 1);
  std::uniform_real_distribution<double> u(-1, 1);
  const int samples = test::samples(300);
  const RiskSpace probe(model, Scene{});
  KinematicsWorkspace kin(model);
  std::map<std::string, BiasTally> tally;  // by pair class and shape
  for (int s = 0; s < samples; ++s) {
    const VectorXd q0 = test::randomConfiguration(model, rng);
    const VectorXd qd = test::randomVelocity(model, rng) * 0.5;
    forwardKinematics(model, kin, q0);
    Scene sc = obstaclesNear(probe, kin, rng, 0.02 + 0.15 * (0.5 + 0.5 * u(rng)));
    // Every other sample, the capsule obstacle has free ends (a limb).
    const int free_body = s % 2 ? 1 : -1;
    RiskOptions exact;
    exact.bias = RiskBias::Exact;  // h is the exact one; h_fixed is always there too
    const RiskSpace space(model, sc, exact);
    std::vector<Trajectory> traj(sc.bodies.size());
    for (size_t b = 0; b < sc.bodies.size(); ++b) {
      Trajectory& tr = traj[b];
      tr.pose0 = sc.bodies[b].pose;
      tr.v = 0.5 * Vector3d(u(rng), u(rng), u(rng));
      tr.a = 2.0 * Vector3d(u(rng), u(rng), u(rng));
      tr.axis = Vector3d(u(rng), u(rng), u(rng)).normalized();
      tr.w = u(rng);
      tr.dw = 3 * u(rng);
      tr.free_ends = static_cast<int>(b) == free_body;
      if (tr.free_ends) {
        const auto& c = std::get<Capsule>(sc.bodies[b].shape);
        tr.p0 = tr.pose0 * c.a;
        tr.p1 = tr.pose0 * c.b;
        tr.v0 = 0.4 * Vector3d(u(rng), u(rng), u(rng));
        tr.v1 = 0.4 * Vector3d(u(rng), u(rng), u(rng));
        tr.a0 = 2 * Vector3d(u(rng), u(rng), u(rng));
        tr.a1 = 2 * Vector3d(u(rng), u(rng), u(rng));
      }
    }
    SceneState st(sc);
    auto sceneAt = [&](double t) {
      for (size_t b = 0; b < sc.bodies.size(); ++b) traj[b].apply(st, static_cast<int>(b), t);
      st.time = t;
      return st;
    };
    RiskWorkspace ws(space), wp(space);
    const SceneState s0 = sceneAt(0);
    evaluateRisk(space, ws, q0, qd, s0);
    for (int i = 0; i < ws.m; ++i) {
      const int k = ws.active[static_cast<size_t>(i)];
      const RiskPair& p = space.pairs()[static_cast<size_t>(k)];
      if (p.kind != PairKind::Environment && p.kind != PairKind::Self) continue;
      const PairState ps0 = ws.pairs[static_cast<size_t>(k)];
      const WorldShape& B0 = p.kind == PairKind::Self ? ws.robot_shapes[static_cast<size_t>(p.body_b)]
                                                       : ws.env_shapes[static_cast<size_t>(p.body_b)];
      const std::string cls = std::string(pairKindName(p.kind)) + " vs " +
                              (p.kind == PairKind::Self ? "capsule" : shapeKindName(sc.bodies[static_cast<size_t>(p.body_b)].shape)) +
                              (p.kind == PairKind::Environment && p.body_b == free_body ? " (free ends)" : "");
      BiasTally& t = tally[cls];
      // Body-fixed witness points, frozen: link-frame coordinates on the robot; body-frame or
      // segment-fraction coordinates on the obstacle.
      const int la = space.robotBodies()[static_cast<size_t>(p.body_a)].link;
      const Vector3d ca_local = ws.kinematics.links[static_cast<size_t>(la)].pose.inverse() * ps0.geometry.core_a;
      int lb = -1;
      Vector3d cb_local = Vector3d::Zero();
      if (p.kind == PairKind::Self) {
        lb = space.robotBodies()[static_cast<size_t>(p.body_b)].link;
        cb_local = ws.kinematics.links[static_cast<size_t>(lb)].pose.inverse() * ps0.geometry.core_b;
      } else if (!traj[static_cast<size_t>(p.body_b)].free_ends) {
        cb_local = s0.bodies[static_cast<size_t>(p.body_b)].pose.inverse() * ps0.geometry.core_b;
      }
      const double frac = ps0.geometry.param_b;
      const double radii = ws.robot_shapes[static_cast<size_t>(p.body_a)].radius + B0.radius;
      const double db = p.buffer;
      const Shaped sh0 = shapeRisk(space.options().shaping, ps0.r);
      // Along t: the true r_+ and the frozen-witness r_+ at t = -ht, 0, ht, then at +/- 1e-6 for the rate.
      // The step follows the core distance: near-crossing cores make the fourth derivative ~ v^4 / rho^3
      // (after the Richardson step below the truncation error is O((|v| ht / rho)^4), negligible at
      // 2 % of rho per unit speed; a smaller step only raises the round-off floor, ~ 1 / ht^2).
      const double ht = std::clamp(2e-2 * std::abs(ps0.geometry.core_distance), 1e-6, 1e-4);
      // Samples at t = -h, 0, h, then ±1e-6 (the rate), then ±h/2 (Richardson extrapolation of the
      // second difference: O(h⁴) instead of O(h²)).
      const double times[7] = {-ht, 0, ht, -1e-6, 1e-6, -0.5 * ht, 0.5 * ht};
      double r_true[7], r_frozen[7];
      bool skip = false;
      for (int j = 0; j < 7; ++j) {
        const double tt = times[j];
        const VectorXd q = q0 + tt * qd;
        const SceneState st_t = sceneAt(tt);
        evaluateRisk(space, wp, q, qd, st_t);
        PairKey key{};
        r_true[j] = rPlusOf(space, wp, k, &key);
        const PairState& pt = wp.pairs[static_cast<size_t>(k)];
        if (std::isnan(r_true[j]) || pt.geometry.feature_a != ps0.geometry.feature_a ||
            pt.geometry.feature_b != ps0.geometry.feature_b || pt.geometry.cores_overlap != ps0.geometry.cores_overlap)
          skip = true;
        const Vector3d ca = wp.kinematics.links[static_cast<size_t>(la)].pose * ca_local;
        Vector3d cb;
        if (p.kind == PairKind::Self) cb = wp.kinematics.links[static_cast<size_t>(lb)].pose * cb_local;
        else if (traj[static_cast<size_t>(p.body_b)].free_ends) {
          const BodyMotion& bm = st_t.bodies[static_cast<size_t>(p.body_b)];
          cb = bm.p0 + frac * (bm.p1 - bm.p0);
        } else {
          cb = st_t.bodies[static_cast<size_t>(p.body_b)].pose * cb_local;
        }
        // The frozen points' signed distance along the pair's normal at t = 0 (so that overlapping
        // cores keep their sign): d = n0 . (cb - ca) - radii, the same distance to first order.
        const double rho = ps0.geometry.cores_overlap ? ps0.geometry.normal.dot(cb - ca) : (cb - ca).norm();
        const double rr = (db - (rho - radii)) / db;
        r_frozen[j] = shapeRisk(space.options().shaping, rr).phi;
      }
      // (Cores closer than the floor on the curvature term's distance are not compared either.)
      if (skip || (!ps0.geometry.cores_overlap && ps0.geometry.core_distance < space.options().min_core_distance)) {
        ++t.skipped;
        continue;
      }
      ++t.checked;
      auto second = [&](const double* r) {
        const double coarse = (r[2] - 2 * r[1] + r[0]) / (ht * ht);
        const double fine = (r[6] - 2 * r[1] + r[5]) / (0.25 * ht * ht);
        return (4 * fine - coarse) / 3;
      };
      const double acc_true = second(r_true);
      const double acc_frozen = second(r_frozen);
      // r̈_+ = J q̈ + h with q̈ = 0 along the path.
      // Tolerances: relative to the value, plus the second difference's own round-off. Each r_+ carries
      // the distance's round-off, a few ulps of the coordinates (metres, up to about 1), scaled by
      // |φ'(r)| / d̄, on top of r_+'s own; the Richardson combination of the two second differences
      // multiplies it by (4·16 + 4) / 3 ≈ 23, over ht². (A self pair whose cores stay a constant 4.7 mm
      // apart, deep in penetration, has r̈_+ = 0 and an exact h of 1e-8, while the differences of its
      // r_+ = 27 read 7e-3: round-off amplified by |φ'| / d̄ = 540, which an estimate from |r_+| alone
      // missed.)
      const double geometry_ulps = 16 * 2.2e-16 * 2.0;
      const double r_roundoff = std::abs(sh0.dphi) * geometry_ulps / db + 4 * 2.2e-16 * (1 + std::abs(r_true[1]));
      const double roundoff = 23 * r_roundoff / (ht * ht);
      const double scale = 1 + std::abs(acc_true), scale_frozen = 1 + std::abs(acc_frozen);
      t.scale = std::max(t.scale, std::abs(acc_true));
      t.fixed_vs_frozen = std::max(t.fixed_vs_frozen, std::abs(ws.h_fixed[i] - acc_frozen) / scale_frozen);
      t.fixed_vs_true = std::max(t.fixed_vs_true, std::abs(ws.h_fixed[i] - acc_true) / scale);
      EXPECT_LT(std::abs(ws.h_fixed[i] - acc_frozen), 2e-4 * scale_frozen + roundoff)
          << cls << " " << p.name << " d=" << ps0.distance << " rho=" << ps0.geometry.core_distance
          << " overlap=" << ps0.geometry.cores_overlap << " h_fixed=" << ws.h_fixed[i] << " frozen=" << acc_frozen
          << " true=" << acc_true << " r=" << ps0.r;
      const bool primitive = (B0.kind == ShapeKind::Capsule || B0.kind == ShapeKind::Sphere) && !ps0.geometry.cores_overlap &&
                             ps0.geometry.core_distance > space.options().min_core_distance;
      if (primitive) {
        t.exact_vs_true = std::max(t.exact_vs_true, std::abs(ws.h[i] - acc_true) / scale);
        EXPECT_LT(std::abs(ws.h[i] - acc_true), 2e-4 * scale + roundoff)
            << cls << " " << p.name << " rho=" << ps0.geometry.core_distance << " s=" << ps0.geometry.param_a << " t="
            << ps0.geometry.param_b << " h=" << ws.h[i] << " true=" << acc_true << " fixed=" << ws.h_fixed[i] << " ht=" << ht;
      }
      // ṙ_+ = J q̇ + ṙ_env: the velocity term from central differences of the true r_+.
      const double rate = (r_true[4] - r_true[3]) / 2e-6;
      EXPECT_LT(std::abs(ws.rdot_plus[i] - rate), 1e-6 * (1 + std::abs(rate))) << cls << " " << p.name;
    }
    // ṙ_env alone: the robot holds still (q̇ = 0), only the obstacles move.
    RiskWorkspace w0(space);
    const VectorXd zero = VectorXd::Zero(model.dof());
    evaluateRisk(space, w0, q0, zero, s0);
    for (int i = 0; i < w0.m; ++i) {
      const int k = w0.active[static_cast<size_t>(i)];
      const RiskPair& p = space.pairs()[static_cast<size_t>(k)];
      if (p.kind != PairKind::Environment) continue;
      double rr[2];
      bool skip = false;
      for (int j = 0; j < 2; ++j) {
        const SceneState st_t = sceneAt(j == 0 ? -1e-6 : 1e-6);
        evaluateRisk(space, wp, q0, zero, st_t);
        PairKey key{};
        rr[j] = rPlusOf(space, wp, k, &key);
        if (std::isnan(rr[j])) skip = true;
      }
      if (skip) continue;
      const double fd = (rr[1] - rr[0]) / 2e-6;
      const std::string cls = std::string("environment vs ") + shapeKindName(sc.bodies[static_cast<size_t>(p.body_b)].shape) +
                              (p.body_b == free_body ? " (free ends)" : "");
      BiasTally& t = tally[cls];
      ++t.env_checked;
      t.env_rate = std::max(t.env_rate, std::abs(w0.rdot_env[i] - fd));
      EXPECT_LT(std::abs(w0.rdot_env[i] - fd), 1e-6 * (1 + std::abs(fd))) << cls;
      EXPECT_NEAR(w0.rdot_plus[i], w0.rdot_env[i], 1e-15);  // q̇ = 0: all of ṙ_+ is the environment's
    }
  }
  for (const auto& [cls, t] : tally)
    std::printf("[ fd h     ] %-32s checked %5ld skipped %4ld | h_fixed vs frozen-witness fd %.1e | h_fixed vs true fd "
                "%.1e | h_exact vs true fd %.1e (relative to 1 + |r̈|; true |r̈| up to %.3g) | ṙ_env vs fd %.1e (%ld)\n",
                cls.c_str(), t.checked, t.skipped, t.fixed_vs_frozen, t.fixed_vs_true, t.exact_vs_true, t.scale, t.env_rate,
                t.env_checked);
  EXPECT_GT(tally["environment vs capsule"].checked, 0);
  EXPECT_GT(tally["environment vs capsule (free ends)"].checked + tally["environment vs sphere"].checked, 0);
}

}  // namespace
}  // namespace riskspace
