#include "riskspace/controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

const char* boundaryLayerName(BoundaryLayer layer) { return enumName(layer); }

const char* regionName(Region region) { return enumName(region); }

const char* controlStatusName(ControlStatus status) { return enumName(status); }

LayerValue boundaryLayer(BoundaryLayer layer, double sigma, double st) {
  if (sigma >= st) return {1.0, 1.0 / sigma};
  const double x = std::max(0.0, sigma) / st;
  switch (layer) {
    case BoundaryLayer::Linear: return {x, 1.0 / st};
    case BoundaryLayer::Smoothstep: return {x * x * (3 - 2 * x), x * (3 - 2 * x) / st};
    case BoundaryLayer::Smootherstep: return {x * x * x * (10 - 15 * x + 6 * x * x), x * x * (10 - 15 * x + 6 * x * x) / st};
  }
  return {0.0, 0.0};
}

ImpedanceGains ImpedanceGains::fromBandwidth(double omega, double zeta) {
  ImpedanceGains g;
  g.k_r = omega * omega;
  g.b_r = 2.0 * zeta * omega;
  return g;
}

VirtualImpedance::VirtualImpedance(RiskSpace space, const VicParams& params)
    : VirtualImpedance(std::make_shared<const RiskSpace>(std::move(space)), params) {}

VirtualImpedance::VirtualImpedance(std::shared_ptr<const RiskSpace> space, const VicParams& params)
    : space_(std::move(space)), params_(params) {
  const std::string src = "controller parameters";
  if (!space_) throw InputError(src, 0, "space", "", "no risk space given");
  auto positive = [&](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(src, 0, name, formatNumber(v), "must be positive and finite");
  };
  positive(params_.gains.k_r, "k_r");
  positive(params_.gains.b_r, "b_r");
  positive(params_.sigma_threshold, "sigma_threshold");
  positive(params_.qdot_threshold, "qdot_threshold");
  if (!(params_.brake_gain >= 0) || !std::isfinite(params_.brake_gain))
    throw InputError(src, 0, "brake_gain", formatNumber(params_.brake_gain), "must be non-negative and finite");
  if (space_->model().dof() > kMaxDof)
    throw InputError(src, 0, "robot", std::to_string(space_->model().dof()) + " dofs",
                     "at most " + std::to_string(kMaxDof) + " dofs are supported");
}

VicWorkspace::VicWorkspace(const VirtualImpedance& vic)
    : risk(vic.space()),
      svd(static_cast<int>(vic.space().pairs().size()), vic.model().dof()),
      sigma(Eigen::VectorXd::Zero(vic.model().dof())),
      psi(Eigen::VectorXd::Zero(vic.model().dof())),
      y(static_cast<Eigen::Index>(vic.space().pairs().size())),
      uty(vic.model().dof()),
      coeff(vic.model().dof()),
      qdd_nominal(vic.model().dof()),
      prev_active(vic.space().pairs().size(), -1) {}

void brakingCommand(const Model& model, double brake_gain, const Eigen::Ref<const Eigen::VectorXd>& qd,
                    Eigen::Ref<Eigen::VectorXd> qdd_out) {
  if (!qd.allFinite()) {
    qdd_out.setZero();
    return;
  }
  qdd_out = -brake_gain * qd;
  double scale = 1.0;
  for (int i = 0; i < model.dof(); ++i) {
    const double lim = model.accelerationLimits()[i];
    if (std::isfinite(lim) && lim > 0) scale = std::max(scale, std::abs(qdd_out[i]) / lim);
  }
  if (scale > 1.0) qdd_out /= scale;  // keeps the direction
}

void limitBrakingCommand(const Model& model, double dt, const Eigen::Ref<const Eigen::VectorXd>& qd,
                         Eigen::Ref<Eigen::VectorXd> qdd_out) {
  if (!qd.allFinite()) {
    qdd_out.setZero();
    return;
  }
  double t_s = 0.0;
  bool limited = false;
  for (int i = 0; i < model.dof(); ++i) {
    const double lim = model.accelerationLimits()[i];
    if (std::isfinite(lim) && lim > 0) {
      limited = true;
      t_s = std::max(t_s, std::abs(qd[i]) / lim);
    }
  }
  if (!limited) {
    brakingCommand(model, 1.0 / dt, qd, qdd_out);
    return;
  }
  qdd_out = -qd / std::max(t_s, dt);
}

ControlStatus evaluate(const VirtualImpedance& vic, VicWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd, const SceneState& scene) {
  const RiskStatus rs = evaluateRisk(vic.space(), ws.risk, q, qd, scene);
  ws.evaluated = true;
  switch (rs) {
    case RiskStatus::Ok: return ws.telemetry.status = ControlStatus::Ok;
    case RiskStatus::NonFiniteState: return ws.telemetry.status = ControlStatus::NonFiniteState;
    case RiskStatus::NonFiniteScene: return ws.telemetry.status = ControlStatus::NonFiniteScene;
    case RiskStatus::SceneMismatch: return ws.telemetry.status = ControlStatus::SceneMismatch;
  }
  return ws.telemetry.status = ControlStatus::NumericalFailure;
}

