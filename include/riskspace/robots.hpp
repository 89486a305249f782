// Built-in robots and one entry point that loads a robot by name or path.
//
// Built-ins (embedded in the library, copies of the files in data/robots/):
//   ur5e      Universal Robots UR5e, URDF + capsule sidecar (6 dof)
//   panda     Franka Emika Panda, URDF with primitive collision geometry; fingers locked open (7 dof)
//   ur5e_dh   the UR5e's official standard DH table (kinematics only, no collision bodies)
//   panda_dh  the Panda's modified (Craig) DH table from Franka's documentation (kinematics only)
#pragma once

#include <string>
#include <vector>

#include "riskspace/model.hpp"
#include "riskspace/urdf.hpp"

namespace riskspace {

/// Names of the built-in robots.
std::vector<std::string> builtinRobotNames();

/// Loads a built-in robot; InputError for an unknown name.
Model loadBuiltinRobot(const std::string& name);

/// The embedded text of a built-in data file (e.g. "ur5e.urdf"); InputError if there is none.
const std::string& builtinRobotFile(const std::string& file_name);

/// A built-in name, or a path to a URDF (.urdf, .xml) or DH table (.yaml, .yml).
Model loadRobot(const std::string& name_or_path);
/// The same with URDF load options (package path, mesh fitting, SRDF; sidecar_path names another
/// sidecar); a DH table takes none of them.
Model loadRobot(const std::string& name_or_path, const UrdfOptions& options);

/// A robot and, when it came from a URDF, that URDF's text and name (for plants that read URDF).
struct LoadedRobot {
  Model model;
  std::string urdf_text;    ///< empty for DH tables
  std::string urdf_source;
};
LoadedRobot loadRobotWithUrdf(const std::string& name_or_path);
/// The same with another sidecar (a file) in place of the robot's own: a built-in URDF robot or a URDF
/// file. InputError for a DH table (it has no sidecar) or a sidecar that does not load.
LoadedRobot loadRobotWithSidecar(const std::string& name_or_path, const std::string& sidecar_path);

}  // namespace riskspace
