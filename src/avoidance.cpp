#include "riskspace/avoidance.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

const char* avoidanceKindName(AvoidanceKind kind) { return enumName(kind); }

const char* commandKindName(CommandKind kind) { return enumName(kind); }

RobotState::RobotState(int dof) : q(Eigen::VectorXd::Zero(dof)), qd(Eigen::VectorXd::Zero(dof)) {}

References::References(int dof)
    : q(Eigen::VectorXd::Zero(dof)), qd(Eigen::VectorXd::Zero(dof)), qdd(Eigen::VectorXd::Zero(dof)) {}

Command::Command(int dof) : qdd(Eigen::VectorXd::Zero(dof)), qd(Eigen::VectorXd::Zero(dof)) {}

namespace {

const AvoidanceConfig& checkedConfig(const Model& model, const AvoidanceConfig& c) {
  const std::string src = "controller parameters";
  if (!(c.control_rate > 0) || !std::isfinite(c.control_rate))
    throw InputError(src, 0, "control_rate", formatNumber(c.control_rate), "must be positive and finite [Hz]");
  if (!(c.velocity_gain >= 0) || !std::isfinite(c.velocity_gain))
    throw InputError(src, 0, "velocity_gain", formatNumber(c.velocity_gain), "must be non-negative and finite [1/s]");
  if (c.nominal.kind == NominalTaskParams::Kind::JointImpedance) {
    const JointImpedance& j = c.nominal.joint;
    if (j.stiffness.size() != model.dof() || j.damping.size() != model.dof())
      throw InputError(src, 0, "nominal.joint",
                       std::to_string(j.stiffness.size()) + " stiffnesses, " + std::to_string(j.damping.size()) + " dampings",
                       "the joint impedance needs one stiffness and one damping per dof (" + std::to_string(model.dof()) + ")");
    for (int i = 0; i < model.dof(); ++i)
      if (!(j.stiffness[i] >= 0) || !(j.damping[i] >= 0) || !std::isfinite(j.stiffness[i]) || !std::isfinite(j.damping[i]))
        throw InputError(src, 0, "nominal.joint[" + std::to_string(i) + "]",
                         formatNumber(j.stiffness[i]) + ", " + formatNumber(j.damping[i]),
                         "stiffness and damping must be non-negative and finite");
  }
  return c;
}

}  // namespace

AvoidanceController::AvoidanceController(const Model& model, const Scene& scene, const RiskOptions& risk,
                                         const AvoidanceConfig& config)
    : config_(checkedConfig(model, config)),
      vic_(std::make_shared<const RiskSpace>(model, scene, risk), config.vic),
      tj_(vic_.sharedSpace(), config.transpose_jacobian),
      vl_(vic_.sharedSpace(), config.velocity_level),
      cartesian_(vic_.model(), config.nominal.cartesian) {}

CommandKind AvoidanceController::commandKind() const noexcept {
  return config_.law == AvoidanceKind::VelocityLevel ? CommandKind::Velocity : CommandKind::Acceleration;
}

double AvoidanceController::velocityGain() const noexcept {
  return config_.velocity_gain > 0 ? config_.velocity_gain : config_.control_rate;
}

AvoidanceWorkspace::AvoidanceWorkspace(const AvoidanceController& c)
    : vic(c.virtualImpedance()),
      tj(c.transposeJacobian()),
      vl(c.velocityLevel()),
      cartesian(c.cartesianTask()),
      regions(static_cast<int>(c.space().pairs().size()), c.dof()),
      qdd_nominal(Eigen::VectorXd::Zero(c.dof())),
      Jx(3, c.dof()) {}

bool saturateUniformly(Eigen::Ref<Eigen::VectorXd> v, const Eigen::VectorXd& limit) noexcept {
  double scale = 1.0;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isfinite(limit[i]) && limit[i] > 0) scale = std::max(scale, std::abs(v[i]) / limit[i]);
  if (scale > 1.0) {
    v /= scale;
    return true;
  }
  return false;
}

