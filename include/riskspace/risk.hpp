// The risk space (Lo, Cheng & Huang 2015, Section 2; docs/math.md §3): every possible collision is one
// pair, each pair one entry of the risk vector.
//
// Pairs (built once, in a fixed order, so pair k is the same physical pair in every cycle):
//   robot body vs environment body, robot body vs robot body on non-adjacent links (self), and two
//   joint-limit entries (upper, lower) per dof with position limits.
// Per cycle, for the active pairs (distance d < buffer d̄):
//   r   = (d̄ - d) / d̄                         (Eq. 5; > 1 in penetration, not clamped)
//   r_+ = φ(r),  J = diag(φ'(r)) J_r           (Eq. 3, 8, 9)
//   ṙ_+ = J q̇ + ṙ_env                          (ṙ_env: the part due to the environment's own motion)
//   r̈_+ = J q̈ + h                              (Eq. 7, 10, 11 as corrected in docs/math.md)
//
// RiskSpace is built once and owns copies of the model and the scene's body list (what the bodies are;
// where they are comes each cycle in a SceneState made for that scene: later edits of the Scene object it
// was built from change nothing here). RiskWorkspace holds one cycle's results and is sized once;
// evaluateRisk allocates nothing, throws nothing and does no I/O.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "riskspace/geometry.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/model.hpp"
#include "riskspace/scene.hpp"
#include "riskspace/enum_names.hpp"

namespace riskspace {

/// The transformation φ of Eq. 3-4: monotone, C², φ(0) = 0, φ(1) = 1 (except the paper's r³/3), φ'(0) = 0.
enum class RiskShaping {
  Cubic,       ///< φ = r³ (default; normalized so that φ(1) = 1, Eq. 4)
  PaperCubic,  ///< φ = r³/3, as in the paper's simulations (§4.1); violates φ(1) = 1
  Quartic,     ///< φ = r⁴: smoother activation (φ''' = 0 at r = 0 too, so the commanded acceleration's
               ///< derivative is continuous when a pair activates)
};
template <>
struct EnumNames<RiskShaping> {
  static constexpr std::array<NamedValue<RiskShaping>, 3> table{{{RiskShaping::Cubic, "cubic"}, {RiskShaping::PaperCubic, "paper_cubic"}, {RiskShaping::Quartic, "quartic"}}};
};

const char* riskShapingName(RiskShaping shaping);

/// φ(r), φ'(r), φ''(r) for r >= 0.
struct Shaped {
  double phi, dphi, ddphi;
};
Shaped shapeRisk(RiskShaping shaping, double r);

/// How the bias term h treats the closest points.
enum class RiskBias {
  FixedWitness,  ///< the paper's: the closest points are body-fixed during the step (§3.2). Continuous in
                 ///< time, so the commanded acceleration is too (the default)
  Exact,         ///< adds the sliding of the closest points along segment cores (capsules, spheres), so that
                 ///< r̈_+ = J q̈ + h holds exactly; boxes and hulls keep the fixed-witness form. The sliding
                 ///< term switches when the closest feature does (a segment's end becomes its interior), so
                 ///< q̈_d then jumps
};
template <>
struct EnumNames<RiskBias> {
  static constexpr std::array<NamedValue<RiskBias>, 2> table{{{RiskBias::FixedWitness, "fixed_witness"}, {RiskBias::Exact, "exact"}}};
};

struct RiskOptions {
  double cartesian_buffer = 0.25;        ///< d_C [m], robot-environment pairs (the paper's experiments: 25 cm)
  /// [m] buffer of self pairs. The paper has one d_C for all Cartesian pairs; a robot's own links are
  /// close by design (a UR5e's wrist bodies are centimetres apart), and 25 cm on them would keep the arm
  /// permanently in the risk space, so self pairs get their own, smaller buffer.
  double self_buffer = 0.05;
  double joint_buffer = 0.17453292519943295;  ///< d_J [rad, or m for prismatic joints] (10 degrees)
  RiskShaping shaping = RiskShaping::Cubic;
  RiskBias bias = RiskBias::FixedWitness;
  bool self_collision = true;
  bool joint_limits = true;
  /// Exclude self pairs (and robot vs fixture pairs) that overlap at the zero or home configuration.
  bool exclude_overlapping = true;
  /// More exclusions: pairs of link names (self pairs), or a link and an environment body name.
  std::vector<std::pair<std::string, std::string>> excluded;
  /// Floor on the core distance in the curvature term of h (cores that nearly touch).
  double min_core_distance = 1e-3;
};

enum class PairKind { Environment, Self, JointUpper, JointLower };
const char* pairKindName(PairKind kind);
template <>
struct EnumNames<PairKind> {
  static constexpr std::array<NamedValue<PairKind>, 4> table{{{PairKind::Environment, "environment"}, {PairKind::Self, "self"}, {PairKind::JointUpper, "joint_upper"}, {PairKind::JointLower, "joint_lower"}}};
};

struct RiskPair {
  PairKind kind = PairKind::Environment;
  int body_a = -1;  ///< robot body (index into RiskSpace::robotBodies())
  int body_b = -1;  ///< robot body (Self) or environment body (Environment)
  int dof = -1;     ///< joint-limit pairs
  double buffer = 0.0;
  std::string name;
};

/// A robot body: one collision body of one link.
struct RobotBody {
  int link = -1;
  std::string name;
  WorldShape local;  ///< the shape in the link frame (hull pointer not set; see RiskSpace)
};

struct ExcludedPair {
  std::string a, b;
  std::string reason;
};

class RiskSpace {
 public:
  /// Builds the pair list; InputError for bad options (unknown link names, non-positive buffers).
  RiskSpace(const Model& model, const Scene& scene, const RiskOptions& options = {});
  // Hull pointers refer into the owned model and scene: movable, not copyable.
  RiskSpace(const RiskSpace&) = delete;
  RiskSpace& operator=(const RiskSpace&) = delete;
  RiskSpace(RiskSpace&&) noexcept = default;
  RiskSpace& operator=(RiskSpace&&) noexcept = default;

