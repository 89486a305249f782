// What the Python bindings share: conversions between numpy and Eigen with the sizes checked before
// anything reaches Eigen, link lookups by index or name, and the InputError the checks raise.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>

#include "riskspace/enum_names.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/model.hpp"

namespace py = pybind11;

namespace riskspace::python {

void bindModel(py::module_& m);
void bindGeometry(py::module_& m);
void bindRisk(py::module_& m);
void bindController(py::module_& m);
void bindHuman(py::module_& m);
void bindSimulator(py::module_& m);

/// InputError raised by the bindings' own checks (source "python").
[[noreturn]] inline void fail(const std::string& field, const std::string& value, const std::string& problem) {
  throw InputError("python", 0, field, value, problem);
}

inline void requireSize(const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index n, const char* field) {
  if (v.size() != n)
    fail(field, std::to_string(v.size()) + " entries", "expected " + std::to_string(n) + " entries (shape (" + std::to_string(n) + ",))");
}

inline void requireShape(const Eigen::Ref<const Eigen::MatrixXd>& M, Eigen::Index rows, Eigen::Index cols, const char* field) {
  if (M.rows() != rows || M.cols() != cols)
    fail(field, "shape (" + std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + ")",
         "expected shape (" + std::to_string(rows) + ", " + std::to_string(cols) + ")");
}

/// A 4 x 4 homogeneous transform (rotation orthonormal to 1e-6, last row 0 0 0 1) as an isometry.
inline Eigen::Isometry3d toIsometry(const Eigen::Matrix4d& T, const char* field) {
  if (!T.allFinite()) fail(field, "non-finite", "a pose must be finite");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0 ||
      T.row(3).head<3>().cwiseAbs().maxCoeff() != 0.0 || T(3, 3) != 1.0)
    fail(field, "4x4 matrix", "not a rigid transform (rotation orthonormal, last row 0 0 0 1)");
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = R;
  iso.translation() = T.topRightCorner<3, 1>();
  return iso;
}
inline Eigen::Matrix4d toMatrix(const Eigen::Isometry3d& iso) { return iso.matrix(); }

/// A link given by index or by name.
inline int linkIndex(const Model& model, const py::object& link) {
  if (py::isinstance<py::str>(link)) {
    const std::string name = link.cast<std::string>();
    const int i = model.linkIndex(name);
    if (i < 0) fail("link", name, "no such link in " + model.name());
    return i;
  }
  if (!py::isinstance<py::int_>(link)) fail("link", py::str(link).cast<std::string>(), "a link is an index or a name");
  const long i = link.cast<long>();
  if (i < 0 || i >= model.numLinks())
    fail("link", std::to_string(i), "out of range (" + std::to_string(model.numLinks()) + " links)");
  return static_cast<int>(i);
}

/// (N, 3) array of points.
template <class Points>
Eigen::MatrixX3d pointsToArray(const Points& points) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(points.size()), 3);
  for (size_t i = 0; i < points.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return out;
}

/// A C++ enum as a Python enum whose members carry the names files and outputs use (EnumNames: "vic",
/// "smoothstep", "S_P", ...); a str converts implicitly, so `config.law = "vic"` works.
template <class E>
py::enum_<E> bindEnum(py::handle scope, const char* name, const char* doc) {
  py::enum_<E> e(scope, name, doc);
  for (const auto& v : EnumNames<E>::table) e.value(v.name, v.value);
  e.def(py::init([](const std::string& s) {
          if (const auto v = enumFromName<E>(s)) return *v;
          std::string choices;
          for (const auto& v : EnumNames<E>::table) choices += std::string(choices.empty() ? "" : ", ") + v.name;
          fail("value", s, "unknown; one of " + choices);
        }),
        py::arg("name"));
  e.def("__str__", [](E v) { return std::string(enumName(v)); });
  py::implicitly_convertible<py::str, E>();
  return e;
}

}  // namespace riskspace::python
