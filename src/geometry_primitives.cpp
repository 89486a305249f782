// Closest points of point and segment cores: point-point, point-segment and segment-segment in closed form.
#include <algorithm>
#include <cmath>

#include "geometry_internal.hpp"
#include "riskspace/geometry.hpp"

namespace riskspace {

using Eigen::Vector3d;

namespace detail {

Core pointPoint(const Vector3d& p, const Vector3d& q) {
  Core c;
  c.ca = p;
  c.cb = q;
  finishFromPoints(c, unitZ);
  return c;
}

Core pointSegment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  Core c;
  const Vector3d u = b - a;
  const double uu = u.squaredNorm();
  double t = 0.0;
  if (uu > 0.0) t = std::clamp((p - a).dot(u) / uu, 0.0, 1.0);
  c.ca = p;
  c.cb = a + t * u;
  c.sb = t;
  c.fb = segmentFeature(t);
  finishFromPoints(c, [&u] { return perpendicular(u); });
  return c;
}

}  // namespace detail

double closestSegmentSegment(const Vector3d& p1, const Vector3d& q1, const Vector3d& p2, const Vector3d& q2, double* s_out,
                             double* t_out) {
  const Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  if (a == 0.0 && e == 0.0) {
    s = t = 0.0;
  } else if (a == 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e == 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;  // = |d1 x d2|^2 >= 0
      if (denom > 1e-14 * a * e) {
        s = std::clamp((b * f - c * e) / denom, 0.0, 1.0);
        t = (b * s + f) / e;
        if (t < 0.0) {
          t = 0.0;
          s = std::clamp(-c / a, 0.0, 1.0);
        } else if (t > 1.0) {
          t = 1.0;
          s = std::clamp((b - c) / a, 0.0, 1.0);
        }
      } else {
        // Parallel: segment 2's ends projected on segment 1's parameter; the middle of the overlap, if
        // any, else the nearest ends.
        const double s0 = -c / a;        // p2 on line 1
        const double s1 = (b - c) / a;   // q2 on line 1
        const double lo = std::max(0.0, std::min(s0, s1)), hi = std::min(1.0, std::max(s0, s1));
        if (lo <= hi) {
          s = 0.5 * (lo + hi);
        } else {
          s = std::max(s0, s1) < 0.0 ? 0.0 : 1.0;
        }
        t = std::clamp((b * s + f) / e, 0.0, 1.0);
        s = std::clamp((b * t - c) / a, 0.0, 1.0);
      }
    }
  }
  *s_out = s;
  *t_out = t;
  return ((p1 + s * d1) - (p2 + t * d2)).squaredNorm();
}

namespace detail {

Core segmentSegment(const Vector3d& a0, const Vector3d& a1, const Vector3d& b0, const Vector3d& b1) {
  Core c;
  double s, t;
  closestSegmentSegment(a0, a1, b0, b1, &s, &t);
  c.ca = a0 + s * (a1 - a0);
  c.cb = b0 + t * (b1 - b0);
  c.sa = s;
  c.sb = t;
  c.fa = segmentFeature(s);
  c.fb = segmentFeature(t);
  // Crossing cores: the common perpendicular, oriented from A's middle towards B's.
  finishFromPoints(c, [&] {
    Vector3d fallback = (a1 - a0).cross(b1 - b0);
    if (fallback.squaredNorm() < 1e-24 * std::max(1e-300, (a1 - a0).squaredNorm() * (b1 - b0).squaredNorm()))
      fallback = perpendicular((a1 - a0).squaredNorm() > 0 ? Vector3d(a1 - a0) : Vector3d(b1 - b0));
    else
      fallback.normalize();
    if (fallback.dot(0.5 * (b0 + b1) - 0.5 * (a0 + a1)) < 0) fallback = -fallback;
    return fallback;
  });
  return c;
}

}  // namespace detail
}  // namespace riskspace
