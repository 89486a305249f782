// Distances against FCL (an independent implementation), on seeded random pairs of every combination of
// sphere, capsule, box and convex hull, with degenerate cases: zero-length capsules, parallel segments,
// touching, penetrating, one body inside the other.
//
// FCL is used through its libccd GJK solver with the iteration tolerance at 1e-9 (plus its analytic
// sphere/capsule/box specialisations). Separated pairs are compared with FCL's distance; overlapping pairs
// with FCL's signed distance (libccd's EPA); witness points where the closest points are unique (pairs
// generated in general position; degenerate categories are excluded from the witness comparison).
#include <gtest/gtest.h>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/detail/gjk_solver_libccd.h>

#include <csetjmp>
#include <csignal>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>

#include "riskspace/geometry.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

enum class Kind { Sphere, Capsule, Box, Convex };
const char* name(Kind k) {
  switch (k) {
    case Kind::Sphere: return "sphere";
    case Kind::Capsule: return "capsule";
    case Kind::Box: return "box";
    case Kind::Convex: return "convex";
  }
  return "?";
}

// A convex hull in general position (random points on a random ellipsoid) with its triangular faces,
// oriented outward (FCL needs the faces; riskspace uses the vertices only).
struct Hull {
  Convex shape;
  std::shared_ptr<std::vector<Vector3d>> vertices;
  std::shared_ptr<std::vector<int>> faces;
  int num_faces = 0;
};

Hull randomHull(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1), axis(0.03, 0.25);
  std::uniform_int_distribution<int> count(5, 14);
  const Vector3d scale(axis(rng), axis(rng), axis(rng));
  Hull h;
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    Vector3d d(u(rng), u(rng), u(rng));
    while (d.norm() < 0.1) d = Vector3d(u(rng), u(rng), u(rng));
    h.shape.vertices.push_back(d.normalized().cwiseProduct(scale));
  }
  Vector3d c = Vector3d::Zero();
  for (const auto& v : h.shape.vertices) c += v;
  c /= n;
  h.faces = std::make_shared<std::vector<int>>();
  const auto& V = h.shape.vertices;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Vector3d nrm = (V[j] - V[i]).cross(V[k] - V[i]);
        int pos = 0, neg = 0;
        for (int m = 0; m < n; ++m) {
          if (m == i || m == j || m == k) continue;
          const double s = nrm.dot(V[m] - V[i]);
          pos += s > 0;
          neg += s < 0;
        }
        if (pos && neg) continue;
        const bool outward = nrm.dot(V[i] - c) > 0;
        h.faces->insert(h.faces->end(), {3, i, outward ? j : k, outward ? k : j});
        ++h.num_faces;
      }
  h.vertices = std::make_shared<std::vector<Vector3d>>(V);
  return h;
}

Isometry3d randomPose(std::mt19937_64& rng, double spread) {
  std::uniform_real_distribution<double> u(-1, 1);
  Isometry3d t = Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  t.translation() = spread * Vector3d(u(rng), u(rng), u(rng));
  return t;
}

// One body, in both libraries' terms.
struct Body {
  Kind kind;
  WorldShape ours;
  std::shared_ptr<fcl::ShapeBased> fcl_shape;
  Isometry3d fcl_pose = Isometry3d::Identity();
  const Hull* hull = nullptr;
};

