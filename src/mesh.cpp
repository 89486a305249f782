#include "riskspace/mesh.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <libqhull_r/qhull_ra.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// A binary STL states its triangle count in its header: refuse a file above the limit before reading it.
void checkStlHeader(const std::string& path, const std::string& field, std::uintmax_t size, const MeshLimits& limits) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  const auto got = static_cast<std::size_t>(in.gcount());
  // ASCII STL starts with "solid" and has "facet" soon after (some binary files start with "solid" too).
  std::string start(head, got);
  if (start.rfind("solid", 0) == 0) {
    std::string more(1024, '\0');
    in.seekg(0);
    in.read(more.data(), static_cast<std::streamsize>(more.size()));
    more.resize(static_cast<std::size_t>(in.gcount()));
    if (more.find("facet") != std::string::npos || more.find("endsolid") != std::string::npos) return;
  }
  if (got < 84) throw InputError(path, 0, field, path, "not a mesh: a binary STL has an 84-byte header, the file has " + std::to_string(size) + " bytes");
  std::uint32_t n = 0;
  std::memcpy(&n, head + 80, 4);  // little-endian, as the format says (and as every machine riskspace builds on)
  if (n > limits.max_triangles)
    throw InputError(path, 0, field, path,
                     "the binary STL header gives " + std::to_string(n) + " triangles; the most riskspace reads is " +
                         std::to_string(limits.max_triangles) + " (simplify the mesh)");
  const std::uintmax_t expect = 84 + 50ull * n;
  if (size != expect)
    throw InputError(path, 0, field, path,
                     "not a mesh: a binary STL with " + std::to_string(n) + " triangles has " + std::to_string(expect) +
                         " bytes, the file has " + std::to_string(size));
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& u) {
  const Eigen::Vector3d t = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return u.cross(t).normalized();
}

// Smallest enclosing circle of 2-D points (Welzl, randomised incremental; the circle is unique, so the
// order only changes the running time).
struct Circle {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double r = 0;
  bool contains(const Eigen::Vector2d& p) const { return (p - c).norm() <= r * (1 + 1e-12) + 1e-15; }
};

Circle circle2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return {0.5 * (a + b), 0.5 * (a - b).norm()}; }

Circle circle3(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-300) {  // collinear: the circle on the farthest pair
    Circle best = circle2(a, b);
    for (const Circle& k : {circle2(a, c), circle2(b, c)})
      if (k.r > best.r) best = k;
    return best;
  }
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2d o(ac.y() * ab2 - ab.y() * ac2, ab.x() * ac2 - ac.x() * ab2);
  const Eigen::Vector2d center = a + o / d;
  return {center, std::max({(a - center).norm(), (b - center).norm(), (c - center).norm()})};
}

Circle enclosingCircle(std::vector<Eigen::Vector2d> p) {
  std::mt19937 rng(12345);
  std::shuffle(p.begin(), p.end(), rng);
  Circle c{p[0], 0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    if (c.contains(p[i])) continue;
    c = {p[i], 0};
    for (std::size_t j = 0; j < i; ++j) {
      if (c.contains(p[j])) continue;
      c = circle2(p[i], p[j]);
      for (std::size_t k = 0; k < j; ++k)
        if (!c.contains(p[k])) c = circle3(p[i], p[j], p[k]);
    }
  }
  return c;
}

// The least-volume capsule with axis direction u whose axis passes through the centre of the smallest
// circle enclosing the points' projections (the line that allows the smallest radius): for a radius r the
// segment ends are the extreme projections shrunk by the caps, t_lo = min(t_i + s_i), t_hi = max(t_i - s_i)
// with s_i = sqrt(r² - d_i²); the volume π r² L + 4/3 π r³ is minimised over r by a grid and a golden-section
// refinement.
struct DirFit {
  double volume = std::numeric_limits<double>::infinity();
  Capsule capsule;
};

