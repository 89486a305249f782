// Private to the geometry files: the signed distance between two cores (a body without its radius), which
// every distance query reduces to, the helpers its solvers share, and the solvers for each pair of cores.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "riskspace/geometry.hpp"

namespace riskspace::detail {

// Signed distance between two cores, from core A to core B.
struct Core {
  double rho = 0.0;  // signed core distance
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit, A to B
  double sa = 0.0, sb = 0.0;
  FeatureId fa = 0, fb = 0;
  bool overlap = false;
};

inline Core flipped(const Core& c) {
  Core f = c;
  f.ca = c.cb;
  f.cb = c.ca;
  f.n = -c.n;
  f.sa = c.sb;
  f.sb = c.sa;
  f.fa = c.fb;
  f.fb = c.fa;
  return f;
}

inline FeatureId segmentFeature(double s) { return s <= 0.0 ? 0 : (s >= 1.0 ? 2 : 1); }

// Some unit vector perpendicular to v (v need not be unit; zero gives +z).
inline Eigen::Vector3d perpendicular(const Eigen::Vector3d& v) {
  const double n = v.norm();
  if (n == 0.0) return Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = v / n;
  const Eigen::Vector3d other = std::abs(u.x()) < 0.57   ? Eigen::Vector3d::UnitX()
                                : std::abs(u.y()) < 0.57 ? Eigen::Vector3d::UnitY()
                                                         : Eigen::Vector3d::UnitZ();
  return u.cross(other).normalized();
}

// Fills rho, n and the overlap flag from the two core points; `fallback()` gives the normal to use when
// they coincide (the cores touch or cross); it is only evaluated then.
template <class Fallback>
void finishFromPoints(Core& c, Fallback&& fallback) {
  const Eigen::Vector3d w = c.cb - c.ca;
  const double d2 = w.squaredNorm();
  if (d2 > 0.0) {
    const double d = std::sqrt(d2);
    c.rho = d;
    c.n = w / d;
    c.overlap = false;
  } else {
    c.rho = 0.0;
    c.n = fallback();
    c.overlap = true;
  }
}

inline Eigen::Vector3d unitZ() { return Eigen::Vector3d::UnitZ(); }

// Point and segment cores (geometry_primitives.cpp).
Core pointPoint(const Eigen::Vector3d& p, const Eigen::Vector3d& q);
Core pointSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);
Core segmentSegment(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& b0,
                    const Eigen::Vector3d& b1);

// Boxes against points, segments and boxes (geometry_box.cpp).
Core pointBox(const Eigen::Vector3d& p, const WorldShape& box);
Core segmentBox(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const WorldShape& box);
Core boxBox(const WorldShape& A, const WorldShape& B);

// Any pair of cores by GJK, EPA when they overlap: the path for convex hulls (geometry_gjk.cpp).
Core gjk(const WorldShape& A, const WorldShape& B);

}  // namespace riskspace::detail
