#include "riskspace/baselines.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <string>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {
namespace {

void nonNegative(const std::string& src, double v, const char* name) {
  if (!(v >= 0) || !std::isfinite(v)) throw InputError(src, 0, name, formatNumber(v), "must be non-negative and finite");
}

void positive(const std::string& src, double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v)) throw InputError(src, 0, name, formatNumber(v), "must be positive and finite");
}

const RiskSpace& checked(const std::shared_ptr<const RiskSpace>& space, const char* what) {
  if (!space) throw InputError(what, 0, "space", "", "no risk space given");
  return *space;
}

}  // namespace

// ---- transpose Jacobian (Eq. 34) --------------------------------------------------------------------------

TransposeJacobianLaw::TransposeJacobianLaw(std::shared_ptr<const RiskSpace> space, const TransposeJacobianParams& params)
    : space_(std::move(space)), params_(params) {
  const std::string src = "transpose_jacobian parameters";
  checked(space_, src.c_str());
  nonNegative(src, params_.k_r, "k_r");
  nonNegative(src, params_.b_r, "b_r");
  nonNegative(src, params_.k_x, "k_x");
  nonNegative(src, params_.b_x, "b_x");
  if (!(params_.rank_tolerance >= 0 && params_.rank_tolerance < 1))
    throw InputError(src, 0, "rank_tolerance", formatNumber(params_.rank_tolerance), "must be in [0, 1)");
}

TransposeJacobianWorkspace::TransposeJacobianWorkspace(const TransposeJacobianLaw& law)
    : svd(static_cast<int>(law.space().pairs().size()), law.space().model().dof()),
      y(static_cast<Eigen::Index>(law.space().pairs().size())),
      task(law.space().model().dof()),
      avoidance(Eigen::VectorXd::Zero(law.space().model().dof())) {}

void command(const TransposeJacobianLaw& law, TransposeJacobianWorkspace& ws, const RiskWorkspace& risk,
             const Eigen::Ref<const Eigen::Matrix3Xd>& Jx, const Eigen::Vector3d& x_err, const Eigen::Vector3d& xd_err,
             Eigen::Ref<Eigen::VectorXd> qdd_out) noexcept {
  const TransposeJacobianParams& p = law.params();
  // Task term J_xᵀ(−K_x x̃ − B_x ẋ̃).
  const Eigen::Vector3d f = -p.k_x * x_err - p.b_x * xd_err;
  ws.task.noalias() = Jx.transpose() * f;
  commandJointTask(law, ws, risk, ws.task, qdd_out);
}

void commandJointTask(const TransposeJacobianLaw& law, TransposeJacobianWorkspace& ws, const RiskWorkspace& risk,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd_task, Eigen::Ref<Eigen::VectorXd> qdd_out) noexcept {
  const TransposeJacobianParams& p = law.params();
  const int m = risk.m;
  if (qdd_task.data() != ws.task.data()) ws.task = qdd_task;
  ws.svd.compute(risk.J, m);
  if (m == 0) {
    ws.avoidance.setZero();
    qdd_out = ws.task;
    return;
  }
  // (I − J⁺J) = I − V_r V_rᵀ over the singular values above the tolerance.
  const auto V = ws.svd.V();
  const auto s = ws.svd.singularValues();
  qdd_out = ws.task;
  for (int i = 0; i < ws.svd.rank(); ++i)
    if (s[i] > p.rank_tolerance * s[0]) qdd_out -= V.col(i) * V.col(i).dot(ws.task);
  // Risk term Jᵀ(−k_r r_+ − b_r ṙ_+).
  ws.y.head(m) = -p.k_r * risk.r_plus.head(m) - p.b_r * risk.rdot_plus.head(m);
  ws.avoidance.noalias() = risk.J.topRows(m).transpose() * ws.y.head(m);
  qdd_out += ws.avoidance;
}

// ---- velocity level (Eq. 35-36) ---------------------------------------------------------------------------