ControlStatus cycle(const AvoidanceController& ctrl, AvoidanceWorkspace& ws, const RobotState& state,
                    const SceneState& scene, const References& refs, Command& out) noexcept {
  const AvoidanceConfig& c = ctrl.config();
  const Model& model = ctrl.model();
  const CartesianImpedance& task = ctrl.cartesianTask();
  CycleTelemetry& t = out.telemetry;
  t = CycleTelemetry{};

  // 1. The risk space for the measured state and the sensed scene.
  ControlStatus status = evaluate(ctrl.virtualImpedance(), ws.vic, state.q, state.qd, scene);
  const RiskWorkspace& risk = ws.vic.risk;
  t.avoiding = risk.m > 0;

  // 2. The nominal task, on the kinematics the risk evaluation computed.
  switch (c.nominal.kind) {
    case NominalTaskParams::Kind::None: ws.qdd_nominal.setZero(); break;
    case NominalTaskParams::Kind::JointImpedance:
      c.nominal.joint.compute(state.q, state.qd, refs.q, refs.qd, refs.qdd, ws.qdd_nominal);
      break;
    case NominalTaskParams::Kind::CartesianImpedance:
      ws.cartesian.setOrientationMode(c.nominal.orientation_off_while_avoiding && t.avoiding ? OrientationMode::Free
                                                                                              : c.nominal.cartesian.orientation);
      ws.cartesian.compute(model, risk.kinematics, state.qd, refs.cartesian, ws.qdd_nominal);
      break;
  }

  // 3. The law. The baselines' task term acts on the tool point: towards the Cartesian target, or nowhere
  // (zero error) when the nominal task is not Cartesian.
  out.kind = CommandKind::Acceleration;
  const bool cartesian_task = c.nominal.kind == NominalTaskParams::Kind::CartesianImpedance;
  switch (c.law) {
    case AvoidanceKind::None:
      out.qdd = ws.qdd_nominal;
      if (status == ControlStatus::Ok && !out.qdd.allFinite()) status = ControlStatus::NonFiniteNominal;
      break;
    case AvoidanceKind::VirtualImpedance:
      status = command(ctrl.virtualImpedance(), ws.vic, state.qd, ws.qdd_nominal, out.qdd);
      break;
    case AvoidanceKind::TransposeJacobian: {
      const Eigen::Vector3d x = task.toolPosition(risk.kinematics);
      const Eigen::Vector3d x_ref = cartesian_task ? refs.cartesian.position : x;
      pointJacobian(model, risk.kinematics, task.link(), x, ws.Jx);
      const Eigen::Vector3d xd = task.toolVelocity(risk.kinematics);
      command(ctrl.transposeJacobian(), ws.tj, risk, ws.Jx, x - x_ref, xd - refs.cartesian.velocity, out.qdd);
      break;
    }
    case AvoidanceKind::VelocityLevel: {
      const Eigen::Vector3d x = task.toolPosition(risk.kinematics);
      const Eigen::Vector3d x_ref = cartesian_task ? refs.cartesian.position : x;
      pointJacobian(model, risk.kinematics, task.link(), x, ws.Jx);
      command(ctrl.velocityLevel(), ws.vl, risk, ws.Jx, x - x_ref, out.qd);
      out.kind = CommandKind::Velocity;
      out.qdd = ctrl.velocityGain() * (out.qd - state.qd);
      break;
    }
  }
  // The virtual impedance law brakes on a bad status itself; the others do it here.
  if (status != ControlStatus::Ok && c.law != AvoidanceKind::VirtualImpedance) {
    brakingCommand(model, c.vic.brake_gain, state.qd, out.qdd);
    out.kind = CommandKind::Acceleration;
  }

  // 4. Stale data of a sensed body: slow the robot to a stop instead, until data comes again.
  if (scene.stale) {
    brakingCommand(model, c.vic.brake_gain, state.qd, out.qdd);
    out.kind = CommandKind::Acceleration;
    t.stale = true;
  }

  // 5. Never a non-finite command.
  if (!out.qdd.allFinite() || (out.kind == CommandKind::Velocity && !out.qd.allFinite())) {
    brakingCommand(model, c.vic.brake_gain, state.qd, out.qdd);
    out.kind = CommandKind::Acceleration;
    status = ControlStatus::NumericalFailure;
  }

  // 6. Limits.
  if (c.limits.saturate && out.kind == CommandKind::Acceleration)
    t.saturated = saturateUniformly(out.qdd, model.accelerationLimits());

  // 7. Telemetry. Regions (Eq. 25): the baselines have no boundary layer of their own; their cycles are
  // classified by the same singular values and σ_thre, for comparable plots.
  t.status = status;
  t.r_plus_norm = risk.r_plus.head(risk.m).norm();
  if (c.law == AvoidanceKind::VirtualImpedance) {
    const Telemetry& v = ws.vic.telemetry;
    t.m = v.m;
    t.in_layer = v.in_layer;
    t.sigma_min = v.sigma_min;
    t.b_f = v.b_f;
    t.region = v.m > 0 ? v.region : Region::Outside;
  } else if (risk.m > 0) {
    const ThinSvd* svd = &ws.tj.svd;  // the transpose Jacobian law decomposed this cycle's J already
    if (c.law != AvoidanceKind::TransposeJacobian) {
      ws.regions.compute(risk.J, risk.m);
      svd = &ws.regions;
    }
    const auto s = svd->singularValues();
    t.m = risk.m;
    t.sigma_min = s[s.size() - 1];
    t.region = t.sigma_min >= c.vic.sigma_threshold ? Region::Protected : Region::Boundary;
  }
  return status;
}

bool integrateVelocity(const AvoidanceController& ctrl, const Command& cmd, double dt, Eigen::Ref<Eigen::VectorXd> qd_c,
                       bool take_velocity) noexcept {
  if (take_velocity && cmd.kind == CommandKind::Velocity) qd_c = cmd.qd;
  else qd_c += dt * cmd.qdd;
  return ctrl.config().limits.saturate && saturateUniformly(qd_c, ctrl.model().velocityLimits());
}

}  // namespace riskspace