DirFit fitAlong(std::span<const Eigen::Vector3d> pts, const Eigen::Vector3d& u_in) {
  const Eigen::Vector3d u = u_in.normalized();
  const Eigen::Vector3d e1 = anyPerpendicular(u), e2 = u.cross(e1);
  std::vector<Eigen::Vector2d> q(pts.size());
  std::vector<double> t(pts.size()), d2(pts.size());
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    q[i] = Eigen::Vector2d(e1.dot(pts[i]), e2.dot(pts[i]));
    t[i] = u.dot(pts[i]);
    tmin = std::min(tmin, t[i]);
    tmax = std::max(tmax, t[i]);
  }
  const Circle circ = enclosingCircle(q);
  double r0 = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    d2[i] = (q[i] - circ.c).squaredNorm();
    r0 = std::max(r0, std::sqrt(d2[i]));
  }
  auto ends = [&](double r, double* lo, double* hi) {
    *lo = std::numeric_limits<double>::infinity();
    *hi = -*lo;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double s = std::sqrt(std::max(0.0, r * r - d2[i]));
      *lo = std::min(*lo, t[i] + s);
      *hi = std::max(*hi, t[i] - s);
    }
  };
  auto volume = [&](double r) {
    double lo, hi;
    ends(r, &lo, &hi);
    return M_PI * r * r * std::max(0.0, hi - lo) + 4.0 / 3.0 * M_PI * r * r * r;
  };
  const double half = 0.5 * (tmax - tmin);
  const double r_hi = std::sqrt(r0 * r0 + half * half);
  constexpr int kGrid = 48;
  std::vector<double> rs(kGrid), vs(kGrid);
  int best = 0;
  for (int j = 0; j < kGrid; ++j) {
    const double f = static_cast<double>(j) / (kGrid - 1);
    rs[static_cast<std::size_t>(j)] = r0 + (r_hi - r0) * f * f;
    vs[static_cast<std::size_t>(j)] = volume(rs[static_cast<std::size_t>(j)]);
    if (vs[static_cast<std::size_t>(j)] < vs[static_cast<std::size_t>(best)]) best = j;
  }
  double a = rs[static_cast<std::size_t>(std::max(0, best - 1))], b = rs[static_cast<std::size_t>(std::min(kGrid - 1, best + 1))];
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = volume(x1), f2 = volume(x2);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) {
      b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = volume(x1);
    } else {
      a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = volume(x2);
    }
  }
  double r = rs[static_cast<std::size_t>(best)], v = vs[static_cast<std::size_t>(best)];
  if (std::min(f1, f2) < v) {
    r = f1 < f2 ? x1 : x2;
    v = std::min(f1, f2);
  }
  double lo, hi;
  ends(r, &lo, &hi);
  if (hi < lo) lo = hi = 0.5 * (lo + hi);
  const Eigen::Vector3d c = e1 * circ.c.x() + e2 * circ.c.y();
  return {v, Capsule{c + lo * u, c + hi * u, r}};
}

Eigen::Matrix3d principalAxes(std::span<const Eigen::Vector3d> pts, Eigen::Vector3d* mean_out = nullptr) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  if (mean_out) *mean_out = mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  return es.eigenvectors();  // columns, ascending eigenvalue: col(2) is the major axis
}

}  // namespace

TriangleMesh loadMesh(const std::string& path, const std::string& field, const MeshLimits& limits) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, 0, field, path, "no such mesh file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, 0, field, path, "cannot read the mesh file's size");
  if (size == 0) throw InputError(path, 0, field, path, "the mesh file is empty");
  if (size > limits.max_file_bytes)
    throw InputError(path, 0, field, path,
                     "the mesh file has " + std::to_string(size) + " bytes; the most riskspace reads is " +
                         std::to_string(limits.max_file_bytes) + " (simplify the mesh)");
  const std::string ext = lowerExtension(path);
  if (ext == ".stl") checkStlHeader(path, field, size, limits);

  Assimp::Importer importer;
  // Vertices as written (URDF reads meshes in the link frame): no up-axis conversion for COLLADA.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw InputError(path, 0, field, path, std::string("not a mesh riskspace can read (STL, OBJ, COLLADA): ") + importer.GetErrorString());
  TriangleMesh mesh;
  std::size_t nv = 0, nt = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    nv += scene->mMeshes[m]->mNumVertices;
    nt += scene->mMeshes[m]->mNumFaces;
  }
  if (nv > limits.max_vertices || nt > limits.max_triangles)
    throw InputError(path, 0, field, path,
                     "the mesh has " + std::to_string(nv) + " vertices and " + std::to_string(nt) +
                         " triangles; the most riskspace reads is " + std::to_string(limits.max_vertices) + " vertices, " +
                         std::to_string(limits.max_triangles) + " triangles (simplify the mesh)");
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      const aiVector3D& v = am->mVertices[i];
      const Eigen::Vector3d p(v.x, v.y, v.z);
      if (!p.allFinite())
        throw InputError(path, 0, field, path,
                         "vertex " + std::to_string(mesh.vertices.size()) + " is not finite (" + formatNumber(p.x()) + ", " +
                             formatNumber(p.y()) + ", " + formatNumber(p.z()) + ")");
      mesh.vertices.push_back(p);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.triangles.push_back({base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh.vertices.empty()) throw InputError(path, 0, field, path, "the mesh has no vertices");
  return mesh;
}

