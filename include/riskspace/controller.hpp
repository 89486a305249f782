// Virtual impedance control in the risk space (Lo, Cheng & Huang 2015, Section 3; docs/math.md §4).
//
// Each cycle, given the state (q, q̇), the scene and the nominal controller's q̈_o, the controller commands
//
//   q̈_d = q̈_o + V Ψ [ Σ⁻¹ Uᵀ (−b_r ṙ_+ − k_r r_+ − h) − Vᵀ q̈_o ]
//
// with J = U Σ Vᵀ the thin SVD of the risk Jacobian and Ψ = diag(ψ(σ_i)) the boundary layer. With a static
// environment (ṙ_+ = J q̇, h = J̇q̇) this is Eq. 22; with a moving one it keeps the risk dynamics
// r̈_+ = −b_r ṙ_+ − k_r r_+ (Eq. 16) wherever Ψ = I. b_r = b_f b_r,desired with the continuous variable
// damping b_f = max(1, (‖q̇‖/q̇_thre)²) (Eq. 33, corrected).
//
// Real-time: after construction nothing here allocates, throws or does I/O; the work per cycle is
// bounded by the number of pairs. Non-finite inputs give a status and a braking command, never a NaN.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "riskspace/linalg.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/enum_names.hpp"

namespace riskspace {

/// ψ on [0, σ_thre): increasing, ψ(0) = 0, ψ(σ_thre) = 1, with ψ(σ)/σ bounded (Eq. 21).
enum class BoundaryLayer {
  Linear,        ///< ψ = x (x = σ/σ_thre); ψ/σ = 1/σ_thre
  Smoothstep,    ///< ψ = 3x² − 2x³: C¹ at σ_thre, ψ/σ → 0 as σ → 0 (default)
  Smootherstep,  ///< ψ = 6x⁵ − 15x⁴ + 10x³: C² at σ_thre
};
const char* boundaryLayerName(BoundaryLayer layer);
template <>
struct EnumNames<BoundaryLayer> {
  static constexpr std::array<NamedValue<BoundaryLayer>, 3> table{{{BoundaryLayer::Linear, "linear"}, {BoundaryLayer::Smoothstep, "smoothstep"}, {BoundaryLayer::Smootherstep, "smootherstep"}}};
};

/// ψ(σ) and ψ(σ)/σ (the latter computed without dividing by a vanishing σ).
struct LayerValue {
  double psi, psi_over_sigma;
};
LayerValue boundaryLayer(BoundaryLayer layer, double sigma, double sigma_threshold);

/// Stiffness and damping of the risk dynamics r̈_+ + b_r ṙ_+ + k_r r_+ = 0 (Eq. 16).
struct ImpedanceGains {
  double k_r = 100.0;  ///< [1/s²] (the paper's experiments)
  double b_r = 20.0;   ///< [1/s]  (critically damped with k_r = 100)
  /// k_r = ω², b_r = 2 ζ ω for a natural frequency ω [rad/s] and damping ratio ζ.
  static ImpedanceGains fromBandwidth(double omega, double zeta = 1.0);
};

struct VicParams {
  ImpedanceGains gains;
  double sigma_threshold = 0.01;  ///< σ_thre (the paper's experiments)
  BoundaryLayer layer = BoundaryLayer::Smoothstep;
  double qdot_threshold = 10.0;   ///< q̇_thre [rad/s] of the variable damping (the paper's simulations)
  bool variable_damping = true;
  /// Braking gain B [1/s] of the safe command q̈ = −B q̇ (within the acceleration limits).
  double brake_gain = 10.0;
};

/// Which part of the joint space the cycle is in (Eq. 25).
enum class Region {
  Outside,   ///< S_O: no active pair (m = 0)
  Protected, ///< S_P: active, every ψ = 1
  Boundary,  ///< S_B: active, some singular value in the boundary layer (ψ < 1)
};
const char* regionName(Region region);
template <>
struct EnumNames<Region> {
  static constexpr std::array<NamedValue<Region>, 3> table{{{Region::Outside, "S_O"}, {Region::Protected, "S_P"}, {Region::Boundary, "S_B"}}};
};

enum class ControlStatus {
  Ok,
  NonFiniteState,    ///< q or q̇ not finite: braking (or zero) command
  NonFiniteScene,    ///< scene values not finite: braking command
  SceneMismatch,     ///< the scene state was made for another scene: braking command
  NonFiniteNominal,  ///< q̈_o not finite: braking command
  NumericalFailure,  ///< the law produced a non-finite value: braking command
};
const char* controlStatusName(ControlStatus status);
template <>
struct EnumNames<ControlStatus> {
  static constexpr std::array<NamedValue<ControlStatus>, 6> table{{{ControlStatus::Ok, "ok"}, {ControlStatus::NonFiniteState, "non_finite_state"}, {ControlStatus::NonFiniteScene, "non_finite_scene"}, {ControlStatus::SceneMismatch, "scene_mismatch"}, {ControlStatus::NonFiniteNominal, "non_finite_nominal"}, {ControlStatus::NumericalFailure, "numerical_failure"}}};
};

/// The law's parameters and the risk space it works in (built once, immutable).
class VirtualImpedance {
 public:
  /// InputError for bad parameters (non-positive gains, thresholds; more than kMaxDof dofs).
  VirtualImpedance(RiskSpace space, const VicParams& params = {});
  /// The same on a risk space shared with other laws (AvoidanceController).
  VirtualImpedance(std::shared_ptr<const RiskSpace> space, const VicParams& params = {});