VelocityLevelLaw::VelocityLevelLaw(std::shared_ptr<const RiskSpace> space, const VelocityLevelParams& params)
    : space_(std::move(space)), params_(params) {
  const std::string src = "velocity_level parameters";
  checked(space_, src.c_str());
  nonNegative(src, params_.v0, "v0");
  positive(src, params_.d_m, "d_m");
  positive(src, params_.n, "n");
  nonNegative(src, params_.k_x, "k_x");
}

VelocityLevelWorkspace::VelocityLevelWorkspace(const VelocityLevelLaw& law)
    : task(law.space().model().dof()), jd(law.space().model().dof()), jac(3, law.space().model().dof()) {}

void command(const VelocityLevelLaw& law, VelocityLevelWorkspace& ws, const RiskWorkspace& risk,
             const Eigen::Ref<const Eigen::Matrix3Xd>& Jx, const Eigen::Vector3d& x_err,
             Eigen::Ref<Eigen::VectorXd> qd_out) noexcept {
  const RiskSpace& space = law.space();
  const VelocityLevelParams& p = law.params();
  const Model& model = space.model();
  // Task term J_x† (−K_x x̃), J_x† = J_xᵀ (J_x J_xᵀ)⁻¹.
  const Eigen::Matrix3d JJt = Jx.lazyProduct(Jx.transpose());  // coefficient-wise: no temporary on the heap
  const Eigen::Vector3d z = JJt.partialPivLu().solve(-p.k_x * x_err);
  ws.task.noalias() = Jx.transpose() * z;
  // The closest visible robot-environment pair, exactly.
  int best = -1;
  DistanceResult g;
  double dmin = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < space.pairs().size(); ++k) {
    const RiskPair& pr = space.pairs()[k];
    if (pr.kind != PairKind::Environment) continue;
    const PairState& ps = risk.pairs[k];
    if (ps.hidden) continue;
    if (ps.evaluated) {
      if (ps.distance < dmin) {
        dmin = ps.distance;
        best = static_cast<int>(k);
        g = ps.geometry;
      }
    } else if (ps.distance < dmin) {  // only known to be beyond the buffer: resolve it
      const DistanceResult exact = distance(risk.robot_shapes[static_cast<size_t>(pr.body_a)], risk.env_shapes[static_cast<size_t>(pr.body_b)]);
      if (exact.distance < dmin) {
        dmin = exact.distance;
        best = static_cast<int>(k);
        g = exact;
      }
    }
  }
  ws.closest = dmin;
  if (best < 0) {
    ws.lambda = 0;
    qd_out = ws.task;
    return;
  }
  // ∂d/∂q = nᵀ(j_B − j_A), j_B = 0 for the environment.
  const int la = space.robotBodies()[static_cast<size_t>(space.pairs()[static_cast<size_t>(best)].body_a)].link;
  pointJacobian(model, risk.kinematics, la, g.core_a, ws.jac);
  const Eigen::Vector3d minus_n = -g.normal;
  ws.jd.noalias() = ws.jac.transpose() * minus_n;  // (a negated product would be evaluated into a heap temporary)
  const double jj = ws.jd.squaredNorm();
  // Active inside the pair's buffer d_C only, as the paper has it (λ at d_C is its activation): beyond it the
  // task alone (λ then jumps from (d_m / d_C)ⁿ to 0, the paper's switch).
  const double d_c = space.pairs()[static_cast<size_t>(best)].buffer;
  ws.lambda = dmin > d_c ? 0.0 : (dmin >= p.d_m ? std::pow(p.d_m / dmin, p.n) : 1.0);
  if (jj <= 0) {
    qd_out = ws.task;
    return;
  }
  // q̇ = λ J† v_0 + (I − λ J† J) task, J† = Jᵀ / (J Jᵀ).
  qd_out = ws.task - ws.lambda * ws.jd * (ws.jd.dot(ws.task) / jj);
  qd_out += (ws.lambda * p.v0 / jj) * ws.jd;
}

}  // namespace riskspace
