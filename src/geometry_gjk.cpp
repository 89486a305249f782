// Convex hulls: GJK (Johnson's distance subalgorithm) on the cores of any two bodies, and EPA for the depth
// when the cores overlap. Fixed capacity throughout: no allocation.
#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>

#include "geometry_internal.hpp"
#include "riskspace/geometry.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

namespace {

// Support point of a core in direction d, with the index of the supporting vertex.
Vector3d support(const WorldShape& s, const Vector3d& d, int* index) {
  switch (s.kind) {
    case ShapeKind::Point:
    case ShapeKind::Sphere:
      *index = 0;
      return s.a;
    case ShapeKind::Capsule:
      if ((s.b - s.a).dot(d) > 0) {
        *index = 1;
        return s.b;
      }
      *index = 0;
      return s.a;
    case ShapeKind::Box: {
      const Vector3d l = s.R.transpose() * d;
      Vector3d v;
      int k = 0;
      for (int i = 0; i < 3; ++i) {
        const bool pos = l[i] >= 0;
        v[i] = pos ? s.half[i] : -s.half[i];
        k |= pos ? (1 << i) : 0;
      }
      *index = k;
      return s.a + s.R * v;
    }
    case ShapeKind::Convex: {
      const Vector3d l = s.R.transpose() * d;
      const auto& vs = s.hull->vertices;
      int best = 0;
      double top = vs[0].dot(l);
      for (int i = 1; i < static_cast<int>(vs.size()); ++i) {
        const double v = vs[static_cast<size_t>(i)].dot(l);
        if (v > top) {
          top = v;
          best = i;
        }
      }
      *index = best;
      return s.a + s.R * vs[static_cast<size_t>(best)];
    }
  }
  *index = 0;
  return s.a;
}

struct SupportPoint {
  Vector3d w, pa, pb;  // w = pa - pb
  int ia, ib;
};

SupportPoint supportDiff(const WorldShape& A, const WorldShape& B, const Vector3d& d) {
  SupportPoint p;
  p.pa = support(A, d, &p.ia);
  p.pb = support(B, -d, &p.ib);
  p.w = p.pa - p.pb;
  return p;
}

struct Simplex {
  std::array<SupportPoint, 4> p;
  std::array<double, 4> lambda{};
  int n = 0;
};

// Closest point to the origin of the simplex; keeps only the vertices that support it. Returns false
// when the origin is inside a tetrahedron.
bool closestOnSimplex(Simplex& s, Vector3d* v) {
  auto keep = [&s](std::initializer_list<int> idx, std::initializer_list<double> lam) {
    std::array<SupportPoint, 4> np = s.p;
    std::array<double, 4> nl{};
    int k = 0;
    auto li = lam.begin();
    for (int i : idx) {
      np[static_cast<size_t>(k)] = s.p[static_cast<size_t>(i)];
      nl[static_cast<size_t>(k)] = *li++;
      ++k;
    }
    s.p = np;
    s.lambda = nl;
    s.n = k;
  };
  auto segment = [&](int i, int j, Vector3d* out) {
    const Vector3d& a = s.p[static_cast<size_t>(i)].w;
    const Vector3d& b = s.p[static_cast<size_t>(j)].w;
    const Vector3d ab = b - a;
    const double den = ab.squaredNorm();
    const double t = den > 0 ? std::clamp(-a.dot(ab) / den, 0.0, 1.0) : 0.0;
    *out = a + t * ab;
    return t;
  };
  // Closest point on triangle (i, j, k) to the origin (Ericson, Real-Time Collision Detection, 5.1.5),
  // reporting the supporting sub-simplex.
  struct Tri {
    Vector3d point;
    int count;
    std::array<int, 3> idx;
    std::array<double, 3> lam;
  };
  auto triangle = [&](int i, int j, int k) -> Tri {
    const Vector3d& a = s.p[static_cast<size_t>(i)].w;
    const Vector3d& b = s.p[static_cast<size_t>(j)].w;
    const Vector3d& c = s.p[static_cast<size_t>(k)].w;
    const Vector3d ab = b - a, ac = c - a, ap = -a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return {a, 1, {i, 0, 0}, {1, 0, 0}};
    const Vector3d bp = -b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return {b, 1, {j, 0, 0}, {1, 0, 0}};
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const double t = d1 / (d1 - d3);
      return {a + t * ab, 2, {i, j, 0}, {1 - t, t, 0}};
    }
    const Vector3d cp = -c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return {c, 1, {k, 0, 0}, {1, 0, 0}};
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      const double t = d2 / (d2 - d6);
      return {a + t * ac, 2, {i, k, 0}, {1 - t, t, 0}};
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
      const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      return {b + t * (c - b), 2, {j, k, 0}, {1 - t, t, 0}};
    }
    const double den = va + vb + vc;
    if (!(std::abs(den) > 0)) {
      // Degenerate (collinear) triangle: the best of its edges.
      Vector3d p1, p2, p3;
      const double t1 = segment(i, j, &p1), t2 = segment(i, k, &p2), t3 = segment(j, k, &p3);
      const double n1 = p1.squaredNorm(), n2 = p2.squaredNorm(), n3 = p3.squaredNorm();
      if (n1 <= n2 && n1 <= n3) return {p1, 2, {i, j, 0}, {1 - t1, t1, 0}};
      if (n2 <= n3) return {p2, 2, {i, k, 0}, {1 - t2, t2, 0}};
      return {p3, 2, {j, k, 0}, {1 - t3, t3, 0}};
    }
    const double v = vb / den, w = vc / den;
    return {a + ab * v + ac * w, 3, {i, j, k}, {1 - v - w, v, w}};
  };
  auto applyTri = [&](const Tri& t) {
    if (t.count == 1) keep({t.idx[0]}, {1.0});
    else if (t.count == 2) keep({t.idx[0], t.idx[1]}, {t.lam[0], t.lam[1]});
    else keep({t.idx[0], t.idx[1], t.idx[2]}, {t.lam[0], t.lam[1], t.lam[2]});
    *v = t.point;
  };
  switch (s.n) {
    case 1:
      s.lambda[0] = 1.0;
      *v = s.p[0].w;
      return true;
    case 2: {
      Vector3d q;
      const double t = segment(0, 1, &q);
      if (t <= 0) keep({0}, {1.0});
      else if (t >= 1) keep({1}, {1.0});
      else keep({0, 1}, {1 - t, t});
      *v = q;
      return true;
    }
    case 3:
      applyTri(triangle(0, 1, 2));
      return true;
    default: {
      // Tetrahedron: the origin is inside unless it is beyond one of the faces. A flat tetrahedron (the
      // new point in the plane of the old triangle, as when the cores nearly touch along a face) cannot
      // be trusted to contain anything: take the best of its faces instead.
      const std::array<std::array<int, 4>, 4> faces{{{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}}};
      double scale = 0;
      for (int i = 0; i < 4; ++i) scale = std::max(scale, (s.p[static_cast<size_t>(i)].w - s.p[0].w).norm());
      const double volume = (s.p[1].w - s.p[0].w).dot((s.p[2].w - s.p[0].w).cross(s.p[3].w - s.p[0].w));
      const bool flat = std::abs(volume) <= 1e-10 * scale * scale * scale;
      bool outside_any = false;
      Tri best{};
      double best_d = std::numeric_limits<double>::infinity();
      for (const auto& f : faces) {
        const Vector3d& a = s.p[static_cast<size_t>(f[0])].w;
        const Vector3d nrm = (s.p[static_cast<size_t>(f[1])].w - a).cross(s.p[static_cast<size_t>(f[2])].w - a);
        const double side_o = nrm.dot(-a);
        const double side_d = nrm.dot(s.p[static_cast<size_t>(f[3])].w - a);
        if (flat || side_o * side_d < 0) {  // the origin and the fourth vertex are on opposite sides
          outside_any = true;
          const Tri t = triangle(f[0], f[1], f[2]);
          const double dd = t.point.squaredNorm();
          if (dd < best_d) {
            best_d = dd;
            best = t;
          }
        }
      }
      if (!outside_any) {
        // Inside (or on the boundary): barycentric coordinates for completeness.
        *v = Vector3d::Zero();
        return false;
      }
      applyTri(best);
      return true;
    }
  }
}

