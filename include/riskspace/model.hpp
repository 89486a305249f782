// The robot model: an immutable kinematic tree with joint limits, link inertials and collision bodies.
//
// Conventions
// - Every link has a frame. A link's pose in its parent's frame is
//       origin * motion(value) * tip
//   where `origin` places the joint frame in the parent link frame, motion(value) is a rotation about
//   (revolute) or a translation along (prismatic) the unit `axis`, given in the joint frame and through
//   its origin, and `tip` is a fixed transform from the moved joint frame to the link frame. URDF joints
//   have tip = identity; standard DH tables put their fixed part (Rz(theta) Tz(d) Tx(a) Rx(alpha)) there.
// - Links are ordered so that a parent precedes its children; link 0 is the root. The root's frame is
//   placed in the world by `Model::base()`.
// - q has one entry per degree of freedom (dof). A joint that moves is driven by one dof; a mimic joint
//   shares its master's dof with value = multiplier * q[dof] + offset. Fixed and locked joints have no dof.
// - Units: metres, radians, seconds, kilograms, newtons.
//
// The model is built once (by the URDF or DH loaders, or by ModelBuilder) and never changes; everything a
// control cycle writes lives in workspaces (see kinematics.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "riskspace/shapes.hpp"
#include "riskspace/enum_names.hpp"

namespace riskspace {

enum class JointType { Fixed, Revolute, Prismatic };
template <>
struct EnumNames<JointType> {
  static constexpr std::array<NamedValue<JointType>, 3> table{{{JointType::Fixed, "fixed"}, {JointType::Revolute, "revolute"}, {JointType::Prismatic, "prismatic"}}};
};

/// "fixed", "revolute" or "prismatic".
const char* jointTypeName(JointType type);

/// Limits of one joint. Unknown limits are +/- infinity.
struct JointLimits {
  bool has_position = false;  ///< false for continuous joints
  double lower = -std::numeric_limits<double>::infinity();  ///< rad or m
  double upper = std::numeric_limits<double>::infinity();   ///< rad or m
  double velocity = std::numeric_limits<double>::infinity();      ///< rad/s or m/s
  double acceleration = std::numeric_limits<double>::infinity();  ///< rad/s^2 or m/s^2
  double effort = std::numeric_limits<double>::infinity();        ///< N m or N
  double jerk = std::numeric_limits<double>::infinity();          ///< rad/s^3 or m/s^3
};

/// Facts about a joint that the kinematics uses to take shortcuts; computed by the builder.
struct JointShortcut {
  int axis = -1;             ///< 0, 1 or 2 when the axis is exactly +/- x, y or z of the joint frame; else -1
  double sign = 1.0;         ///< the axis is sign * e_axis
  bool tip_identity = true;  ///< tip is the identity
};

/// The joint that connects a link to its parent (see the conventions above).
struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the joint frame
  Eigen::Isometry3d tip = Eigen::Isometry3d::Identity();
  int dof = -1;             ///< index into q; -1 when the joint does not move (set by the builder)
  double multiplier = 1.0;  ///< value = multiplier * q[dof] + offset
  double offset = 0.0;
  std::string mimic;        ///< name of the master joint for a mimic joint, else empty
  JointLimits limits;
  std::string note;         ///< e.g. "locked at 0.04" (set by the builder)
  JointShortcut shortcut;   ///< set by the builder
};

/// Mass properties in the link frame; `inertia` is about the centre of mass, in link-frame axes.
struct Inertial {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

/// One convex collision body fixed on a link, described in the link frame.
struct CollisionBody {
  std::string name;   ///< unique within the model, e.g. "upper_arm_link/0"
  Shape shape;
  std::string from;   ///< where it came from, e.g. "urdf cylinder + 2 spheres", "sidecar"
};

struct Link {
  std::string name;
  std::string parent_name;  ///< empty for the root
  int parent = -1;          ///< index of the parent link; -1 for the root (set by the builder)
  Joint joint;              ///< joint from the parent to this link (Fixed, identity for the root)
  Inertial inertial;
  std::vector<CollisionBody> bodies;
};

class Model {
 public:
  /// An empty model (no links, no dofs): a placeholder to assign a loaded model to.
  Model() = default;

