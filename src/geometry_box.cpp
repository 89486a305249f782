// Box cores: point-box by clamping in the box frame, segment-box by minimising the piecewise-quadratic squared
// distance along the segment, box-box by the least edge-box distance; overlaps by the separating-axis theorem.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "geometry_internal.hpp"
#include "riskspace/geometry.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

namespace {

FeatureId boxRegion(const Vector3d& x, const Vector3d& h) {
  FeatureId code = 0;
  for (int i = 0; i < 3; ++i) code = 3 * code + (x[i] < -h[i] ? 0 : (x[i] > h[i] ? 2 : 1));
  return code;
}

}  // namespace

// Point A (world p) against box B.
Core pointBox(const Vector3d& p, const WorldShape& box) {
  Core c;
  const Vector3d x = box.R.transpose() * (p - box.a);
  const Vector3d q = x.cwiseMax(-box.half).cwiseMin(box.half);
  c.ca = p;
  c.fb = boxRegion(x, box.half);
  if (q != x) {
    c.cb = box.a + box.R * q;
    finishFromPoints(c, unitZ);
    return c;
  }
  // Inside: out through the nearest face.
  int axis = 0;
  double depth = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double di = box.half[i] - std::abs(x[i]);
    if (di < depth) {
      depth = di;
      axis = i;
    }
  }
  const double sign = x[axis] >= 0 ? 1.0 : -1.0;
  const Vector3d face_normal = sign * box.R.col(axis);  // outward
  c.n = -face_normal;
  c.rho = -depth;
  c.cb = p + depth * face_normal;
  c.overlap = true;
  c.fb = 100 + axis;
  return c;
}

