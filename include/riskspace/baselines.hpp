// The two avoidance schemes the paper compares against (Section 4.2, Simulation 3), on the same risk space
// and the same Jacobians as the virtual impedance law. One type per law, as the virtual impedance law
// (controller.hpp): the law is built once from what it needs and is immutable; its workspace, sized once,
// holds the scratch; command() allocates nothing and throws nothing. The risk terms are the caller's
// evaluateRisk of the cycle (AvoidanceController does it all: avoidance.hpp).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "riskspace/linalg.hpp"
#include "riskspace/risk.hpp"

namespace riskspace {

/// Transpose Jacobian (Eq. 34):
///   q̈ = Jᵀ(−k_r r_+ − b_r ṙ_+) + (I − J⁺J) J_xᵀ(−K_x (x − x_r) − B_x (ẋ − ẋ_r))
struct TransposeJacobianParams {
  double k_r = 100.0, b_r = 20.0;
  double k_x = 10.0, b_x = 6.3246;
  double rank_tolerance = 1e-9;  ///< singular values below this (relative to the largest) span no row space
};

class TransposeJacobianLaw {
 public:
  /// InputError for gains that are negative or not finite, or a rank tolerance outside [0, 1).
  explicit TransposeJacobianLaw(std::shared_ptr<const RiskSpace> space, const TransposeJacobianParams& params = {});
  const RiskSpace& space() const noexcept { return *space_; }
  const TransposeJacobianParams& params() const noexcept { return params_; }

 private:
  std::shared_ptr<const RiskSpace> space_;
  TransposeJacobianParams params_;
};

struct TransposeJacobianWorkspace {
  explicit TransposeJacobianWorkspace(const TransposeJacobianLaw& law);
  ThinSvd svd;  ///< of the last cycle's J (its singular values classify the cycle's region)
  Eigen::VectorXd y, task;
  Eigen::VectorXd avoidance;  ///< the last command's risk term Jᵀ(−k_r r_+ − b_r ṙ_+) (zero without active pairs)
};

/// Eq. 34 for the risk terms in `risk`. `Jx` is the task's 3 x n position Jacobian; the errors are x − x_r
/// and ẋ − ẋ_r.
void command(const TransposeJacobianLaw& law, TransposeJacobianWorkspace& ws, const RiskWorkspace& risk,
             const Eigen::Ref<const Eigen::Matrix3Xd>& Jx, const Eigen::Vector3d& x_err, const Eigen::Vector3d& xd_err,
             Eigen::Ref<Eigen::VectorXd> qdd_out) noexcept;
/// Eq. 34 with a task given as a joint acceleration (a nominal task that is not Cartesian, e.g. the joint
/// impedance of the paper's Simulation 1): (I − J⁺J) q̈_task + Jᵀ(−k_r r_+ − b_r ṙ_+), the task term
/// projected as the Cartesian one is, so that every law runs the same nominal task (docs/math.md §7).
void commandJointTask(const TransposeJacobianLaw& law, TransposeJacobianWorkspace& ws, const RiskWorkspace& risk,
                      const Eigen::Ref<const Eigen::VectorXd>& qdd_task, Eigen::Ref<Eigen::VectorXd> qdd_out) noexcept;

/// Velocity level, Petrič & Žlajpah (Eq. 35, 36), a joint velocity command:
///   q̇ = λ J† v_0 + (I − λ J† J) J_x† (−K_x (x − x_r)),   λ = (d_m / d)ⁿ if d >= d_m, else 1
/// with d the closest robot-environment distance and J its 1 x n Jacobian; λ = 0 beyond that pair's buffer
/// d_C (the paper's activation distance).
struct VelocityLevelParams {
  double v0 = 1.0;     ///< nominal avoidance speed [m/s]
  double d_m = 0.15;   ///< [m]
  double n = 7.0;      ///< exponent
  double k_x = 10.0;
};

class VelocityLevelLaw {
 public:
  /// InputError for v0, k_x negative, d_m or n not positive, or any of them not finite.
  explicit VelocityLevelLaw(std::shared_ptr<const RiskSpace> space, const VelocityLevelParams& params = {});
  const RiskSpace& space() const noexcept { return *space_; }
  const VelocityLevelParams& params() const noexcept { return params_; }

 private:
  std::shared_ptr<const RiskSpace> space_;
  VelocityLevelParams params_;
};

struct VelocityLevelWorkspace {
  explicit VelocityLevelWorkspace(const VelocityLevelLaw& law);
  double lambda = 0.0;   ///< λ of the last cycle
  double closest = 0.0;  ///< the closest robot-environment distance it used [m] (+inf: none)
  Eigen::VectorXd task, jd;
  Eigen::Matrix3Xd jac;
};

/// Eq. 35-36 for the risk terms in `risk`. Uses the closest visible robot-environment pair of the cycle
/// (computed exactly even when the broad phase skipped it); without one it is the task term alone (λ = 0).
void command(const VelocityLevelLaw& law, VelocityLevelWorkspace& ws, const RiskWorkspace& risk,
             const Eigen::Ref<const Eigen::Matrix3Xd>& Jx, const Eigen::Vector3d& x_err,
             Eigen::Ref<Eigen::VectorXd> qd_out) noexcept;

}  // namespace riskspace
