// The avoidance cycle as one object: what a robot driver calls once per control cycle (docs/math.md §6).
//
//   sensed scene → risk evaluation → nominal task → avoidance law → stale-data braking → limits → command
//
// An AvoidanceController is built once from the robot model, the scene's bodies, the risk options, the
// nominal task, the chosen law and the limits handling; it is immutable and may be shared between threads.
// An AvoidanceWorkspace, sized once for a controller, holds everything a cycle writes. Then, per cycle:
//
//   riskspace::AvoidanceWorkspace ws(ctrl);
//   riskspace::SceneState scene_state(ctrl.scene());  // body b is ctrl.scene().bodies[b] (ctrl.scene().body("name"))
//   riskspace::RobotState state(ctrl.dof());          // sized once
//   riskspace::References refs(ctrl.dof());           // the nominal task's references
//   riskspace::Command cmd(ctrl.dof());               // the command and the cycle's telemetry
//   ...
//   state.q = ...; state.qd = ...;            // measured
//   scene_state.setEnds(...);                         // sensed (scene_state.stale = true when the data is old)
//   riskspace::cycle(ctrl, ws, state, scene_state, refs, cmd);
//   send(cmd.kind == CommandKind::Velocity ? cmd.qd : cmd.qdd);
//
// cycle() allocates nothing, throws nothing, does no I/O, and its work is bounded by the number of pairs.
// Bad values (non-finite state, scene or references, stale data) give a status and a safe (braking)
// command, never a NaN.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "riskspace/baselines.hpp"
#include "riskspace/controller.hpp"
#include "riskspace/linalg.hpp"
#include "riskspace/model.hpp"
#include "riskspace/nominal.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/scene.hpp"
#include "riskspace/ssm.hpp"
#include "riskspace/enum_names.hpp"

