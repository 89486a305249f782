// Private: the YAML pieces shared by the URDF sidecar and the DH table format.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "riskspace/mesh.hpp"
#include "riskspace/model.hpp"
#include "yaml_util.hpp"

namespace riskspace::detail {

/// A pose written as {xyz: [x, y, z], rpy: [roll, pitch, yaw]} (both optional).
Eigen::Isometry3d parsePose(const YamlField& f);

/// A list of collision bodies of one link:
///   - {type: capsule, a: [x,y,z], b: [x,y,z], radius: r, name: optional, note: optional}
///   - {type: sphere, center: [x,y,z], radius: r}
///   - {type: box, size: [x,y,z] (full edge lengths), xyz: [..], rpy: [..]}
///   - {type: convex, vertices: [[x,y,z], ...]} (the convex hull of the vertices)
std::vector<CollisionBody> parseBodies(const YamlField& list, const std::string& link_name, const std::string& from);

/// Applies the robot options common to sidecars and DH files to a builder: flange (link name), home
/// (list or {joint: value}), locked_joints ({joint: value}), acceleration_limits ({joint: value}),
/// collision ({link: [bodies]}), base (pose). Returns the names of links whose bodies were set.
std::set<std::string> applyRobotOptions(ModelBuilder& builder, const YamlField& root, bool flange_is_link_name);

/// What a URDF sidecar says beyond the robot options, for the URDF loader.
struct SidecarExtras {
  std::set<std::string> replaced;             ///< links whose bodies `collision` set
  std::vector<std::string> package_path;      ///< `package_path`, relative to the sidecar's folder
  std::string srdf;                           ///< `srdf`, relative to the sidecar's folder; empty: none
  std::set<std::string> unprotected;          ///< `unprotected`
  std::map<std::string, MeshFit> mesh_fit;    ///< `mesh_fit` per link ("" = the default)
  bool fit_meshes = false;                    ///< `fit_meshes: true`
};

/// Applies a URDF sidecar document (see docs/robots.md) to a builder.
SidecarExtras applySidecar(ModelBuilder& builder, const std::string& text, const std::string& source);

}  // namespace riskspace::detail