  const Model& model() const noexcept { return model_; }
  /// The bodies it was built for (its own copy): make SceneStates from this.
  const Scene& scene() const noexcept { return scene_; }
  /// scene().layout(), computed once.
  std::uint64_t sceneLayout() const noexcept { return layout_; }
  const RiskOptions& options() const noexcept { return options_; }
  const std::vector<RiskPair>& pairs() const noexcept { return pairs_; }
  const std::vector<RobotBody>& robotBodies() const noexcept { return robot_bodies_; }
  /// Pairs left out, and why (adjacent links, overlap at zero or home, the options).
  const std::vector<ExcludedPair>& excluded() const noexcept { return excluded_; }

  /// The convex hull a robot or environment body refers to (nullptr for other shapes).
  const Convex* robotHull(int body) const { return robot_hulls_[static_cast<size_t>(body)]; }
  const Convex* environmentHull(int body) const { return env_hulls_[static_cast<size_t>(body)]; }

 private:
  Model model_;
  Scene scene_;
  std::uint64_t layout_ = 0;
  RiskOptions options_;
  std::vector<RobotBody> robot_bodies_;
  std::vector<const Convex*> robot_hulls_, env_hulls_;
  std::vector<RiskPair> pairs_;
  std::vector<ExcludedPair> excluded_;
};

enum class RiskStatus {
  Ok,
  NonFiniteState,  ///< q or q̇ not finite
  NonFiniteScene,  ///< a visible body's values (or the scene's time) not finite
  SceneMismatch,   ///< the SceneState was made for another scene (its layout differs)
};
const char* riskStatusName(RiskStatus status);
template <>
struct EnumNames<RiskStatus> {
  static constexpr std::array<NamedValue<RiskStatus>, 4> table{{{RiskStatus::Ok, "ok"}, {RiskStatus::NonFiniteState, "non_finite_state"}, {RiskStatus::NonFiniteScene, "non_finite_scene"}, {RiskStatus::SceneMismatch, "scene_mismatch"}}};
};

/// One pair's state in one cycle.
struct PairState {
  bool evaluated = false;  ///< false: the broad phase proved it farther than its buffer, or it is hidden
  bool hidden = false;     ///< the environment body is not visible this cycle (distance +inf)
  bool active = false;     ///< d < d̄
  double distance = 0.0;   ///< exact when evaluated; otherwise the buffer (the broad phase proved d >= d̄), +inf when hidden
  DistanceResult geometry; ///< Cartesian pairs, when evaluated
  double r = 0.0;          ///< Eq. 5 (0 when inactive)
};

/// Everything evaluateRisk writes. The first `m` rows / entries are the active pairs, in pair order.
struct RiskWorkspace {
  explicit RiskWorkspace(const RiskSpace& space);

  KinematicsWorkspace kinematics;
  std::vector<WorldShape> robot_shapes, env_shapes;  ///< world placements this cycle
  std::vector<PairState> pairs;

  int m = 0;                 ///< number of active pairs
  std::vector<int> active;   ///< their pair indices, increasing
  Eigen::VectorXd r;         ///< r (Eq. 5)
  Eigen::VectorXd r_plus;    ///< φ(r)
  Eigen::VectorXd rdot_plus; ///< ṙ_+ = J q̇ + ṙ_env
  Eigen::VectorXd rdot_env;  ///< the environment's part of ṙ_+
  Eigen::VectorXd h;         ///< r̈_+ = J q̈ + h
  Eigen::VectorXd h_fixed;   ///< h with fixed witness points (equal to h when bias = FixedWitness)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J;  ///< rows: active pairs; n columns
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J_r;  ///< unshaped ∂r/∂q

  /// The closest robot-environment and self distances over the pairs the broad phase evaluated this cycle:
  /// exact where finite; +inf says only that every such pair is at least its buffer away (not how far). The
  /// least joint-limit margin is over every limited joint.
  double min_evaluated_distance = 0.0, min_evaluated_self_distance = 0.0, min_joint_margin = 0.0;
  int evaluated_pairs = 0;
  RiskStatus status = RiskStatus::Ok;

  // Scratch (sized once): bounding spheres of the world shapes, point Jacobians.
  std::vector<Eigen::Vector3d> robot_centers, env_centers;
  std::vector<double> robot_radii, env_radii;
  Eigen::Matrix3Xd jac_a, jac_b;
};

/// One cycle: kinematics of (q, q̇), world placements, broad phase, distances, and the risk terms of the
/// active pairs. Pairs with a hidden environment body are skipped. Non-finite q, q̇ or scene values, or a
/// SceneState made for another scene, give a status and no active pairs (m = 0).
RiskStatus evaluateRisk(const RiskSpace& space, RiskWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd, const SceneState& scene);

/// The world shape of robot body `body` for the current kinematics (also used by tests and viewers).
WorldShape robotWorldShape(const RiskSpace& space, const KinematicsWorkspace& kin, int body);
/// The world shape of environment body `body` in a scene state.
WorldShape environmentWorldShape(const RiskSpace& space, const SceneState& scene, int body);

}  // namespace riskspace