namespace {

// One qhull run on a point set ("Qt": triangulated facets), freed with the object.
class Qhull {
 public:
  explicit Qhull(std::span<const Eigen::Vector3d> points) : qh(&qh_qh) {
    coords_.reserve(3 * points.size());
    for (const auto& p : points) coords_.insert(coords_.end(), {p.x(), p.y(), p.z()});
    err_ = std::tmpfile();
    qh_zero(qh, err_);
    char options[] = "qhull Qt";
    ok = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords_.data(), False, options, nullptr, err_) == 0;
  }
  ~Qhull() {
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
    if (err_) std::fclose(err_);
  }
  Qhull(const Qhull&) = delete;
  Qhull& operator=(const Qhull&) = delete;

  qhT qh_qh;
  qhT* qh;  // the name qhull's macros expect
  bool ok = false;

 private:
  std::vector<double> coords_;
  FILE* err_ = nullptr;
};

}  // namespace

std::vector<Eigen::Vector3d> convexHullVertices(std::span<const Eigen::Vector3d> points, double* volume) {
  if (volume) *volume = 0;
  std::vector<Eigen::Vector3d> all(points.begin(), points.end());
  if (points.size() < 5) return all;
  // Flat (or nearly) sets: qhull cannot build a 3-D hull; keep every point.
  Eigen::Vector3d mean;
  const Eigen::Matrix3d axes = principalAxes(points, &mean);
  double extent_min = 0, extent_max = 0;
  for (int k = 0; k < 3; ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : points) {
      const double s = axes.col(k).dot(p - mean);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    if (k == 0) extent_min = hi - lo;
    extent_max = std::max(extent_max, hi - lo);
  }
  if (!(extent_min > 1e-9 * std::max(1.0, extent_max))) return all;

  Qhull hull(points);
  if (!hull.ok) return all;
  qhT* qh = hull.qh;
  std::vector<Eigen::Vector3d> out;
  vertexT* vertex;
  FORALLvertices {
    const int id = qh_pointid(qh, vertex->point);
    if (id >= 0 && static_cast<std::size_t>(id) < points.size()) out.push_back(points[static_cast<std::size_t>(id)]);
  }
  if (volume) {
    qh_getarea(qh, qh->facet_list);
    *volume = qh->totvol;
  }
  return out;
}

std::vector<std::array<int, 3>> convexHullTriangles(std::span<const Eigen::Vector3d> points) {
  std::vector<std::array<int, 3>> out;
  if (points.size() < 4) return out;
  Qhull hull(points);
  if (!hull.ok) return out;
  qhT* qh = hull.qh;
  facetT* facet;
  FORALLfacets {
    std::array<int, 3> tri{};
    int k = 0;
    vertexT *vertex, **vertexp;
    FOREACHvertex_(facet->vertices) {
      if (k < 3) tri[static_cast<std::size_t>(k)] = qh_pointid(qh, vertex->point);
      ++k;
    }
    if (k != 3 || tri[0] < 0 || tri[1] < 0 || tri[2] < 0) continue;
    // Counter-clockwise seen from outside: the triangle's normal along the facet's.
    const Eigen::Vector3d& a = points[static_cast<std::size_t>(tri[0])];
    const Eigen::Vector3d n = (points[static_cast<std::size_t>(tri[1])] - a).cross(points[static_cast<std::size_t>(tri[2])] - a);
    if (n.dot(Eigen::Vector3d(facet->normal[0], facet->normal[1], facet->normal[2])) < 0) std::swap(tri[1], tri[2]);
    out.push_back(tri);
  }
  return out;
}

double capsuleVolume(const Capsule& c) {
  const double r = c.radius;
  return M_PI * r * r * (c.b - c.a).norm() + 4.0 / 3.0 * M_PI * r * r * r;
}

double capsuleOutside(const Capsule& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = c.b - c.a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - c.a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (c.a + s * ab)).norm() - c.radius;
}

