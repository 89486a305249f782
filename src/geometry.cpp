// Bodies placed in the world, their bounding spheres, and the distance query: which solver a pair of cores
// goes to (geometry_primitives.cpp, geometry_box.cpp, geometry_gjk.cpp), then the radii.
#include "riskspace/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "geometry_internal.hpp"

namespace riskspace {

using Eigen::Vector3d;

// ---- construction --------------------------------------------------------------------------------

WorldShape WorldShape::point(const Vector3d& p) {
  WorldShape s;
  s.kind = ShapeKind::Point;
  s.a = s.b = p;
  return s;
}

WorldShape WorldShape::sphere(const Vector3d& c, double r) {
  WorldShape s;
  s.kind = ShapeKind::Sphere;
  s.a = s.b = c;
  s.radius = r;
  return s;
}

WorldShape WorldShape::capsule(const Vector3d& a, const Vector3d& b, double r) {
  WorldShape s;
  s.kind = ShapeKind::Capsule;
  s.a = a;
  s.b = b;
  s.radius = r;
  return s;
}

WorldShape WorldShape::box(const Eigen::Isometry3d& pose, const Vector3d& half_extents) {
  WorldShape s;
  s.kind = ShapeKind::Box;
  s.a = s.b = pose.translation();
  s.R = pose.linear();
  s.half = half_extents;
  return s;
}

WorldShape WorldShape::convex(const Eigen::Isometry3d& pose, const Convex& hull) {
  WorldShape s;
  s.kind = ShapeKind::Convex;
  s.a = s.b = pose.translation();
  s.R = pose.linear();
  s.hull = &hull;
  return s;
}

WorldShape WorldShape::placed(const Shape& shape, const Eigen::Isometry3d& pose) {
  return std::visit(
      [&pose](const auto& s) -> WorldShape {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Point>) return WorldShape::point(pose * s.position);
        else if constexpr (std::is_same_v<T, Sphere>) return WorldShape::sphere(pose * s.center, s.radius);
        else if constexpr (std::is_same_v<T, Capsule>) return WorldShape::capsule(pose * s.a, pose * s.b, s.radius);
        else if constexpr (std::is_same_v<T, Box>) return WorldShape::box(pose * s.pose, s.half_extents);
        else return WorldShape::convex(pose, s);
      },
      shape);
}

double boundingSphere(const WorldShape& s, Vector3d* center) {
  switch (s.kind) {
    case ShapeKind::Point:
    case ShapeKind::Sphere:
      *center = s.a;
      return s.radius;
    case ShapeKind::Capsule:
      *center = 0.5 * (s.a + s.b);
      return 0.5 * (s.b - s.a).norm() + s.radius;
    case ShapeKind::Box:
      *center = s.a;
      return s.half.norm();
    case ShapeKind::Convex: {
      // Bounding box centre in the hull frame; the radius to the farthest vertex.
      Vector3d local_c;
      Vector3d lo = s.hull->vertices[0], hi = lo;
      for (const auto& v : s.hull->vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      local_c = 0.5 * (lo + hi);
      double rr = 0.0;
      for (const auto& v : s.hull->vertices) rr = std::max(rr, (v - local_c).squaredNorm());
      *center = s.a + s.R * local_c;
      return std::sqrt(rr);
    }
  }
  *center = s.a;
  return 0.0;
}

// ---- the distance query --------------------------------------------------------------------------

namespace {

using detail::Core;

enum class CoreKind { Point, Segment, Box, Hull };

CoreKind coreKind(const WorldShape& s) {
  switch (s.kind) {
    case ShapeKind::Point:
    case ShapeKind::Sphere: return CoreKind::Point;
    case ShapeKind::Capsule: return CoreKind::Segment;
    case ShapeKind::Box: return CoreKind::Box;
    case ShapeKind::Convex: return CoreKind::Hull;
  }
  return CoreKind::Point;
}

Core cores(const WorldShape& A, const WorldShape& B) {
  const CoreKind ka = coreKind(A), kb = coreKind(B);
  if (ka == CoreKind::Hull || kb == CoreKind::Hull) return detail::gjk(A, B);
  switch (ka) {
    case CoreKind::Point:
      switch (kb) {
        case CoreKind::Point: return detail::pointPoint(A.a, B.a);
        case CoreKind::Segment: return detail::pointSegment(A.a, B.a, B.b);
        case CoreKind::Box: return detail::pointBox(A.a, B);
        default: break;
      }
      break;
    case CoreKind::Segment:
      switch (kb) {
        case CoreKind::Point: return detail::flipped(detail::pointSegment(B.a, A.a, A.b));
        case CoreKind::Segment: return detail::segmentSegment(A.a, A.b, B.a, B.b);
        case CoreKind::Box: return detail::segmentBox(A.a, A.b, B);
        default: break;
      }
      break;
    case CoreKind::Box:
      switch (kb) {
        case CoreKind::Point: return detail::flipped(detail::pointBox(B.a, A));
        case CoreKind::Segment: return detail::flipped(detail::segmentBox(B.a, B.b, A));
        case CoreKind::Box: return detail::boxBox(A, B);
        default: break;
      }
      break;
    default: break;
  }
  return detail::gjk(A, B);
}

}  // namespace

DistanceResult distance(const WorldShape& a, const WorldShape& b) {
  DistanceResult r;
  distance(a, b, &r);
  return r;
}

void distance(const WorldShape& a, const WorldShape& b, DistanceResult* out) {
  const Core c = cores(a, b);
  DistanceResult& r = *out;
  r.core_a = c.ca;
  r.core_b = c.cb;
  r.core_distance = c.rho;
  r.normal = c.n;
  r.distance = c.rho - a.radius - b.radius;
  r.point_a = c.ca + a.radius * c.n;
  r.point_b = c.cb - b.radius * c.n;
  r.param_a = c.sa;
  r.param_b = c.sb;
  r.feature_a = c.fa;
  r.feature_b = c.fb;
  r.cores_overlap = c.overlap;
}

}  // namespace riskspace