  const std::string& name() const noexcept { return name_; }
  /// Where the model came from: a file path, or "builtin:<name>".
  const std::string& source() const noexcept { return source_; }

  int numLinks() const noexcept { return static_cast<int>(links_.size()); }
  const Link& link(int i) const { return links_[static_cast<size_t>(i)]; }
  std::span<const Link> links() const noexcept { return links_; }
  /// Index of the link called `name`, or -1.
  int linkIndex(std::string_view name) const;

  int dof() const noexcept { return dof_; }
  /// Link whose (master) joint is driven by dof i.
  int dofLink(int i) const { return dof_link_[static_cast<size_t>(i)]; }
  const std::vector<std::string>& dofNames() const noexcept { return dof_names_; }
  /// Index of the dof driven by the joint called `joint_name`, or -1.
  int dofIndex(std::string_view joint_name) const;

  /// Links on the path from the root to `link` (inclusive) whose joints move, root first. A point fixed
  /// on `link` moves with exactly these joints.
  std::span<const int> support(int link) const {
    const auto b = static_cast<size_t>(support_offset_[static_cast<size_t>(link)]);
    const auto e = static_cast<size_t>(support_offset_[static_cast<size_t>(link) + 1]);
    return {support_data_.data() + b, e - b};
  }
  /// The same joints as support(link), with what a Jacobian column needs, packed for the hot path.
  struct SupportJoint {
    int link;           ///< the link whose joint this is
    int dof;            ///< the column it adds to
    double multiplier;  ///< column = multiplier * (axis x (p - axis point)) or multiplier * axis
    bool revolute;
  };
  std::span<const SupportJoint> supportJoints(int link) const {
    const auto b = static_cast<size_t>(support_offset_[static_cast<size_t>(link)]);
    const auto e = static_cast<size_t>(support_offset_[static_cast<size_t>(link) + 1]);
    return {support_joints_.data() + b, e - b};
  }
  /// True when `ancestor` lies on the path from the root to `link` (a link is its own ancestor).
  bool isAncestor(int ancestor, int link) const;

  /// The tool flange link (where tools attach; the end of the chain used by Cartesian controllers).
  int flange() const noexcept { return flange_; }
  /// Pose of the root link frame in the world.
  const Eigen::Isometry3d& base() const noexcept { return base_; }
  /// A copy of this model placed at `world_T_root`.
  Model withBase(const Eigen::Isometry3d& world_T_root) const;
  /// Which limit withLimit() replaces.
  enum class Limit { Velocity, Acceleration, Effort, Jerk };
  /// A copy with one dof's velocity [rad/s, m/s], acceleration [rad/s², m/s²], effort [N m, N] or jerk limit
  /// replaced (its joint's limits too; joints that mimic it follow). InputError (naming `source`) for a
  /// dof out of range or a limit that is not positive (infinity: unknown).
  Model withLimit(int dof, Limit which, double value, const std::string& source = "") const;

  /// Per-dof limits (from the dof's master joint); +/- infinity where unknown.
  const Eigen::VectorXd& lowerLimits() const noexcept { return lower_; }
  const Eigen::VectorXd& upperLimits() const noexcept { return upper_; }
  const Eigen::VectorXd& velocityLimits() const noexcept { return velocity_; }
  const Eigen::VectorXd& accelerationLimits() const noexcept { return acceleration_; }
  const Eigen::VectorXd& effortLimits() const noexcept { return effort_; }
  /// Jerk limits where the robot's maker publishes them (Franka): the priority saturation keeps q̈ within
  /// J·dt of its last command, and its braking distance includes the ramp to full deceleration.
  const Eigen::VectorXd& jerkLimits() const noexcept { return jerk_; }
  /// True for dofs with position limits (not continuous).
  bool hasPositionLimits(int dof) const { return has_position_[static_cast<size_t>(dof)] != 0; }
  /// A named rest configuration ("home"); inside the limits.
  const Eigen::VectorXd& home() const noexcept { return home_; }