FeatureId simplexFeature(const Simplex& s, bool a_side) {
  std::array<int, 4> idx{};
  for (int i = 0; i < s.n; ++i) idx[static_cast<size_t>(i)] = a_side ? s.p[static_cast<size_t>(i)].ia : s.p[static_cast<size_t>(i)].ib;
  for (int i = 1; i < s.n; ++i)  // insertion sort of at most 4
    for (int j = i; j > 0 && idx[static_cast<size_t>(j - 1)] > idx[static_cast<size_t>(j)]; --j)
      std::swap(idx[static_cast<size_t>(j - 1)], idx[static_cast<size_t>(j)]);
  FeatureId h = 0;
  int prev = -1;
  for (int i = 0; i < s.n; ++i)
    if (idx[static_cast<size_t>(i)] != prev) {
      h = h * 1009 + idx[static_cast<size_t>(i)] + 1;
      prev = idx[static_cast<size_t>(i)];
    }
  return h;
}

// EPA on the cores (the origin is in or on the Minkowski difference). Fixed capacity; allocation-free.
Core epa(const WorldShape& A, const WorldShape& B, Simplex s) {
  constexpr int kMaxVerts = 96, kMaxFaces = 192;
  std::array<SupportPoint, kMaxVerts> verts;
  int nv = 0;
  for (int i = 0; i < s.n; ++i) verts[static_cast<size_t>(nv++)] = s.p[static_cast<size_t>(i)];
  auto addSupport = [&](const Vector3d& d) {
    verts[static_cast<size_t>(nv)] = supportDiff(A, B, d);
    return nv++;
  };
  auto isNew = [&](int k, double tol) {
    for (int i = 0; i < k; ++i)
      if ((verts[static_cast<size_t>(i)].w - verts[static_cast<size_t>(k)].w).squaredNorm() <= tol) return false;
    return true;
  };
  // Grow the simplex into a tetrahedron that encloses the origin.
  const std::array<Vector3d, 6> axes{Vector3d::UnitX(), -Vector3d::UnitX(), Vector3d::UnitY(), -Vector3d::UnitY(),
                                     Vector3d::UnitZ(), -Vector3d::UnitZ()};
  if (nv == 1) {
    for (const auto& d : axes) {
      const int k = addSupport(d);
      if (isNew(k, 1e-24)) break;
      --nv;
    }
  }
  if (nv == 2) {
    const Vector3d dir = verts[1].w - verts[0].w;
    const Vector3d p1 = perpendicular(dir);
    const Vector3d p2 = dir.normalized().cross(p1);
    bool found = false;
    for (const Vector3d& d : {p1, Vector3d(-p1), p2, Vector3d(-p2)}) {
      const int k = addSupport(d);
      const double area = (verts[1].w - verts[0].w).cross(verts[static_cast<size_t>(k)].w - verts[0].w).squaredNorm();
      if (area > 1e-24) {
        found = true;
        break;
      }
      --nv;
    }
    if (!found) {  // the difference is a segment: touching along a line; depth 0
      Core c;
      c.overlap = true;
      c.rho = 0.0;
      c.n = p1;
      c.ca = verts[0].pa;
      c.cb = verts[0].pa;
      return c;
    }
  }
  if (nv == 3) {
    const Vector3d nrm = (verts[1].w - verts[0].w).cross(verts[2].w - verts[0].w).normalized();
    bool found = false;
    for (const Vector3d& d : {nrm, Vector3d(-nrm)}) {
      const int k = addSupport(d);
      if (std::abs((verts[static_cast<size_t>(k)].w - verts[0].w).dot(nrm)) > 1e-12) {
        found = true;
        break;
      }
      --nv;
    }
    if (!found) {  // flat difference: the cores touch in a plane; depth 0 along its normal
      Core c;
      c.overlap = true;
      c.rho = 0.0;
      c.n = nrm;
      c.ca = verts[0].pa;
      c.cb = verts[0].pa;
      return c;
    }
  }
  struct Face {
    std::array<int, 3> v;
    Vector3d n;   // outward unit normal
    double dist;  // distance of the face plane from the origin
    bool alive;
  };
  std::array<Face, kMaxFaces> faces;
  int nf = 0;
  auto makeFace = [&](int a, int b, int c) -> bool {
    if (nf >= kMaxFaces) return false;
    const Vector3d& pa = verts[static_cast<size_t>(a)].w;
    Vector3d n = (verts[static_cast<size_t>(b)].w - pa).cross(verts[static_cast<size_t>(c)].w - pa);
    const double len = n.norm();
    if (len > 0) n /= len;
    faces[static_cast<size_t>(nf++)] = Face{{a, b, c}, n, n.dot(pa), true};
    return true;
  };
  // Orient the tetrahedron's faces outward.
  {
    makeFace(0, 1, 2);
    makeFace(0, 3, 1);
    makeFace(0, 2, 3);
    makeFace(1, 3, 2);
    const Vector3d centroid = 0.25 * (verts[0].w + verts[1].w + verts[2].w + verts[3].w);
    for (int f = 0; f < nf; ++f) {
      Face& fc = faces[static_cast<size_t>(f)];
      if (fc.n.dot(verts[static_cast<size_t>(fc.v[0])].w - centroid) < 0) {
        std::swap(fc.v[1], fc.v[2]);
        fc.n = -fc.n;
        fc.dist = -fc.dist;
      }
    }
  }
  int best = 0;
  for (int iter = 0; iter < 128; ++iter) {
    best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int f = 0; f < nf; ++f)
      if (faces[static_cast<size_t>(f)].alive && faces[static_cast<size_t>(f)].dist < best_d) {
        best_d = faces[static_cast<size_t>(f)].dist;
        best = f;
      }
    if (best < 0) break;
    const Face face = faces[static_cast<size_t>(best)];
    if (nv >= kMaxVerts) break;
    const int k = addSupport(face.n);
    const double gain = verts[static_cast<size_t>(k)].w.dot(face.n) - face.dist;
    const double scale = 1.0 + verts[static_cast<size_t>(k)].w.norm();
    if (gain <= 1e-12 * scale || !isNew(k, 1e-28 * scale * scale)) {
      --nv;
      break;
    }
    // Remove the faces the new point sees; stitch the horizon to it.
    std::array<std::array<int, 2>, 3 * kMaxFaces> edges;
    int ne = 0;
    for (int f = 0; f < nf; ++f) {
      Face& fc = faces[static_cast<size_t>(f)];
      if (!fc.alive) continue;
      if (fc.n.dot(verts[static_cast<size_t>(k)].w - verts[static_cast<size_t>(fc.v[0])].w) > 0) {
        fc.alive = false;
        for (int e = 0; e < 3; ++e) {
          const int a = fc.v[static_cast<size_t>(e)], b = fc.v[static_cast<size_t>((e + 1) % 3)];
          bool shared = false;
          for (int x = 0; x < ne; ++x)
            if (edges[static_cast<size_t>(x)][0] == b && edges[static_cast<size_t>(x)][1] == a) {
              edges[static_cast<size_t>(x)] = edges[static_cast<size_t>(--ne)];
              shared = true;
              break;
            }
          if (!shared) edges[static_cast<size_t>(ne++)] = {a, b};
        }
      }
    }
    // Compact dead faces to keep room.
    int w = 0;
    for (int f = 0; f < nf; ++f)
      if (faces[static_cast<size_t>(f)].alive) faces[static_cast<size_t>(w++)] = faces[static_cast<size_t>(f)];
    nf = w;
    bool ok = true;
    for (int x = 0; x < ne && ok; ++x) ok = makeFace(edges[static_cast<size_t>(x)][0], edges[static_cast<size_t>(x)][1], k);
    if (!ok) break;
  }
  // The closest face: the origin's projection on it, in barycentric coordinates.
  best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int f = 0; f < nf; ++f)
    if (faces[static_cast<size_t>(f)].alive && faces[static_cast<size_t>(f)].dist < best_d) {
      best_d = faces[static_cast<size_t>(f)].dist;
      best = f;
    }
  Core c;
  c.overlap = true;
  if (best < 0) return c;
  const Face& fc = faces[static_cast<size_t>(best)];
  const SupportPoint& s0 = verts[static_cast<size_t>(fc.v[0])];
  const SupportPoint& s1 = verts[static_cast<size_t>(fc.v[1])];
  const SupportPoint& s2 = verts[static_cast<size_t>(fc.v[2])];
  const Vector3d q = fc.dist * fc.n;
  const Vector3d v0 = s1.w - s0.w, v1 = s2.w - s0.w, v2 = q - s0.w;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  double l1 = 0, l2 = 0;
  if (den > 0) {
    l1 = (d11 * d20 - d01 * d21) / den;
    l2 = (d00 * d21 - d01 * d20) / den;
  }
  const double l0 = 1 - l1 - l2;
  c.ca = l0 * s0.pa + l1 * s1.pa + l2 * s2.pa;
  c.n = fc.n;
  c.rho = -std::max(0.0, fc.dist);
  c.cb = c.ca + c.rho * c.n;
  Simplex fs;
  fs.n = 3;
  fs.p = {s0, s1, s2, s2};
  c.fa = 100 + simplexFeature(fs, true);
  c.fb = 100 + simplexFeature(fs, false);
  return c;
}

}  // namespace

