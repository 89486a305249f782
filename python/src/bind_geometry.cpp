// Shapes (in a body's own frame), shapes placed in the world, and exact distances with witness points.
#include <memory>

#include "common.hpp"
#include "riskspace/geometry.hpp"
#include "riskspace/shapes.hpp"

namespace riskspace::python {
namespace {

// A WorldShape that owns the hull it points to (a convex one).
struct PyWorldShape {
  WorldShape shape;
  std::shared_ptr<const Convex> hull;
};

PyWorldShape placed(const Shape& s, const Eigen::Isometry3d& pose) {
  PyWorldShape out;
  if (const auto* c = std::get_if<Convex>(&s)) {
    out.hull = std::make_shared<const Convex>(*c);
    out.shape = WorldShape::convex(pose, *out.hull);
  } else {
    out.shape = WorldShape::placed(s, pose);
  }
  return out;
}

void checkRadius(double r, const char* field, bool allow_zero) {
  if (!std::isfinite(r) || r < 0 || (!allow_zero && r == 0)) fail(field, std::to_string(r), allow_zero ? "must be >= 0" : "must be > 0");
}

}  // namespace

void bindGeometry(py::module_& m) {
  py::class_<Point>(m, "Point", "A single point (3,) [m] in the body frame.")
      .def(py::init([](const Eigen::Vector3d& p) { return Point{p}; }), py::arg("position") = Eigen::Vector3d::Zero())
      .def_readwrite("position", &Point::position)
      .def("__repr__", [](const Point&) { return "<riskspace.Point>"; });
  py::class_<Sphere>(m, "Sphere", "Ball of `radius` [m] > 0 around `center` (3,) [m].")
      .def(py::init([](const Eigen::Vector3d& c, double r) {
        checkRadius(r, "radius", false);
        return Sphere{c, r};
      }), py::arg("center"), py::arg("radius"))
      .def_readwrite("center", &Sphere::center)
      .def_readwrite("radius", &Sphere::radius)
      .def("__repr__", [](const Sphere& s) { return "<riskspace.Sphere r=" + std::to_string(s.radius) + ">"; });
  py::class_<Capsule>(m, "Capsule", "All points within `radius` [m] > 0 of the segment [a, b] (3,) [m].")
      .def(py::init([](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
        checkRadius(r, "radius", false);
        return Capsule{a, b, r};
      }), py::arg("a"), py::arg("b"), py::arg("radius"))
      .def_readwrite("a", &Capsule::a)
      .def_readwrite("b", &Capsule::b)
      .def_readwrite("radius", &Capsule::radius)
      .def("__repr__", [](const Capsule& s) { return "<riskspace.Capsule r=" + std::to_string(s.radius) + ">"; });
  py::class_<Box>(m, "Box", "Oriented box: `pose` (4x4) places its centre and axes in the body frame; `half_extents` (3,) > 0 [m].")
      .def(py::init([](const Eigen::Vector3d& half, const Eigen::Matrix4d& pose) {
        if (!(half.array() > 0).all() || !half.allFinite()) fail("half_extents", "", "must be > 0 and finite");
        return Box{toIsometry(pose, "pose"), half};
      }), py::arg("half_extents"), py::arg("pose") = Eigen::Matrix4d::Identity())
      .def_property("pose", [](const Box& b) { return toMatrix(b.pose); }, [](Box& b, const Eigen::Matrix4d& T) { b.pose = toIsometry(T, "pose"); })
      .def_readwrite("half_extents", &Box::half_extents)
      .def("__repr__", [](const Box&) { return "<riskspace.Box>"; });
  py::class_<Convex>(m, "Convex", "Convex hull of `vertices` (N, 3) [m], N >= 1.")
      .def(py::init([](const Eigen::MatrixX3d& v) {
        if (v.rows() < 1 || !v.allFinite()) fail("vertices", std::to_string(v.rows()) + " rows", "at least one finite vertex");
        Convex c;
        for (Eigen::Index i = 0; i < v.rows(); ++i) c.vertices.emplace_back(v.row(i).transpose());
        return c;
      }), py::arg("vertices"))
      .def_property_readonly("vertices", [](const Convex& c) { return pointsToArray(c.vertices); })
      .def("__repr__", [](const Convex& c) { return "<riskspace.Convex " + std::to_string(c.vertices.size()) + " vertices>"; });
  m.def("shape_kind", [](const Shape& s) { return std::string(shapeKindName(s)); }, py::arg("shape"),
        "\"point\", \"sphere\", \"capsule\", \"box\" or \"convex\".");

  py::class_<PyWorldShape>(m, "WorldShape",
                           "A convex body placed in the world: a core (point, segment, box, hull) swept by a ball of "
                           "`radius`. Make one with WorldShape.placed(shape, pose) or the static constructors.")
      .def_static("placed", [](const Shape& s, const Eigen::Matrix4d& pose) { return placed(s, toIsometry(pose, "pose")); },
                  py::arg("shape"), py::arg("pose") = Eigen::Matrix4d::Identity(), "A body-frame shape placed by a 4x4 pose.")
      .def_static("point", [](const Eigen::Vector3d& p) { return PyWorldShape{WorldShape::point(p), nullptr}; }, py::arg("p"))
      .def_static("sphere", [](const Eigen::Vector3d& c, double r) {
        checkRadius(r, "radius", true);
        return PyWorldShape{WorldShape::sphere(c, r), nullptr};
      }, py::arg("center"), py::arg("radius"))
      .def_static("capsule", [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
        checkRadius(r, "radius", true);
        return PyWorldShape{WorldShape::capsule(a, b, r), nullptr};
      }, py::arg("a"), py::arg("b"), py::arg("radius"))
      .def_static("box", [](const Eigen::Vector3d& half, const Eigen::Matrix4d& pose) {
        return placed(Box{Eigen::Isometry3d::Identity(), half}, toIsometry(pose, "pose"));
      }, py::arg("half_extents"), py::arg("pose") = Eigen::Matrix4d::Identity())
      .def_property_readonly("kind", [](const PyWorldShape& w) {
        static const char* names[] = {"point", "sphere", "capsule", "box", "convex"};
        return std::string(names[static_cast<int>(w.shape.kind)]);
      })
      .def_property_readonly("a", [](const PyWorldShape& w) { return w.shape.a; }, "(3,) point, sphere centre, capsule end, box centre [m].")
      .def_property_readonly("b", [](const PyWorldShape& w) { return w.shape.b; }, "(3,) the capsule's other end [m].")
      .def_property_readonly("radius", [](const PyWorldShape& w) { return w.shape.radius; })
      .def_property_readonly("rotation", [](const PyWorldShape& w) { return w.shape.R; }, "(3, 3) box and hull axes.")
      .def_property_readonly("half_extents", [](const PyWorldShape& w) { return w.shape.half; });

  py::class_<DistanceResult>(m, "DistanceResult",
                             "A distance query's result: signed distance [m] (< 0: overlapping, minus the depth), the "
                             "witness points on both surfaces (3,), the unit normal from A to B, the closest core points.")
      .def_readonly("distance", &DistanceResult::distance)
      .def_readonly("point_a", &DistanceResult::point_a)
      .def_readonly("point_b", &DistanceResult::point_b)
      .def_readonly("normal", &DistanceResult::normal)
      .def_readonly("core_a", &DistanceResult::core_a)
      .def_readonly("core_b", &DistanceResult::core_b)
      .def_readonly("core_distance", &DistanceResult::core_distance)
      .def_readonly("param_a", &DistanceResult::param_a)
      .def_readonly("param_b", &DistanceResult::param_b)
      .def_readonly("feature_a", &DistanceResult::feature_a)
      .def_readonly("feature_b", &DistanceResult::feature_b)
      .def_readonly("cores_overlap", &DistanceResult::cores_overlap)
      .def("__repr__", [](const DistanceResult& d) { return "<riskspace.DistanceResult " + std::to_string(d.distance) + " m>"; });

  m.def("distance", [](const PyWorldShape& a, const PyWorldShape& b) {
    if (!a.shape.a.allFinite() || !a.shape.b.allFinite() || !b.shape.a.allFinite() || !b.shape.b.allFinite() ||
        !a.shape.R.allFinite() || !b.shape.R.allFinite() || !std::isfinite(a.shape.radius) || !std::isfinite(b.shape.radius))
      fail("shape", "non-finite", "distance needs finite shapes");
    return distance(a.shape, b.shape);
  }, py::arg("a"), py::arg("b"), "Exact signed distance between two WorldShapes, with witness points (DistanceResult).");
  m.def("closest_segment_segment", [](const Eigen::Vector3d& p1, const Eigen::Vector3d& q1, const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
    double s = 0, t = 0;
    const double d2 = closestSegmentSegment(p1, q1, p2, q2, &s, &t);
    return py::make_tuple(d2, s, t);
  }, py::arg("p1"), py::arg("q1"), py::arg("p2"), py::arg("q2"),
        "(squared distance, s, t) of the closest points p1 + s (q1 - p1), p2 + t (q2 - p2) of two segments.");
}

}  // namespace riskspace::python
