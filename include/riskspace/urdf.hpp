// Loading robot models from URDF (through urdfdom).
//
// What is read: revolute, continuous, prismatic and fixed joints (floating and planar are rejected),
// mimic joints, joint limits, link inertials, and collision primitives. A <cylinder> whose two ends carry
// <sphere>s of the same radius (as in the Panda's collision URDF) becomes one capsule; a lone cylinder is
// covered by a capsule of the same radius and length (conservative) with a warning. <mesh> collision
// geometry (STL, OBJ, COLLADA; `package://`, `file://` or relative to the URDF) is read and covered by a
// fitted capsule (or k capsules, or its convex hull), unless the sidecar gives the link's bodies.
//
// A sidecar YAML file next to the URDF, `<stem>.riskspace.yaml`, adds what URDF lacks: capsules that
// replace mesh geometry, the flange link, a home configuration, locked joints, acceleration limits,
// disabled self-collision pairs (or an SRDF that lists them), links left unprotected on purpose
// (format: docs/robots.md). A link that moves (its joint is not fixed) and has no collision bodies is an
// error unless the sidecar lists it in `unprotected`.
//
// Errors are InputError naming the file, the line, the element and the value.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "riskspace/mesh.hpp"
#include "riskspace/model.hpp"

namespace riskspace {

struct UrdfOptions {
  /// Sidecar to apply. Empty: use `<stem>.riskspace.yaml` next to the URDF if it exists.
  std::string sidecar_path;
  /// false: ignore any sidecar.
  bool use_sidecar = true;
  /// Where `package://NAME/...` is looked for, first: each folder is the package NAME itself (its last
  /// component is NAME) or holds a folder NAME. Then the sidecar's `package_path`, then the folders of the
  /// environment variable RISKSPACE_PACKAGE_PATH (colon-separated).
  std::vector<std::string> package_path;
  bool use_package_path_env = true;
  /// Fit bodies to the meshes also for links whose bodies the sidecar gives (the fitted bodies replace
  /// the sidecar's); the sidecar's `fit_meshes: true` does the same.
  bool fit_meshes = false;
  /// How bodies are fitted to a mesh where the sidecar's `mesh_fit` does not say (default: one capsule).
  std::optional<MeshFit> mesh_fit;
  /// An SRDF whose <disable_collisions> pairs are added (besides the sidecar's `srdf`).
  std::string srdf_path;
  /// Folder that mesh paths relative to the URDF are relative to; empty: the URDF file's folder.
  std::string urdf_dir;
  MeshLimits mesh_limits;
  /// When given, receives the meshes read for each link, in the link frame (URDF origin and scale applied),
  /// for checks and tools.
  std::map<std::string, std::vector<TriangleMesh>>* meshes_out = nullptr;
};

/// Loads a URDF file (and its sidecar).
Model loadUrdf(const std::string& path, const UrdfOptions& options = {});

/// Loads a URDF from memory. `source` names it in errors; `sidecar_yaml`, when given, is applied
/// (named `sidecar_source` in errors).
Model loadUrdfString(const std::string& xml, const std::string& source,
                     const std::optional<std::string>& sidecar_yaml = std::nullopt,
                     const std::string& sidecar_source = "");
/// The same with load options (sidecar_path and use_sidecar are not used: the sidecar is the text given).
Model loadUrdfString(const std::string& xml, const std::string& source, const std::optional<std::string>& sidecar_yaml,
                     const std::string& sidecar_source, const UrdfOptions& options);

/// Where `uri` (a URDF <mesh filename>: package://NAME/PATH, file://PATH, or a path relative to `urdf_dir`)
/// is, through `package_path` (then RISKSPACE_PACKAGE_PATH when `use_env`). InputError (source
/// `urdf_source`, `line`, `field`, the URI) naming every place looked in when it does not resolve.
std::string resolveMeshUri(const std::string& uri, const std::string& urdf_dir, const std::vector<std::string>& package_path,
                           bool use_env, const std::string& urdf_source, int line, const std::string& field);

/// The disabled self-collision pairs of an SRDF (`<disable_collisions link1 link2 reason>`), checked against
/// the robot's link names: InputError naming the file, the line, the element and the link for an unknown link.
std::vector<Model::DisabledPair> loadSrdfDisabledPairs(const std::string& path, const std::vector<std::string>& link_names);

/// What protects a link, in words: its bodies' origins ("sidecar ...", "urdf ...", "fitted capsule from
/// mesh URI"), or "unprotected (listed in the sidecar)", or "no bodies (fixed to its parent)".
std::string linkProtection(const Model& model, int link);

}  // namespace riskspace