Body makeBody(Kind kind, std::mt19937_64& rng, const std::vector<Hull>& hulls, bool zero_length, double size = 1.0) {
  std::uniform_real_distribution<double> r(0.02, 0.2), len(0.05, 0.6), half(0.02, 0.3);
  Body b;
  b.kind = kind;
  const Isometry3d pose = randomPose(rng, 0.5);
  switch (kind) {
    case Kind::Sphere: {
      const double rad = size * r(rng);
      b.ours = WorldShape::sphere(pose.translation(), rad);
      b.fcl_shape = std::make_shared<fcl::Sphered>(rad);
      b.fcl_pose = pose;
      break;
    }
    case Kind::Capsule: {
      const double rad = size * r(rng), l = zero_length ? 0.0 : size * len(rng);
      const Vector3d axis = pose.linear().col(2);
      b.ours = WorldShape::capsule(pose.translation() - 0.5 * l * axis, pose.translation() + 0.5 * l * axis, rad);
      b.fcl_shape = std::make_shared<fcl::Capsuled>(rad, l);
      b.fcl_pose = pose;
      break;
    }
    case Kind::Box: {
      const Vector3d hx = size * Vector3d(half(rng), half(rng), half(rng));
      b.ours = WorldShape::box(pose, hx);
      b.fcl_shape = std::make_shared<fcl::Boxd>(2 * hx);
      b.fcl_pose = pose;
      break;
    }
    case Kind::Convex: {
      b.hull = &hulls[std::uniform_int_distribution<size_t>(0, hulls.size() - 1)(rng)];
      b.ours = WorldShape::convex(pose, b.hull->shape);
      b.fcl_shape = std::make_shared<fcl::Convexd>(b.hull->vertices, b.hull->num_faces, b.hull->faces);
      b.fcl_pose = pose;
      break;
    }
  }
  return b;
}

// The same body with its radius removed (its core): FCL's GJK on curved support functions stops at its
// tolerance, while on cores (points, segments, boxes, hulls) it converges exactly.
Body coreOf(const Body& b) {
  Body c = b;
  if (b.kind == Kind::Sphere) c.fcl_shape = std::make_shared<fcl::Sphered>(0.0);
  if (b.kind == Kind::Capsule)
    c.fcl_shape = std::make_shared<fcl::Capsuled>(0.0, static_cast<const fcl::Capsuled&>(*b.fcl_shape).lz);
  c.ours.radius = 0.0;
  return c;
}

// Moves body b rigidly by `delta` (in both representations).
void translate(Body& b, const Vector3d& delta) {
  b.ours.a += delta;
  b.ours.b += delta;
  b.fcl_pose.translation() += delta;
}

template <class S1, class S2>
bool fclQuery(const fcl::detail::GJKSolver_libccd<double>& solver, const S1& s1, const Isometry3d& t1, const S2& s2,
              const Isometry3d& t2, bool signed_distance, double* d, Vector3d* p1, Vector3d* p2) {
  if (signed_distance) return solver.shapeSignedDistance(s1, t1, s2, t2, d, p1, p2);
  return solver.shapeDistance(s1, t1, s2, t2, d, p1, p2);
}

template <class S1>
bool fclDispatch2(const fcl::detail::GJKSolver_libccd<double>& solver, const S1& s1, const Isometry3d& t1, const Body& b,
                  bool sd, double* d, Vector3d* p1, Vector3d* p2) {
  switch (b.kind) {
    case Kind::Sphere: return fclQuery(solver, s1, t1, static_cast<const fcl::Sphered&>(*b.fcl_shape), b.fcl_pose, sd, d, p1, p2);
    case Kind::Capsule: return fclQuery(solver, s1, t1, static_cast<const fcl::Capsuled&>(*b.fcl_shape), b.fcl_pose, sd, d, p1, p2);
    case Kind::Box: return fclQuery(solver, s1, t1, static_cast<const fcl::Boxd&>(*b.fcl_shape), b.fcl_pose, sd, d, p1, p2);
    case Kind::Convex: return fclQuery(solver, s1, t1, static_cast<const fcl::Convexd&>(*b.fcl_shape), b.fcl_pose, sd, d, p1, p2);
  }
  return false;
}

bool fclDistance(const fcl::detail::GJKSolver_libccd<double>& solver, const Body& a, const Body& b, bool sd, double* d,
                 Vector3d* p1, Vector3d* p2) {
  switch (a.kind) {
    case Kind::Sphere: return fclDispatch2(solver, static_cast<const fcl::Sphered&>(*a.fcl_shape), a.fcl_pose, b, sd, d, p1, p2);
    case Kind::Capsule: return fclDispatch2(solver, static_cast<const fcl::Capsuled&>(*a.fcl_shape), a.fcl_pose, b, sd, d, p1, p2);
    case Kind::Box: return fclDispatch2(solver, static_cast<const fcl::Boxd&>(*a.fcl_shape), a.fcl_pose, b, sd, d, p1, p2);
    case Kind::Convex: return fclDispatch2(solver, static_cast<const fcl::Convexd&>(*a.fcl_shape), a.fcl_pose, b, sd, d, p1, p2);
  }
  return false;
}