Core gjk(const WorldShape& A, const WorldShape& B) {
  Simplex s;
  Vector3d dir = B.a - A.a;
  if (dir.squaredNorm() == 0) dir = Vector3d::UnitX();
  s.p[0] = supportDiff(A, B, -dir);
  s.n = 1;
  s.lambda[0] = 1.0;
  Vector3d v = s.p[0].w;
  double vv = v.squaredNorm();
  for (int iter = 0; iter < 128; ++iter) {
    if (vv == 0.0) return epa(A, B, s);
    const SupportPoint w = supportDiff(A, B, -v);
    // Converged: the new support point does not get closer to the origin than v, to rounding. The
    // rounding in v.w is relative to |v| |w|, which matters when the cores nearly touch.
    double scale = w.w.norm();
    for (int i = 0; i < s.n; ++i) scale = std::max(scale, s.p[static_cast<size_t>(i)].w.norm());
    if (vv - v.dot(w.w) <= 1e-14 * vv + 8e-16 * std::sqrt(vv) * scale) break;
    bool duplicate = false;
    for (int i = 0; i < s.n; ++i)
      if (s.p[static_cast<size_t>(i)].w == w.w) duplicate = true;
    if (duplicate) break;
    Simplex next = s;
    next.p[static_cast<size_t>(next.n++)] = w;
    Vector3d nv;
    if (!closestOnSimplex(next, &nv)) return epa(A, B, next);
    const double nvv = nv.squaredNorm();
    if (nvv >= vv) break;  // no progress: v is as close as rounding allows
    s = next;
    v = nv;
    vv = nvv;
    if (vv <= 1e-30) return epa(A, B, s);
  }
  Core c;
  Vector3d pa = Vector3d::Zero(), pb = Vector3d::Zero();
  for (int i = 0; i < s.n; ++i) {
    pa += s.lambda[static_cast<size_t>(i)] * s.p[static_cast<size_t>(i)].pa;
    pb += s.lambda[static_cast<size_t>(i)] * s.p[static_cast<size_t>(i)].pb;
  }
  c.ca = pa;
  c.cb = pb;
  c.fa = simplexFeature(s, true);
  c.fb = simplexFeature(s, false);
  // Capsule parameters, when a core is a segment.
  auto param = [](const WorldShape& sh, const Vector3d& p) {
    const Vector3d u = sh.b - sh.a;
    const double uu = u.squaredNorm();
    return uu > 0 ? std::clamp((p - sh.a).dot(u) / uu, 0.0, 1.0) : 0.0;
  };
  if (A.kind == ShapeKind::Capsule) c.sa = param(A, pa);
  if (B.kind == ShapeKind::Capsule) c.sb = param(B, pb);
  finishFromPoints(c, unitZ);
  if (c.overlap) return epa(A, B, s);
  return c;
}

}  // namespace riskspace::detail