namespace {

// Segment [p0, p1] (box frame) clipped to the box; false when it misses. Liang-Barsky.
bool clipToBox(const Vector3d& p0, const Vector3d& p1, const Vector3d& h, double* t0, double* t1) {
  double lo = 0.0, hi = 1.0;
  const Vector3d u = p1 - p0;
  for (int i = 0; i < 3; ++i) {
    if (u[i] == 0.0) {
      if (p0[i] < -h[i] || p0[i] > h[i]) return false;
      continue;
    }
    double ta = (-h[i] - p0[i]) / u[i], tb = (h[i] - p0[i]) / u[i];
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
    if (lo > hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

// Penetration of segment A ([a0, a1], world) into box B by the separating-axis theorem. The Minkowski
// difference of a segment and a box is a zonotope whose face normals are the box axes and the cross
// products of the segment with them, so the least overlap over these six axes is the exact depth.
Core segmentBoxPenetration(const Vector3d& a0, const Vector3d& a1, const WorldShape& box) {
  const Vector3d p0 = box.R.transpose() * (a0 - box.a), p1 = box.R.transpose() * (a1 - box.a);
  const Vector3d m = 0.5 * (p0 + p1), hu = 0.5 * (p1 - p0);
  const Vector3d& h = box.half;
  double best = std::numeric_limits<double>::infinity();
  Vector3d best_axis = Vector3d::UnitZ();
  int best_index = 0;
  auto consider = [&](const Vector3d& axis, int index) {
    const double rb = h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
    const double overlap = rb + std::abs(hu.dot(axis)) - std::abs(m.dot(axis));
    if (overlap < best) {
      best = overlap;
      best_axis = axis;
      best_index = index;
    }
  };
  for (int i = 0; i < 3; ++i) consider(Vector3d::Unit(i), i);
  const double un = hu.norm();
  for (int i = 0; i < 3; ++i) {
    const Vector3d cr = Vector3d::Unit(i).cross(hu);
    const double cn = cr.norm();
    if (cn > 1e-9 * un) consider(cr / cn, 3 + i);
  }
  Core c;
  c.overlap = true;
  c.fa = 100 + best_index;
  c.fb = 100 + best_index;
  const double depth = std::max(0.0, best);
  // Normal from A (the segment) to B (the box centre, the box-frame origin).
  Vector3d n_local = m.dot(best_axis) > 0 ? Vector3d(-best_axis) : Vector3d(best_axis);
  // A's deepest point along n; for a segment parallel to the face, the middle of its part inside.
  const double along = (p1 - p0).dot(n_local);
  double s;
  if (best_index < 3 && std::abs(along) <= 1e-12 * std::max(1.0, (p1 - p0).norm())) {
    double t0 = 0, t1 = 1;
    s = clipToBox(p0, p1, h, &t0, &t1) ? 0.5 * (t0 + t1) : 0.5;
  } else if (best_index < 3) {
    s = along > 0 ? 1.0 : 0.0;
  } else {
    // Edge-edge axis: the box edge along axis i that supports -n, against the segment.
    const int i = best_index - 3, j = (i + 1) % 3, k = (i + 2) % 3;
    Vector3d e0 = Vector3d::Zero();
    e0[j] = (n_local[j] > 0 ? -1.0 : 1.0) * h[j];
    e0[k] = (n_local[k] > 0 ? -1.0 : 1.0) * h[k];
    Vector3d e1 = e0;
    e0[i] = -h[i];
    e1[i] = h[i];
    double t;
    closestSegmentSegment(p0, p1, e0, e1, &s, &t);
  }
  c.sa = s;
  const Vector3d ca_local = p0 + s * (p1 - p0);
  c.ca = box.a + box.R * ca_local;
  c.n = box.R * n_local;
  c.rho = -depth;
  c.cb = c.ca + c.rho * c.n;
  return c;
}

}  // namespace

// Segment A ([a0, a1], world; a0 == a1 allowed) against box B. The squared distance from the segment
// point x(t) = p0 + t u to the box is sum_i max(0, |x_i(t)| - h_i)^2, a convex piecewise quadratic in t
// with breakpoints where x_i(t) = +/- h_i. On each piece it is a quadratic with a closed-form minimum; the
// least of those is the exact distance.
Core segmentBox(const Vector3d& a0, const Vector3d& a1, const WorldShape& box) {
  const Vector3d p0 = box.R.transpose() * (a0 - box.a), p1 = box.R.transpose() * (a1 - box.a);
  const Vector3d u = p1 - p0;
  const Vector3d& h = box.half;
  std::array<double, 8> cuts{};
  int nc = 0;
  cuts[nc++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (u[i] == 0.0) continue;
    for (double side : {-h[i], h[i]}) {
      const double t = (side - p0[i]) / u[i];
      if (t > 0.0 && t < 1.0) cuts[nc++] = t;
    }
  }
  cuts[nc++] = 1.0;
  for (int i = 1; i < nc; ++i)  // insertion sort of at most 8
    for (int j = i; j > 0 && cuts[static_cast<size_t>(j - 1)] > cuts[static_cast<size_t>(j)]; --j)
      std::swap(cuts[static_cast<size_t>(j - 1)], cuts[static_cast<size_t>(j)]);
  auto sqdist = [&](double t) {
    double f = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = p0[i] + t * u[i];
      const double e = x < -h[i] ? x + h[i] : (x > h[i] ? x - h[i] : 0.0);
      f += e * e;
    }
    return f;
  };
  double best_t = 0.0, best_f = sqdist(0.0);
  for (int k = 0; k + 1 < nc; ++k) {
    const double lo = cuts[k], hi = cuts[k + 1];
    if (hi <= lo) continue;
    const double mid = 0.5 * (lo + hi);
    // Which side each axis is on inside this piece, and the quadratic's minimum.
    double num = 0.0, den = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = p0[i] + mid * u[i];
      if (x < -h[i]) {
        num -= (p0[i] + h[i]) * u[i];
        den += u[i] * u[i];
      } else if (x > h[i]) {
        num -= (p0[i] - h[i]) * u[i];
        den += u[i] * u[i];
      }
    }
    double t = den > 0.0 ? std::clamp(num / den, lo, hi) : mid;
    double f = sqdist(t);
    for (double cand : {lo, hi}) {
      const double fc = sqdist(cand);
      if (fc < f) {
        f = fc;
        t = cand;
      }
    }
    if (f < best_f) {
      best_f = f;
      best_t = t;
    }
  }
  if (best_f == 0.0) return segmentBoxPenetration(a0, a1, box);
  Core c;
  const Vector3d x = p0 + best_t * u;
  const Vector3d q = x.cwiseMax(-h).cwiseMin(h);
  c.ca = box.a + box.R * x;
  c.cb = box.a + box.R * q;
  c.sa = best_t;
  c.fa = segmentFeature(best_t);
  c.fb = boxRegion(x, h);
  finishFromPoints(c, unitZ);
  return c;
}

namespace {

void boxVertices(const WorldShape& b, std::array<Vector3d, 8>& v) {
  for (int k = 0; k < 8; ++k) {
    const Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
    v[static_cast<size_t>(k)] = b.a + b.R * s.cwiseProduct(b.half);
  }
}

// The 12 edges of a box as vertex index pairs (vertex k has bit i set for +half along axis i).
constexpr int kBoxEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// Penetration of two boxes: the separating-axis theorem over the 15 candidate axes, which include every
// face normal of the Minkowski difference, so the least overlap is the exact depth.
Core boxBoxPenetration(const WorldShape& A, const WorldShape& B) {
  const Vector3d d = B.a - A.a;
  double best = std::numeric_limits<double>::infinity();
  Vector3d axis_best = Vector3d::UnitZ();
  int index_best = 0;
  auto radius = [](const WorldShape& s, const Vector3d& ax) {
    return s.half.x() * std::abs(s.R.col(0).dot(ax)) + s.half.y() * std::abs(s.R.col(1).dot(ax)) +
           s.half.z() * std::abs(s.R.col(2).dot(ax));
  };
  auto consider = [&](const Vector3d& ax, int index) {
    const double overlap = radius(A, ax) + radius(B, ax) - std::abs(d.dot(ax));
    if (overlap < best) {
      best = overlap;
      axis_best = ax;
      index_best = index;
    }
  };
  for (int i = 0; i < 3; ++i) consider(A.R.col(i), i);
  for (int i = 0; i < 3; ++i) consider(B.R.col(i), 3 + i);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Vector3d cr = A.R.col(i).cross(B.R.col(j));
      const double cn = cr.norm();
      if (cn > 1e-9) consider(cr / cn, 6 + 3 * i + j);
    }
  Core c;
  c.overlap = true;
  c.fa = c.fb = 100 + index_best;
  const double depth = std::max(0.0, best);
  const Vector3d n = d.dot(axis_best) >= 0 ? axis_best : Vector3d(-axis_best);  // A to B
  c.n = n;
  c.rho = -depth;
  std::array<Vector3d, 8> va, vb;
  boxVertices(A, va);
  boxVertices(B, vb);
  // Mean of the vertices that support direction `dir` (the face, edge or vertex there).
  auto supportMean = [](const std::array<Vector3d, 8>& v, const Vector3d& dir) {
    double top = -std::numeric_limits<double>::infinity();
    for (const auto& p : v) top = std::max(top, p.dot(dir));
    Vector3d sum = Vector3d::Zero();
    int count = 0;
    for (const auto& p : v)
      if (p.dot(dir) >= top - 1e-12) {
        sum += p;
        ++count;
      }
    return Vector3d(sum / count);
  };
  if (index_best < 3) {  // a face of A: B's deepest vertices
    c.cb = supportMean(vb, -n);
    c.ca = c.cb - c.rho * n;
  } else if (index_best < 6) {  // a face of B: A's deepest vertices
    c.ca = supportMean(va, n);
    c.cb = c.ca + c.rho * n;
  } else {  // an edge of each: the supporting edges, closest points between them
    const int i = (index_best - 6) / 3, j = (index_best - 6) % 3;
    auto supportingEdge = [](const WorldShape& s, int axis, const Vector3d& dir, Vector3d* e0, Vector3d* e1) {
      Vector3d local = Vector3d::Zero();
      for (int k = 0; k < 3; ++k)
        if (k != axis) local[k] = (s.R.col(k).dot(dir) >= 0 ? 1.0 : -1.0) * s.half[k];
      Vector3d lo = local, hi = local;
      lo[axis] = -s.half[axis];
      hi[axis] = s.half[axis];
      *e0 = s.a + s.R * lo;
      *e1 = s.a + s.R * hi;
    };
    Vector3d a0, a1, b0, b1;
    supportingEdge(A, i, n, &a0, &a1);
    supportingEdge(B, j, -n, &b0, &b1);
    double s, t;
    closestSegmentSegment(a0, a1, b0, b1, &s, &t);
    c.ca = a0 + s * (a1 - a0);
    c.cb = c.ca + c.rho * n;
  }
  return c;
}

}  // namespace