// Debian's FCL is built with assertions, and libccd's EPA asserts (ComputeVisiblePatch:
// isOutsidePolytopeFace) on some polytope pairs, which aborts the process. Its signed-distance queries run
// under a SIGABRT handler that jumps back here: such a pair is counted as "FCL aborted" and not compared
// (what FCL allocated for it leaks). Seen once in ~10⁶ box-box overlaps (seed 24573245).
sigjmp_buf g_fcl_abort;
volatile std::sig_atomic_t g_in_fcl = 0;
extern "C" void onFclAbort(int) {
  if (g_in_fcl) siglongjmp(g_fcl_abort, 1);
  std::signal(SIGABRT, SIG_DFL);
  std::raise(SIGABRT);
}

// false when FCL aborted.
bool guardedFclSignedDistance(const fcl::detail::GJKSolver_libccd<double>& solver, const Body& a, const Body& b, double* d,
                              Vector3d* p1, Vector3d* p2) {
  struct sigaction sa {}, old {};
  sa.sa_handler = onFclAbort;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGABRT, &sa, &old);
  bool ok = true;
  if (sigsetjmp(g_fcl_abort, 1) == 0) {
    g_in_fcl = 1;
    fclDistance(solver, a, b, true, d, p1, p2);
  } else {
    ok = false;
  }
  g_in_fcl = 0;
  sigaction(SIGABRT, &old, nullptr);
  return ok;
}

enum class Case { General, Touching, Penetrating, Inside, Parallel, ZeroLength, kCount };
const char* caseName(Case c) {
  switch (c) {
    case Case::General: return "general";
    case Case::Touching: return "touching";
    case Case::Penetrating: return "penetrating";
    case Case::Inside: return "inside";
    case Case::Parallel: return "parallel";
    case Case::ZeroLength: return "zero-length";
    default: return "?";
  }
}

struct Stats {
  long separated = 0, overlapping = 0, witnesses = 0;
  double max_sep_err = 0, max_pen_err = 0, max_witness_err = 0, max_consistency = 0;
  long pen_compared = 0, fcl_aborted = 0;
  long cores_apart = 0, cores_overlapping = 0;
  double max_core_err = 0, max_core_pen_err = 0, max_target_err = 0;
  std::array<long, static_cast<size_t>(Case::kCount)> per_case{};
};

class FclComparison : public ::testing::TestWithParam<std::pair<Kind, Kind>> {};