namespace riskspace {

/// Which law avoids collisions (the baselines are the paper's Simulation 3 comparison).
enum class AvoidanceKind {
  None,               ///< the nominal task alone (no avoidance; the risk space is still evaluated and reported)
  VirtualImpedance,   ///< the paper's law, with its boundary layer ("vic")
  TransposeJacobian,  ///< Eq. 34 ("transpose_jacobian")
  VelocityLevel,      ///< Eq. 35-36, a joint velocity command ("velocity_level")
  /// Speed and separation monitoring (ISO/TS 15066), the industrial alternative ("ssm"): the nominal task
  /// slowed down by a speed override so that the separation margin stays >= 0, braked to a stop when no
  /// speed is allowed; it never moves the robot away (docs/math.md §8)
  Ssm,
};
const char* avoidanceKindName(AvoidanceKind kind);
template <>
struct EnumNames<AvoidanceKind> {
  static constexpr std::array<NamedValue<AvoidanceKind>, 5> table{{{AvoidanceKind::VirtualImpedance, "vic"}, {AvoidanceKind::TransposeJacobian, "transpose_jacobian"}, {AvoidanceKind::VelocityLevel, "velocity_level"}, {AvoidanceKind::None, "none"}, {AvoidanceKind::Ssm, "ssm"}}};
};

/// The robot's own task q̈_o, kept in the risk Jacobian's null space by the virtual impedance law.
struct NominalTaskParams {
  enum class Kind { None, JointImpedance, CartesianImpedance };
  Kind kind = Kind::JointImpedance;
  JointImpedance joint;                ///< gains, one per dof (JointImpedance)
  CartesianImpedanceParams cartesian;  ///< CartesianImpedance (also the tool point of the baselines' task term)
  /// Switch the orientation rows off while any pair is active (the paper's Experiment 1).
  bool orientation_off_while_avoiding = false;
};
template <>
struct EnumNames<NominalTaskParams::Kind> {
  static constexpr std::array<NamedValue<NominalTaskParams::Kind>, 3> table{{{NominalTaskParams::Kind::JointImpedance, "joint_impedance"},
                                                                             {NominalTaskParams::Kind::CartesianImpedance, "cartesian_impedance"},
                                                                             {NominalTaskParams::Kind::None, "none"}}};
};

/// How a command that exceeds the robot's limits is brought within them (docs/math.md §6).
enum class Saturation {
  /// Bounds from the position (the braking distance the acceleration limit allows), velocity and
  /// acceleration limits, met with priorities: the avoidance first (re-solved on the joints still free
  /// when some saturate: saturation in the null space, Flacco, De Luca & Khatib 2012), the nominal task
  /// with what is left (scaled, never undoing the avoidance); an avoidance that cannot be met is scaled,
  /// never dropped. Joints never pass their position limits. The default.
  Priority,
  /// The whole command scaled down by one factor so that |q̈_j| <= the acceleration limits (and the
  /// integrated velocity command to the velocity limits); position limits only as risk pairs. For comparison.
  Uniform,
};
const char* saturationName(Saturation saturation);
template <>
struct EnumNames<Saturation> {
  static constexpr std::array<NamedValue<Saturation>, 2> table{{{Saturation::Priority, "priority"}, {Saturation::Uniform, "uniform"}}};
};

/// How commands are kept within the model's limits (where the model knows them).
struct LimitOptions {
  bool saturate = true;  ///< false: no limits at all (the law's command as it is)
  Saturation saturation = Saturation::Priority;
};

struct AvoidanceConfig {
  AvoidanceKind law = AvoidanceKind::VirtualImpedance;
  /// The virtual impedance law; its σ_thre also classifies the baselines' cycles into regions, and its
  /// brake gain makes every law's safe command.
  VicParams vic;
  TransposeJacobianParams transpose_jacobian;
  VelocityLevelParams velocity_level;
  /// The ssm law's separation (its `bodies` are the people it keeps its distance to; empty: every body).
  SsmParams ssm;
  NominalTaskParams nominal;
  LimitOptions limits;
  double control_rate = 20000.0;  ///< [Hz] the rate cycle() runs at
  /// [1/s] K: a velocity command q̇_c implies the acceleration K (q̇_c − q̇) (telemetry, and plants that take
  /// accelerations); 0: the control rate (q̇_c reached in one cycle).
  double velocity_gain = 0.0;
};

/// What the robot is now (measured): sized for the controller's model.
struct RobotState {
  RobotState() = default;
  explicit RobotState(int dof);
  Eigen::VectorXd q;   ///< [rad or m]
  Eigen::VectorXd qd;  ///< [rad/s or m/s]
};

/// The nominal task's references at this cycle.
struct References {
  References() = default;
  explicit References(int dof);  ///< zeros, and the target at the origin
  Eigen::VectorXd q, qd, qdd;  ///< joint impedance: q_r, q̇_r, q̈_r
  CartesianTarget cartesian;   ///< Cartesian impedance (and the baselines' task term): the tool's target
};

enum class CommandKind {
  Acceleration,  ///< q̈ [rad/s²] in Command::qdd
  Velocity,      ///< q̇ [rad/s] in Command::qd (the velocity-level law); Command::qdd holds what it implies
};
const char* commandKindName(CommandKind kind);
template <>
struct EnumNames<CommandKind> {
  static constexpr std::array<NamedValue<CommandKind>, 2> table{{{CommandKind::Acceleration, "acceleration"}, {CommandKind::Velocity, "velocity"}}};
};

/// What one cycle did.
struct CycleTelemetry {
  ControlStatus status = ControlStatus::Ok;  ///< not Ok: the command is the braking command
  Region region = Region::Outside;   ///< Eq. 25; the baselines are classified by σ_min against σ_thre
  int m = 0;                         ///< active pairs
  int in_layer = 0;                  ///< singular values with ψ < 1 (the virtual impedance law only)
  double sigma_min = 0.0;            ///< smallest singular value of J (0 when m = 0)
  double r_plus_norm = 0.0;          ///< ‖r_+‖
  double b_f = 1.0;                  ///< variable damping factor (the virtual impedance law)
  bool avoiding = false;             ///< some pair is active (m > 0)
  bool saturated = false;            ///< the limits changed the command
  bool stale = false;                ///< the scene was stale: the command is the braking command
  double task_scale = 1.0;           ///< priority saturation: the share of the nominal task kept (0..1)
  double avoidance_scale = 1.0;      ///< priority saturation: the share of the avoidance kept (< 1: it alone was infeasible)
  int saturated_joints = 0;          ///< priority saturation: joints held at a bound while the others were re-solved
  /// The ssm law: its speed override α in [0, 1] (the nominal task's references run at α times their rate;
  /// the caller advances the references' time by α dt); 1 for the other laws.
  double speed_scale = 1.0;
};

/// The command of one cycle and its telemetry.
struct Command {
  Command() = default;
  explicit Command(int dof);
  CommandKind kind = CommandKind::Acceleration;
  Eigen::VectorXd qdd;  ///< [rad/s²] the acceleration command (Velocity: K (q̇_c − q̇))
  Eigen::VectorXd qd;   ///< [rad/s] the velocity command (kind Velocity only)
  /// Priority saturation: this cycle's bounds on q̈ and on the next cycle's q̇ (from the position limits'
  /// braking distance, the velocity and the acceleration limits; ±inf where the model has no limit).
  Eigen::VectorXd qdd_lo, qdd_hi, qd_lo, qd_hi;
  CycleTelemetry telemetry;
};

class AvoidanceController {
 public:
  /// Builds the risk space of `model` against `scene`'s bodies and the chosen law. InputError for bad
  /// parameters (non-positive gains or rates, nominal gains not sized for the model, a bad link).
  AvoidanceController(const Model& model, const Scene& scene, const RiskOptions& risk, const AvoidanceConfig& config);

