// Is a placed person plausible? The checks a scenario runs on each recorded person once its sensor pose
// places it in the world: head above pelvis, skeleton height and limb lengths in a person's range, and the
// person near the robot. Each is the median over the recording's frames where its joints are tracked, so
// one bad frame does not decide it. A failed check names the likely cause (axes flipped, a unit read as
// another, a sensor placed far away). docs/scenarios.md lists the checks and ranges.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "riskspace/human_skeleton.hpp"

namespace riskspace {

/// One check's result.
struct PlacementCheck {
  std::string check;      ///< "head_above_pelvis", "height", "upper_arm", "forearm", "thigh", "shin", "distance"
  double value = 0.0;     ///< the median measured [m]
  double low = 0.0, high = 0.0;  ///< the plausible range [m]
  long frames = 0;        ///< frames measured (those where the check's joints are all tracked)
  bool ok = true;
  std::string message;    ///< when not ok: what was measured, the range, and the likely cause
};

/// The checks that apply to `recording` (those whose joints it tracks in at least one frame), with the
/// sensor at `world_T_sensor` and the robot's base at `robot_base` (world frame, z up).
std::vector<PlacementCheck> checkPlacement(const HumanRecording& recording, const Eigen::Isometry3d& world_T_sensor,
                                           const Eigen::Vector3d& robot_base);

}  // namespace riskspace