TEST_P(FclComparison, DistancesAndWitnessPointsAgree) {
  const auto [ka, kb] = GetParam();
  std::mt19937_64 rng(test::seed() + 17 * static_cast<unsigned>(ka) + static_cast<unsigned>(kb));
  std::vector<Hull> hulls;
  for (int i = 0; i < 48; ++i) hulls.push_back(randomHull(rng));
  fcl::detail::GJKSolver_libccd<double> solver;
  // FCL's GJK stops when an iteration improves by less than this. At 1e-9 it stopped up to 7e-8 short on
  // nearly touching hulls (convex-convex, measured); at 1e-12 it converges on these cores to rounding.
  solver.distance_tolerance = 1e-12;
  solver.max_distance_iterations = 10000;
  const int n = test::samples(100000);
  Stats st;
  std::uniform_real_distribution<double> unit(0, 1);
  for (int i = 0; i < n; ++i) {
    // Pick a case that makes sense for this pair.
    Case c = static_cast<Case>(i % static_cast<int>(Case::kCount));
    const bool capsules = ka == Kind::Capsule && kb == Kind::Capsule;
    const bool any_capsule = ka == Kind::Capsule || kb == Kind::Capsule;
    if (c == Case::Parallel && !capsules) c = Case::General;
    if (c == Case::ZeroLength && !any_capsule) c = Case::Touching;
    Body a = makeBody(ka, rng, hulls, c == Case::ZeroLength && ka == Kind::Capsule);
    Body b = makeBody(kb, rng, hulls, c == Case::ZeroLength && kb == Kind::Capsule, c == Case::Inside ? 0.2 : 1.0);
    if (c == Case::Parallel) {  // b's segment along a's, shifted sideways and along
      const Vector3d u = (a.ours.b - a.ours.a).normalized();
      const Vector3d side = u.cross(Vector3d(unit(rng), unit(rng), unit(rng))).normalized();
      const double l = (b.ours.b - b.ours.a).norm(), sgn = unit(rng) < 0.5 ? -1.0 : 1.0;
      const Vector3d mid = 0.5 * (a.ours.a + a.ours.b) + (0.3 * unit(rng) + 0.01) * side + (unit(rng) - 0.5) * 0.6 * u;
      b.ours.a = mid - 0.5 * l * sgn * u;
      b.ours.b = mid + 0.5 * l * sgn * u;
      b.fcl_pose.translation() = mid;
      b.fcl_pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), sgn * u).toRotationMatrix();
    }
    if (c == Case::Inside)  // into A, near its centre (not exactly: FCL's GJK starts along the centre offset)
      translate(b, a.ours.a - b.ours.a + 0.2 * (a.ours.b - a.ours.a) +
                       0.01 * Vector3d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5));
    double target = std::numeric_limits<double>::quiet_NaN();
    if (c == Case::Touching || c == Case::Penetrating) {
      // Moving B by delta along the normal changes a positive distance by exactly delta (the old witness
      // pair gets delta closer, and no pair can gain more than delta).
      const DistanceResult r0 = distance(a.ours, b.ours);
      target = c == Case::Touching ? (unit(rng) - 0.5) * 2e-6 : -0.02 * unit(rng) - 1e-4;
      translate(b, (target - r0.distance) * r0.normal);
      if (r0.distance < 0) target = std::numeric_limits<double>::quiet_NaN();
    }
    ++st.per_case[static_cast<size_t>(c)];
    const DistanceResult r = distance(a.ours, b.ours);
    if (target >= 0) {
      st.max_target_err = std::max(st.max_target_err, std::abs(r.distance - target));
      EXPECT_NEAR(r.distance, target, 1e-12) << name(ka) << "-" << name(kb) << " touching by construction";
    }
    // Self-consistency: point_b - point_a = distance * normal, unit normal.
    st.max_consistency = std::max(st.max_consistency, (r.point_b - r.point_a - r.distance * r.normal).norm());
    st.max_consistency = std::max(st.max_consistency, std::abs(r.normal.norm() - 1.0));
    double d_fcl = 0;
    Vector3d p1 = Vector3d::Zero(), p2 = Vector3d::Zero();
    // 1. The cores, always: distance when apart, signed distance (FCL's EPA) when they overlap.
    {
      const Body ca = coreOf(a), cb = coreOf(b);
      const bool apart = r.core_distance > 1e-7;
      if (apart || r.core_distance < -1e-4) {
        if (apart) fclDistance(solver, ca, cb, false, &d_fcl, &p1, &p2);
        else if (!guardedFclSignedDistance(solver, ca, cb, &d_fcl, &p1, &p2)) {
          ++st.fcl_aborted;
          continue;
        }
        const double err = std::abs(d_fcl - r.core_distance);
        (apart ? st.max_core_err : st.max_core_pen_err) = std::max(apart ? st.max_core_err : st.max_core_pen_err, err);
        ++(apart ? st.cores_apart : st.cores_overlapping);
        EXPECT_LT(err, 1e-9) << name(ka) << "-" << name(kb) << " " << caseName(c) << " cores: ours " << r.core_distance
                             << " fcl " << d_fcl;
        if (apart && c == Case::General) {
          ++st.witnesses;
          const double werr = std::max((p1 - r.core_a).norm(), (p2 - r.core_b).norm());
          st.max_witness_err = std::max(st.max_witness_err, werr);
          EXPECT_LT(werr, 1e-6) << name(ka) << "-" << name(kb) << " witness";
        }
      }
    }
    // 2. The whole shapes, where FCL's answer is exact: its analytic sphere/capsule/box pairs when apart,
    //    and polytope pairs (box, hull) by GJK/EPA either way.
    const bool curved = ka == Kind::Sphere || ka == Kind::Capsule || kb == Kind::Sphere || kb == Kind::Capsule;
    const bool analytic = (ka == Kind::Sphere || ka == Kind::Capsule) && (kb == Kind::Sphere || kb == Kind::Capsule);
    const bool fcl_exact_apart = !curved || analytic || (ka == Kind::Sphere && kb == Kind::Box);
    if (r.distance > 1e-7 && fcl_exact_apart) {
      ++st.separated;
      fclDistance(solver, a, b, false, &d_fcl, &p1, &p2);
      const double err = std::abs(d_fcl - r.distance);
      st.max_sep_err = std::max(st.max_sep_err, err);
      EXPECT_LT(err, 1e-9) << name(ka) << "-" << name(kb) << " " << caseName(c) << " ours " << r.distance << " fcl " << d_fcl;
    } else if (r.distance < -1e-7) {
      ++st.overlapping;
      // FCL's capsule-capsule formula is signed (its sphere formulas return -1 when overlapping).
      if (ka == Kind::Capsule && kb == Kind::Capsule && !r.cores_overlap) {
        fclDistance(solver, a, b, false, &d_fcl, &p1, &p2);
        const double err = std::abs(d_fcl - r.distance);
        st.max_pen_err = std::max(st.max_pen_err, err);
        ++st.pen_compared;
        EXPECT_LT(err, 1e-9) << name(ka) << "-" << name(kb) << " " << caseName(c) << " ours " << r.distance << " fcl " << d_fcl;
      } else if (!curved && r.distance < -1e-4) {
        // (Shallower overlaps are left out: Debian's FCL asserts inside libccd's EPA on nearly touching
        // polytopes.)
        if (!guardedFclSignedDistance(solver, a, b, &d_fcl, &p1, &p2)) {
          ++st.fcl_aborted;
          continue;
        }
        const double err = std::abs(d_fcl - r.distance);
        st.max_pen_err = std::max(st.max_pen_err, err);
        ++st.pen_compared;
        EXPECT_LT(err, 1e-9) << name(ka) << "-" << name(kb) << " " << caseName(c) << " ours " << r.distance << " fcl " << d_fcl;
      }
    }
  }
  std::printf("[ fcl      ] %-7s-%-7s %d pairs (", name(ka), name(kb), n);
  for (size_t k = 0; k < st.per_case.size(); ++k)
    if (st.per_case[k]) std::printf("%s%s %ld", k ? ", " : "", caseName(static_cast<Case>(k)), st.per_case[k]);
  std::printf("):\n             cores apart %ld max |err| %.2e, cores overlapping %ld max |err| %.2e, unique witnesses "
              "%ld max |err| %.2e;\n             shapes apart %ld max |err| %.2e, overlapping %ld (compared %ld) max |err| %.2e; "
              "consistency %.1e; touching-by-construction max |err| %.1e; FCL aborted %ld\n",
              st.cores_apart, st.max_core_err, st.cores_overlapping, st.max_core_pen_err, st.witnesses, st.max_witness_err,
              st.separated, st.max_sep_err, st.overlapping, st.pen_compared, st.max_pen_err, st.max_consistency,
              st.max_target_err, st.fcl_aborted);
  EXPECT_LT(st.max_consistency, 1e-12);
  EXPECT_LE(st.fcl_aborted * 1000, st.pen_compared) << "FCL's EPA aborted on more than 1 in 1000 overlapping pairs";
  EXPECT_GT(st.cores_apart, n / 4);
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, FclComparison,
    ::testing::Values(std::make_pair(Kind::Sphere, Kind::Sphere), std::make_pair(Kind::Sphere, Kind::Capsule),
                      std::make_pair(Kind::Sphere, Kind::Box), std::make_pair(Kind::Capsule, Kind::Capsule),
                      std::make_pair(Kind::Capsule, Kind::Box), std::make_pair(Kind::Box, Kind::Box),
                      std::make_pair(Kind::Convex, Kind::Sphere), std::make_pair(Kind::Convex, Kind::Capsule),
                      std::make_pair(Kind::Convex, Kind::Box), std::make_pair(Kind::Convex, Kind::Convex)),
    [](const auto& info) { return std::string(name(info.param.first)) + "_" + name(info.param.second); });

}  // namespace
}  // namespace riskspace
