#include "riskspace/nominal.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

JointImpedance JointImpedance::critical(int dof, double omega) {
  JointImpedance j;
  j.stiffness = Eigen::VectorXd::Constant(dof, omega * omega);
  j.damping = Eigen::VectorXd::Constant(dof, 2.0 * omega);
  return j;
}

void JointImpedance::compute(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
                             const Eigen::Ref<const Eigen::VectorXd>& q_ref, const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
                             const Eigen::Ref<const Eigen::VectorXd>& qdd_ref, Eigen::Ref<Eigen::VectorXd> qdd_out) const {
  qdd_out = qdd_ref + stiffness.cwiseProduct(q_ref - q) + damping.cwiseProduct(qd_ref - qd);
}

const char* orientationModeName(OrientationMode mode) { return enumName(mode); }

CartesianImpedance::CartesianImpedance(const Model& model, const CartesianImpedanceParams& params)
    : params_(params),
      link_(params.link >= 0 ? params.link : model.flange()),
      J6_(6, model.dof()),
      J_(6, model.dof()),
      xdd_(6),
      tmp_(model.dof()),
      null_(model.dof()) {
  if (link_ < 0 || link_ >= model.numLinks())
    throw InputError("cartesian impedance", 0, "link", std::to_string(params.link), "no such link");
  if (!(params.singular_region > 0) || !(params.max_damping >= 0))
    throw InputError("cartesian impedance", 0, "singular_region", formatNumber(params.singular_region), "must be positive");
}

Eigen::Vector3d CartesianImpedance::toolPosition(const KinematicsWorkspace& kin) const {
  return kin.links[static_cast<size_t>(link_)].pose * params_.tool_offset;
}

Eigen::Vector3d CartesianImpedance::toolVelocity(const KinematicsWorkspace& kin) const {
  return pointVelocity(kin, link_, toolPosition(kin));
}

// Damped pseudoinverse J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹ on the T task rows (fixed size: 3 or 6). σ_min² is the
// smallest eigenvalue of J Jᵀ, found by inverse iteration (three steps, from last cycle's vector) on the
// factorization already needed; it only sets the damping, so an estimate this close is enough.
template <int T>
void CartesianImpedance::solveTask(const Eigen::Ref<const Eigen::VectorXd>& qd, Eigen::Ref<Eigen::VectorXd> qdd_out) {
  using Mat = Eigen::Matrix<double, T, T>;
  using Vec = Eigen::Matrix<double, T, 1>;
  const auto J = J_.topRows<T>();
  const Mat A = J * J.transpose();
  const double shift = lambda_ * lambda_ + 1e-12 * (1.0 + A.trace());
  Eigen::LLT<Mat> llt(A + shift * Mat::Identity());
  Vec v = eigvec_.size() == T && eigvec_.squaredNorm() > 0 ? Vec(eigvec_) : Vec(Vec::Ones().normalized());
  for (int it = 0; it < 3; ++it) {
    v = llt.solve(v);
    const double nn = v.norm();
    if (!(nn > 0) || !std::isfinite(nn)) {
      v = Vec::Ones().normalized();
      break;
    }
    v /= nn;
  }
  eigvec_ = v;
  sigma_min_ = std::sqrt(std::max(0.0, v.dot(A * v)));
  const double eps = params_.singular_region;
  double lambda2 = sigma_min_ < eps ? (1.0 - (sigma_min_ / eps) * (sigma_min_ / eps)) * params_.max_damping * params_.max_damping : 0.0;
  llt.compute(A + lambda2 * Mat::Identity());
  if (llt.info() != Eigen::Success) {  // the estimate missed a singular J: damp as at the singularity
    lambda2 = params_.max_damping * params_.max_damping + shift;
    llt.compute(A + lambda2 * Mat::Identity());
  }
  lambda_ = std::sqrt(lambda2);
  const Vec z = llt.solve(xdd_.head<T>());
  qdd_out.noalias() = J.transpose() * z;
  // Posture damping in the task's null space: (I − J⁺J)(−B q̇).
  null_ = -params_.null_damping * qd;
  const Vec zn = llt.solve(J * null_);
  tmp_.noalias() = J.transpose() * zn;
  qdd_out += null_ - tmp_;
}

void CartesianImpedance::compute(const Model& model, const KinematicsWorkspace& kin, const Eigen::Ref<const Eigen::VectorXd>& qd,
                                 const CartesianTarget& target, Eigen::Ref<Eigen::VectorXd> qdd_out) {
  const int t = params_.orientation == OrientationMode::Free ? 3 : 6;
  const LinkState& s = kin.links[static_cast<size_t>(link_)];
  const Eigen::Vector3d x = s.pose * params_.tool_offset;
  const Eigen::Vector3d xd = pointVelocity(kin, link_, x);
  // Task Jacobian: the tool point's linear rows, the link's angular rows.
  pointJacobian(model, kin, link_, x, J_.topRows<3>());
  const Eigen::Vector3d bias_lin = pointBiasAcceleration(kin, link_, x);
  xdd_.head<3>() = target.acceleration - params_.k_x * (x - target.position) - params_.b_x * (xd - target.velocity) - bias_lin;
  if (t == 6) {
    frameJacobian(model, kin, link_, J6_);
    J_.bottomRows<3>() = J6_.bottomRows<3>();
    const Eigen::Vector3d bias_ang = s.domega;
    if (params_.orientation == OrientationMode::Damping) {
      xdd_.tail<3>() = -params_.b_w * s.omega - bias_ang;
    } else {
      // Orientation error as a rotation vector in the world frame: R R_rᵀ = exp([e]x).
      const Eigen::AngleAxisd err(s.pose.linear() * target.orientation.toRotationMatrix().transpose());
      const Eigen::Vector3d e = err.angle() * err.axis();
      xdd_.tail<3>() = target.angular_acceleration - params_.k_w * e - params_.b_w * (s.omega - target.angular_velocity) - bias_ang;
    }
  }
  if (t == 6) solveTask<6>(qd, qdd_out);
  else solveTask<3>(qd, qdd_out);
}

}  // namespace riskspace
