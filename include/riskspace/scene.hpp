// The environment: bodies that are not the robot (fixtures, obstacles, human limbs), and their state at
// one instant.
//
// A Scene describes the bodies once (shape in the body's own frame, name, whether it is a fixture). A
// SceneState, sized once for a scene, says each cycle where every body is and how it moves: either as a
// rigid motion of the body frame, or, for capsules and spheres (human limbs), as end points that move on
// their own (the capsule's length may change, as a tracked limb's does).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "riskspace/shapes.hpp"

namespace riskspace {

struct EnvironmentBody {
  std::string name;
  Shape shape;  ///< in the body frame
  /// Where the body is at rest (fixtures) or starts (everything else).
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  /// A fixture never moves (tables, walls). Fixtures that overlap the robot at its zero or home pose are
  /// excluded from the risk space (the robot stands on its table); moving bodies never are.
  bool fixed = false;
  /// [m] the buffer d̄ of this body's pairs with the robot; 0: the risk space's `cartesian_buffer` (d_C). A
  /// table under the robot wants less than a person.
  double buffer = 0.0;
};

struct Scene {
  std::vector<EnvironmentBody> bodies;

  /// Index of the body called `name`, or -1.
  int bodyIndex(const std::string& name) const;
  /// Index of the body called `name`; InputError naming it (and the bodies there are) when there is none.
  int body(const std::string& name) const;
  /// A number that tells the layout of the bodies (count, names, shape kinds) apart: a SceneState made for
  /// one scene is refused by a risk space built for another (RiskStatus::SceneMismatch).
  std::uint64_t layout() const;
};

/// How one environment body is and moves at one instant (world frame, SI units).
struct BodyMotion {
  // Rigid motion: the pose of the body frame, the linear velocity and acceleration of its origin, its
  // angular velocity and acceleration.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d dw = Eigen::Vector3d::Zero();
  // Free ends (capsules and spheres only): when set, the capsule is [p0, p1] in the world (a sphere is at
  // p0) and a point at fraction s along it moves with (1 - s) v0 + s v1, accelerates with (1 - s) a0 + s a1.
  bool free_ends = false;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero(), v1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d a0 = Eigen::Vector3d::Zero(), a1 = Eigen::Vector3d::Zero();
  /// Free ends only: added to the capsule's or sphere's radius in this state (a sensed limb inflated for
  /// tracking uncertainty); setEnds resets it to 0.
  double radius_offset = 0.0;
  /// false: the body is not there (not yet appeared, gone, a limb the tracker lost): no risk pair sees it,
  /// and its other values are not used (they need not be finite).
  bool visible = true;
};

/// The state of every body of a scene at one instant. Sized once; setting it allocates nothing.
///
/// Body b is `Scene::bodies[b]` of the scene it was made for (look indices up by name once, at set-up:
/// Scene::body). Every body starts visible, at its rest pose, not moving. Motion is always stated: a
/// moving body needs its velocities (they enter ṙ_+ through the environment's own motion), a body at rest
/// says so (setStill, setEndsStill).
struct SceneState {
  explicit SceneState(const Scene& scene);

  double time = 0.0;
  std::vector<BodyMotion> bodies;
  /// The data is older than its sensor's timeout: the avoidance cycle brakes instead of acting on it.
  bool stale = false;
  std::uint64_t layout = 0;  ///< Scene::layout() of the scene it was made for

  /// A body moving rigidly: pose, linear velocity of its origin, angular velocity, and (optional, default
  /// zero) their accelerations. Makes it visible.
  void setRigid(int body, const Eigen::Isometry3d& pose, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                const Eigen::Vector3d& a = Eigen::Vector3d::Zero(), const Eigen::Vector3d& dw = Eigen::Vector3d::Zero());
  /// A rigid body at rest at `pose`. Makes it visible.
  void setStill(int body, const Eigen::Isometry3d& pose);
  /// A capsule (or sphere, p1 ignored) given by its moving end points: positions, velocities and
  /// (optional, default zero) accelerations; radius_offset back to 0. Makes it visible.
  void setEnds(int body, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& v0,
               const Eigen::Vector3d& v1, const Eigen::Vector3d& a0 = Eigen::Vector3d::Zero(),
               const Eigen::Vector3d& a1 = Eigen::Vector3d::Zero());
  /// A capsule (or sphere) at rest with these end points. Makes it visible.
  void setEndsStill(int body, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1);
  /// Shows or hides a body (a hidden body keeps its last values).
  void setVisible(int body, bool visible) { bodies[static_cast<size_t>(body)].visible = visible; }
  /// True when every number of every visible body (and the time) is finite.
  bool allFinite() const;
};

}  // namespace riskspace