  /// Link pairs the robot description says never to check for self-collision (they cannot collide by
  /// design, or their bodies approximate the links too coarsely to tell), with the reason.
  struct DisabledPair {
    std::string link_a, link_b, reason;
  };
  const std::vector<DisabledPair>& disabledCollisions() const noexcept { return disabled_; }
  bool collisionDisabled(const std::string& link_a, const std::string& link_b) const;

  /// Things the loader skipped or approximated (mesh geometry, lone cylinders, ...).
  const std::vector<std::string>& warnings() const noexcept { return warnings_; }

  /// [m] An upper bound of how far any link frame can be from the base: the largest sum of joint offsets
  /// (origin and tip translations) along a chain from the root, prismatic travel included. A UR5e: 1.1 m.
  double reach() const;

  /// Total number of collision bodies over all links.
  int numBodies() const noexcept { return num_bodies_; }

 private:
  friend class ModelBuilder;

  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  int dof_ = 0;
  std::vector<int> dof_link_;
  std::vector<std::string> dof_names_;
  std::vector<int> support_offset_;  // support of link i = support_data_[offset[i] .. offset[i+1])
  std::vector<int> support_data_;
  std::vector<SupportJoint> support_joints_;
  int flange_ = 0;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  Eigen::VectorXd lower_, upper_, velocity_, acceleration_, effort_, jerk_, home_;
  std::vector<char> has_position_;
  std::vector<std::string> warnings_;
  std::vector<DisabledPair> disabled_;
  int num_bodies_ = 0;
};

/// Assembles and validates a Model. Links may be added in any order; build() orders them (parents
/// first, siblings in the order added), assigns dofs in that order, and checks the tree: one root,
/// unique link and joint names, every parent exists, no link with two parents, no cycle, finite
/// transforms, unit axes, valid limits and shapes. Errors are InputError naming the model's source.
/// The most links a model may have (docs/reliability.md): self-collision pairs grow with its square.
inline constexpr std::size_t kMaxLinks = 1024;

/// Beyond this reach [m] a model is likely in the wrong unit (docs/reliability.md).
inline constexpr double kMaxPlausibleReach = 5.0;
/// A warning when the model reaches farther than kMaxPlausibleReach (a model in millimetres read as metres),
/// else "". The builder adds it to Model::warnings(); a scenario warns with it (--strict: an error).
std::string robotSizeWarning(const Model& m);

class ModelBuilder {
 public:
  ModelBuilder(std::string name, std::string source);

  /// Adds a link; `link.parent_name` empty makes it the root. `line` (1-based, 0 if unknown) is where the
  /// link's joint is described in the source, for error messages.
  void addLink(Link link, int line = 0);
  /// Turns the named joint into a fixed one at `value` (and the joints that mimic it too).
  void lockJoint(const std::string& joint_name, double value);
  /// Replaces all collision bodies of a link.
  void setBodies(const std::string& link_name, std::vector<CollisionBody> bodies);
  void setAccelerationLimit(const std::string& joint_name, double limit);
  void setJerkLimit(const std::string& joint_name, double limit);
  /// Default: the last link in order (a leaf of the tree).
  void setFlange(std::string link_name);
  /// Default: 0 for each dof, moved to the middle of the range where 0 lies outside the limits.
  void setHome(Eigen::VectorXd home);
  /// Home by joint name; dofs not named stay at their default.
  void setHome(std::vector<std::pair<std::string, double>> home_by_joint);
  void setBase(const Eigen::Isometry3d& world_T_root);
  void addWarning(std::string warning);
  /// Never check these two links against each other for self-collision.
  void disableCollision(const std::string& link_a, const std::string& link_b, const std::string& reason);

  bool hasLink(const std::string& name) const;
  bool hasJoint(const std::string& name) const;

  Model build() const;

 private:
  std::string name_;
  std::string source_;
  std::vector<Link> links_;
  std::vector<int> lines_;
  std::vector<std::pair<std::string, double>> locks_;
  std::vector<std::pair<std::string, double>> acc_limits_, jerk_limits_;
  std::string flange_;
  Eigen::VectorXd home_;
  bool has_home_ = false;
  std::vector<std::pair<std::string, double>> home_by_joint_;
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  std::vector<std::string> warnings_;
  std::vector<Model::DisabledPair> disabled_;
};

}  // namespace riskspace