  const Model& model() const noexcept { return vic_.model(); }
  const RiskSpace& space() const noexcept { return vic_.space(); }
  const Scene& scene() const noexcept { return vic_.space().scene(); }
  const AvoidanceConfig& config() const noexcept { return config_; }
  int dof() const noexcept { return vic_.model().dof(); }

  const VirtualImpedance& virtualImpedance() const noexcept { return vic_; }
  const TransposeJacobianLaw& transposeJacobian() const noexcept { return tj_; }
  const VelocityLevelLaw& velocityLevel() const noexcept { return vl_; }
  /// The Cartesian task's definition (its link and tool point): the tool position for references.
  const CartesianImpedance& cartesianTask() const noexcept { return cartesian_; }
  /// The kind of command the law gives when nothing is wrong.
  CommandKind commandKind() const noexcept;
  /// K [1/s] of a velocity command's implied acceleration (AvoidanceConfig::velocity_gain, resolved).
  double velocityGain() const noexcept;

 private:
  AvoidanceConfig config_;
  VirtualImpedance vic_;
  TransposeJacobianLaw tj_;
  VelocityLevelLaw vl_;
  CartesianImpedance cartesian_;
};

/// Everything a cycle writes, sized once for one controller.
struct AvoidanceWorkspace {
  explicit AvoidanceWorkspace(const AvoidanceController& controller);

  VicWorkspace vic;  ///< the risk evaluation (vic.risk) and the virtual impedance law's scratch
  TransposeJacobianWorkspace tj;
  VelocityLevelWorkspace vl;
  CartesianImpedance cartesian;  ///< the nominal task (it keeps state between cycles)
  ThinSvd regions;               ///< the baselines' σ_min
  Eigen::VectorXd qdd_nominal;   ///< q̈_o of the last cycle
  Eigen::Matrix3Xd Jx;           ///< the baselines' task Jacobian
  // Priority saturation (scratch).
  ThinSvd sns_svd;
  RowMatrix Jw;
  Eigen::VectorXd y, yw, uty, qdd_o_w, avoid, task, held, best, ra, ra_ref;
  std::vector<char> free;
  // The ssm law: its speed override (kept between cycles) and the references scaled by it.
  double ssm_alpha = 1.0;
  References ssm_refs;
  Eigen::VectorXd qdd_prev;  ///< the last cycle's acceleration command (the jerk limits' reference)
  bool has_prev = false;
  const RiskWorkspace& risk() const noexcept { return vic.risk; }
};

/// One control cycle: the command for the measured state, the sensed scene and the references. Allocation-
/// free, noexcept. The command is the law's unless the status is not Ok or the scene is stale; then it is
/// the braking command q̈ = −B q̇ (within the acceleration limits).
ControlStatus cycle(const AvoidanceController& controller, AvoidanceWorkspace& ws, const RobotState& state,
                    const SceneState& scene, const References& references, Command& out) noexcept;

/// Integrates a command into a joint velocity command over one period `dt` [s]: q̇_c = the velocity command
/// (kind Velocity, when `take_velocity`), else q̇_c + dt q̈; then, when the controller saturates, brought
/// within the velocity bounds (priority: each joint into the cycle's [qd_lo, qd_hi]; uniform: scaled down
/// by one factor to the velocity limits). True when it changed it. Allocation-free.
bool integrateVelocity(const AvoidanceController& controller, const Command& command, double dt,
                       Eigen::Ref<Eigen::VectorXd> qd_command, bool take_velocity = true) noexcept;

/// Scales v down uniformly so that |v_i| <= limit_i (infinite or non-positive limits: unbounded); true when
/// it had to.
bool saturateUniformly(Eigen::Ref<Eigen::VectorXd> v, const Eigen::VectorXd& limit) noexcept;

}  // namespace riskspace