Capsule fitCapsule(std::span<const Eigen::Vector3d> points) {
  if (points.empty()) return Capsule{};
  const std::vector<Eigen::Vector3d> hull = convexHullVertices(points);
  const std::span<const Eigen::Vector3d> h(hull);
  // Starting directions: the principal axes and the frame's axes (meshes are often drawn along them); the
  // best three are refined by a pattern search over directions (eight neighbours at angle δ, δ halved when
  // none is better, down to 0.001 rad).
  const Eigen::Matrix3d pca = principalAxes(h);
  std::vector<Eigen::Vector3d> starts{pca.col(2), pca.col(1), pca.col(0), Eigen::Vector3d::UnitX(),
                                      Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  std::vector<std::pair<DirFit, Eigen::Vector3d>> tried;
  for (const auto& u : starts) tried.emplace_back(fitAlong(h, u), u);
  std::sort(tried.begin(), tried.end(), [](const auto& x, const auto& y) { return x.first.volume < y.first.volume; });
  DirFit best = tried[0].first;
  for (std::size_t s = 0; s < std::min<std::size_t>(3, tried.size()); ++s) {
    Eigen::Vector3d u = tried[s].second.normalized();
    DirFit cur = tried[s].first;
    for (double delta = 0.2; delta > 1e-3;) {
      const Eigen::Vector3d e1 = anyPerpendicular(u), e2 = u.cross(e1);
      bool moved = false;
      for (int k = 0; k < 8; ++k) {
        const double th = k * M_PI / 4;
        const Eigen::Vector3d v = (u + std::tan(delta) * (std::cos(th) * e1 + std::sin(th) * e2)).normalized();
        const DirFit f = fitAlong(h, v);
        if (f.volume < cur.volume * (1 - 1e-12)) {
          cur = f;
          u = v;
          moved = true;
          break;
        }
      }
      if (!moved) delta *= 0.5;
    }
    if (cur.volume < best.volume) best = cur;
  }
  // Every point inside, exactly: grow the radius by the largest excess (rounding only).
  Capsule c = best.capsule;
  double excess = 0;
  for (const auto& p : points) excess = std::max(excess, capsuleOutside(c, p));
  c.radius += excess + 1e-12 * (1 + c.radius);
  return c;
}

std::vector<Capsule> fitCapsules(const TriangleMesh& mesh, int count) {
  if (count <= 1 || mesh.vertices.size() < 2) return {fitCapsule(mesh.vertices)};
  const Capsule one = fitCapsule(mesh.vertices);
  Eigen::Vector3d u = one.b - one.a;
  if (u.norm() < 1e-12) u = principalAxes(mesh.vertices).col(2);
  u.normalize();
  double tmin = std::numeric_limits<double>::infinity(), tmax = -tmin;
  std::vector<double> t(mesh.vertices.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = u.dot(mesh.vertices[i]);
    tmin = std::min(tmin, t[i]);
    tmax = std::max(tmax, t[i]);
  }
  const double step = (tmax - tmin) / count;
  std::vector<std::vector<Eigen::Vector3d>> slabs(static_cast<std::size_t>(count));
  auto slabOf = [&](double ti) { return std::clamp(static_cast<int>(std::floor((ti - tmin) / step)), 0, count - 1); };
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int s = slabOf(t[i]);
    slabs[static_cast<std::size_t>(s)].push_back(mesh.vertices[i]);
    // A vertex on a cut belongs to both sides.
    if (s > 0 && t[i] <= tmin + s * step) slabs[static_cast<std::size_t>(s - 1)].push_back(mesh.vertices[i]);
  }
  // Where an edge crosses a cut, the crossing point belongs to both slabs: then the slabs' hulls cover
  // every triangle, not only the vertices.
  std::map<std::pair<int, int>, bool> seen;
  for (const auto& tri : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      int i = tri[static_cast<std::size_t>(e)], j = tri[static_cast<std::size_t>((e + 1) % 3)];
      if (i > j) std::swap(i, j);
      if (!seen.emplace(std::make_pair(i, j), true).second) continue;
      double ti = t[static_cast<std::size_t>(i)], tj = t[static_cast<std::size_t>(j)];
      const Eigen::Vector3d& pi = mesh.vertices[static_cast<std::size_t>(i)];
      const Eigen::Vector3d& pj = mesh.vertices[static_cast<std::size_t>(j)];
      for (int c = 1; c < count; ++c) {
        const double cut = tmin + c * step;
        if ((ti - cut) * (tj - cut) >= 0 || ti == tj) continue;
        const Eigen::Vector3d x = pi + (cut - ti) / (tj - ti) * (pj - pi);
        slabs[static_cast<std::size_t>(c - 1)].push_back(x);
        slabs[static_cast<std::size_t>(c)].push_back(x);
      }
    }
  std::vector<Capsule> out;
  for (const auto& s : slabs)
    if (!s.empty()) out.push_back(fitCapsule(s));
  return out;
}

std::vector<Shape> fitMesh(const TriangleMesh& mesh, const MeshFit& fit) {
  std::vector<Shape> out;
  switch (fit.kind) {
    case MeshFit::Kind::Capsule: out.emplace_back(fitCapsule(mesh.vertices)); break;
    case MeshFit::Kind::Capsules:
      for (const Capsule& c : fitCapsules(mesh, fit.count)) out.emplace_back(c);
      break;
    case MeshFit::Kind::Convex: out.emplace_back(Convex{convexHullVertices(mesh.vertices)}); break;
  }
  return out;
}

}  // namespace riskspace
