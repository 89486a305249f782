// Collision meshes: reading them (STL binary and ASCII, Wavefront OBJ, COLLADA, through assimp) and fitting
// the convex bodies riskspace checks (one capsule, k capsules along the principal axis, or the convex hull).
// Used by the URDF loader at load time only (docs/robots.md, "Collision meshes"); the control cycle never
// sees a mesh.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "riskspace/shapes.hpp"

namespace riskspace {

/// What a mesh file may hold. Files above these are refused, where the format allows before they are read
/// (the file size; a binary STL's triangle count in its header).
struct MeshLimits {
  std::size_t max_vertices = 1'000'000;
  std::size_t max_triangles = 2'000'000;
  std::uintmax_t max_file_bytes = 256ull << 20;  ///< 256 MiB
};

/// A triangle mesh: vertices (identical ones merged) and triangles as vertex indices.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Reads a mesh file: all its meshes, with the node transforms of formats that have them (COLLADA, OBJ
/// groups), in the file's own units and axes. InputError (source `path`, `field`) for a file that is
/// missing, empty, not a mesh, above `limits`, without vertices, or with a vertex that is not finite.
TriangleMesh loadMesh(const std::string& path, const std::string& field = "mesh", const MeshLimits& limits = {});

/// How bodies are fitted to one mesh.
struct MeshFit {
  enum class Kind { Capsule, Capsules, Convex };
  Kind kind = Kind::Capsule;
  int count = 1;  ///< Capsules: how many, cut along the principal axis (1..16)
};

/// The vertices of the convex hull of `points` (all of them when they are fewer than 4 or flat). Volume
/// of that hull into `volume` when given (0 for flat sets).
std::vector<Eigen::Vector3d> convexHullVertices(std::span<const Eigen::Vector3d> points, double* volume = nullptr);

/// The convex hull of `points` as triangles (indices into `points`, counter-clockwise seen from outside):
/// for drawing a convex body. Empty for fewer than 4 points or a flat set.
std::vector<std::array<int, 3>> convexHullTriangles(std::span<const Eigen::Vector3d> points);

/// A capsule that contains every point, of small volume (the method: docs/robots.md).
Capsule fitCapsule(std::span<const Eigen::Vector3d> points);

/// `count` capsules that together contain the mesh (every vertex and every triangle): the mesh is cut into
/// `count` slabs of equal length along its principal axis, and each slab (its vertices and the points where
/// edges cross the cuts) gets fitCapsule.
std::vector<Capsule> fitCapsules(const TriangleMesh& mesh, int count);

/// The fitted shapes for one mesh (already in the frame wanted).
std::vector<Shape> fitMesh(const TriangleMesh& mesh, const MeshFit& fit);

/// π r² L + 4/3 π r³.
double capsuleVolume(const Capsule& c);

/// Distance from `p` to the segment [a, b] minus the radius: ≤ 0 inside.
double capsuleOutside(const Capsule& c, const Eigen::Vector3d& p);

}  // namespace riskspace