// Two boxes: apart, the least of the 24 distances from one box's edges to the other box (closest points
// of two disjoint polytopes always include a point on an edge of one of them); else the SAT depth.
Core boxBox(const WorldShape& A, const WorldShape& B) {
  std::array<Vector3d, 8> va, vb;
  boxVertices(A, va);
  boxVertices(B, vb);
  Core best;
  best.rho = std::numeric_limits<double>::infinity();
  for (const auto& e : kBoxEdges) {
    const Core c = segmentBox(va[static_cast<size_t>(e[0])], va[static_cast<size_t>(e[1])], B);
    if (c.overlap) return boxBoxPenetration(A, B);
    if (c.rho < best.rho) best = c;
  }
  for (const auto& e : kBoxEdges) {
    const Core c = flipped(segmentBox(vb[static_cast<size_t>(e[0])], vb[static_cast<size_t>(e[1])], A));
    if (c.overlap) return boxBoxPenetration(A, B);
    if (c.rho < best.rho) best = c;
  }
  // The features: where the closest points lie relative to the other box.
  best.fa = boxRegion(B.R.transpose() * (best.ca - B.a), B.half) + 1000 * boxRegion(A.R.transpose() * (best.cb - A.a), A.half);
  best.fb = best.fa;
  best.sa = best.sb = 0.0;
  return best;
}

}  // namespace riskspace::detail