ControlStatus command(const VirtualImpedance& vic, VicWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd_nominal, Eigen::Ref<Eigen::VectorXd> qdd_out) {
  const VicParams& p = vic.params();
  Telemetry& t = ws.telemetry;
  const RiskWorkspace& r = ws.risk;
  auto brake = [&](ControlStatus why) {
    brakingCommand(vic.model(), p.brake_gain, qd, qdd_out);
    t.status = why;
    t.region = Region::Outside;
    t.m = t.k = t.in_layer = 0;
    t.sigma_min = 0.0;
    t.r_plus_norm = 0.0;
    return why;
  };
  if (!ws.evaluated) return brake(ControlStatus::NumericalFailure);
  ws.evaluated = false;
  if (t.status != ControlStatus::Ok) return brake(t.status);
  if (!qdd_nominal.allFinite()) return brake(ControlStatus::NonFiniteNominal);

  const int m = r.m;
  t.m = m;
  t.b_f = p.variable_damping ? std::max(1.0, qd.squaredNorm() / (p.qdot_threshold * p.qdot_threshold)) : 1.0;
  t.b_r = t.b_f * p.gains.b_r;
  t.r_plus_norm = r.r_plus.head(m).norm();
  if (m == 0) {
    ws.prev_m = 0;
    qdd_out = qdd_nominal;
    t.region = Region::Outside;
    t.k = t.in_layer = 0;
    t.sigma_min = 0.0;
    return t.status = ControlStatus::Ok;
  }
  // y = −b_r ṙ_+ − k_r r_+ − h: the risk acceleration the impedance asks for, less the bias.
  ws.y.head(m) = -t.b_r * r.rdot_plus.head(m) - p.gains.k_r * r.r_plus.head(m) - r.h.head(m);
  // Warm-start the SVD when the active set is the one of the previous cycle.
  bool same = m == ws.prev_m;
  for (int i = 0; same && i < m; ++i) same = ws.prev_active[static_cast<size_t>(i)] == r.active[static_cast<size_t>(i)];
  for (int i = 0; i < m; ++i) ws.prev_active[static_cast<size_t>(i)] = r.active[static_cast<size_t>(i)];
  ws.prev_m = m;
  ws.svd.compute(r.J, m, same);
  const int k = ws.svd.rank();
  t.k = k;
  ws.svd.applyUt(ws.y, ws.uty);
  const auto V = ws.svd.V();
  const auto sigma = ws.svd.singularValues();
  t.in_layer = 0;
  for (int i = 0; i < k; ++i) {
    const LayerValue lv = boundaryLayer(p.layer, sigma[i], p.sigma_threshold);
    ws.sigma[i] = sigma[i];
    ws.psi[i] = lv.psi;
    if (lv.psi < 1.0) ++t.in_layer;
    // q̈_d = q̈_o + V Ψ [Σ⁻¹ Uᵀ y − Vᵀ q̈_o], with ψ/σ in place of ψ Σ⁻¹.
    ws.coeff[i] = lv.psi_over_sigma * ws.uty[i] - lv.psi * V.col(i).dot(qdd_nominal);
  }
  t.sigma_min = sigma[k - 1];
  t.region = t.in_layer > 0 ? Region::Boundary : Region::Protected;
  qdd_out = qdd_nominal;
  qdd_out.noalias() += V * ws.coeff.head(k);
  if (!qdd_out.allFinite()) return brake(ControlStatus::NumericalFailure);
  return t.status = ControlStatus::Ok;
}

ControlStatus step(const VirtualImpedance& vic, VicWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qd, const SceneState& scene,
                   const Eigen::Ref<const Eigen::VectorXd>& qdd_nominal, Eigen::Ref<Eigen::VectorXd> qdd_out) {
  evaluate(vic, ws, q, qd, scene);
  return command(vic, ws, qd, qdd_nominal, qdd_out);
}

void computedTorque(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::VectorXd>& F,
                    const Eigen::Ref<const Eigen::VectorXd>& qdd_d, const Eigen::Ref<const Eigen::VectorXd>& qd_d,
                    const Eigen::Ref<const Eigen::VectorXd>& qd, double G, Eigen::Ref<Eigen::VectorXd> tau_out) {
  // Eq. 13 as corrected: M (not M⁻¹) multiplies the commanded acceleration.
  const Eigen::Index n = F.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = F[i];
    for (Eigen::Index j = 0; j < n; ++j) s += M(i, j) * (qdd_d[j] + G * (qd_d[j] - qd[j]));
    tau_out[i] = s;
  }
}

}  // namespace riskspace