  const RiskSpace& space() const noexcept { return *space_; }
  const std::shared_ptr<const RiskSpace>& sharedSpace() const noexcept { return space_; }
  const Model& model() const noexcept { return space_->model(); }
  const VicParams& params() const noexcept { return params_; }

 private:
  std::shared_ptr<const RiskSpace> space_;
  VicParams params_;
};

/// What the cycle did, for logging and plots (views into the workspace; valid until the next cycle).
struct Telemetry {
  ControlStatus status = ControlStatus::Ok;
  Region region = Region::Outside;
  int m = 0;                   ///< active pairs
  int k = 0;                   ///< singular values (min(m, n))
  int in_layer = 0;            ///< singular values with ψ < 1
  double b_f = 1.0;            ///< variable damping factor
  double b_r = 0.0;            ///< damping used this cycle (b_f b_r,desired)
  double sigma_min = 0.0;      ///< smallest singular value (0 when m = 0)
  double r_plus_norm = 0.0;    ///< ‖r_+‖
};

/// Everything one cycle writes; sized once for a controller.
struct VicWorkspace {
  explicit VicWorkspace(const VirtualImpedance& vic);

  RiskWorkspace risk;
  ThinSvd svd;
  Eigen::VectorXd sigma, psi;  ///< first `telemetry.k` entries valid
  Telemetry telemetry;
  Eigen::VectorXd y, uty, coeff, qdd_nominal;  // scratch
  bool evaluated = false;  ///< evaluate() ran for the current state
  std::vector<int> prev_active;  ///< last cycle's active pairs (the SVD's warm start)
  int prev_m = -1;
};

/// Step 1: kinematics and the risk space for (q, q̇) and the scene (the nominal controller can then use
/// ws.risk.kinematics instead of computing its own).
ControlStatus evaluate(const VirtualImpedance& vic, VicWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                       const Eigen::Ref<const Eigen::VectorXd>& qd, const SceneState& scene);

/// Step 2: the law, for the state of the last evaluate() and the nominal acceleration q̈_o.
ControlStatus command(const VirtualImpedance& vic, VicWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& qd,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd_nominal, Eigen::Ref<Eigen::VectorXd> qdd_out);

/// Both steps.
ControlStatus step(const VirtualImpedance& vic, VicWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qd, const SceneState& scene,
                   const Eigen::Ref<const Eigen::VectorXd>& qdd_nominal, Eigen::Ref<Eigen::VectorXd> qdd_out);

/// The safe command: q̈ = −B q̇, scaled down uniformly so that |q̈_j| <= the acceleration limits; zero when
/// q̇ is not finite.
void brakingCommand(const Model& model, double brake_gain, const Eigen::Ref<const Eigen::VectorXd>& qd,
                    Eigen::Ref<Eigen::VectorXd> qdd_out);

/// The stop at the limits (the ssm law's, docs/safety.md): q̈ = −q̇ / max(T_s, dt) with T_s = max_j |q̇_j| / q̈_max,j,
/// so every joint decelerates at a constant rate, the most loaded one at its limit, and all reach rest
/// together after T_s, the stopping time ISO/TS 15066's S_s assumes (ssmStopTime). Joints without a limit
/// follow the others' T_s; with no limit at all it is brakingCommand(model, 1/dt, ...). Zero when q̇ is not
/// finite. Allocation-free.
void limitBrakingCommand(const Model& model, double dt, const Eigen::Ref<const Eigen::VectorXd>& qd,
                         Eigen::Ref<Eigen::VectorXd> qdd_out);

/// Computed torque (Eq. 13, corrected): τ = M (q̈_d + G (q̇_d − q̇)) + F, with G a scalar gain [1/s].
void computedTorque(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::VectorXd>& F,
                    const Eigen::Ref<const Eigen::VectorXd>& qdd_d, const Eigen::Ref<const Eigen::VectorXd>& qd_d,
                    const Eigen::Ref<const Eigen::VectorXd>& qd, double G, Eigen::Ref<Eigen::VectorXd> tau_out);

}  // namespace riskspace
