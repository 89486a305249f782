// Nominal controllers: the robot's own task, q̈_o(q, q̇), which the virtual impedance law keeps in the
// risk Jacobian's null space (docs/math.md §5). Allocation-free after construction.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "riskspace/kinematics.hpp"
#include "riskspace/linalg.hpp"
#include "riskspace/model.hpp"
#include "riskspace/enum_names.hpp"

namespace riskspace {

/// Joint-space impedance: q̈_o = q̈_r + K (q_r − q) + B (q̇_r − q̇), diagonal K, B.
struct JointImpedance {
  Eigen::VectorXd stiffness;  ///< [1/s²] per dof
  Eigen::VectorXd damping;    ///< [1/s] per dof

  /// Critically damped, natural frequency ω [rad/s] on every dof.
  static JointImpedance critical(int dof, double omega);

  void compute(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd,
               const Eigen::Ref<const Eigen::VectorXd>& q_ref, const Eigen::Ref<const Eigen::VectorXd>& qd_ref,
               const Eigen::Ref<const Eigen::VectorXd>& qdd_ref, Eigen::Ref<Eigen::VectorXd> qdd_out) const;
};

/// What the Cartesian impedance controller does with the tool's orientation.
enum class OrientationMode {
  Free,     ///< position only (3-dof task)
  Damping,  ///< angular velocity damped to zero, no stiffness (the paper's Experiment 1)
  Pose,     ///< full pose: orientation stiffness and damping towards the target orientation
};
const char* orientationModeName(OrientationMode mode);
template <>
struct EnumNames<OrientationMode> {
  static constexpr std::array<NamedValue<OrientationMode>, 3> table{{{OrientationMode::Free, "free"}, {OrientationMode::Damping, "damping"}, {OrientationMode::Pose, "pose"}}};
};

struct CartesianTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();
};

struct CartesianImpedanceParams {
  int link = -1;  ///< controlled link (-1: the model's flange)
  Eigen::Vector3d tool_offset = Eigen::Vector3d::Zero();  ///< tool point in the link frame
  double k_x = 10.0;     ///< position stiffness [1/s²] (the paper's Simulation 3)
  double b_x = 6.3246;   ///< position damping [1/s] (critically damped with k_x = 10)
  OrientationMode orientation = OrientationMode::Damping;
  double k_w = 10.0;     ///< orientation stiffness [1/s²] (Pose)
  double b_w = 6.3246;   ///< angular damping [1/s] (Damping, Pose)
  double null_damping = 2.0;  ///< posture damping [1/s] in the task's null space
  /// Damped pseudoinverse (Nakamura & Hanafusa; Chiaverini): damping λ² = λ_max² (1 − (σ_min/ε)²) when the
  /// task Jacobian's smallest singular value σ_min is below ε, else 0.
  double singular_region = 0.04;  ///< ε
  double max_damping = 0.04;      ///< λ_max
};

/// Cartesian impedance on the tool position (Eq. 32):
///   q̈_o = J⁺ (ẍ_r − K_x (x − x_r) − B_x (ẋ − ẋ_r) − J̇q̇) + (I − J⁺J)(−B_null q̇)
/// with the orientation rows per OrientationMode and J⁺ the damped pseudoinverse.
class CartesianImpedance {
 public:
  CartesianImpedance(const Model& model, const CartesianImpedanceParams& params = {});

  const CartesianImpedanceParams& params() const noexcept { return params_; }
  int link() const noexcept { return link_; }
  /// Switches the orientation mode (e.g. off while avoidance is active, as in the paper's Experiment 1).
  void setOrientationMode(OrientationMode mode) { params_.orientation = mode; }

  /// World position, velocity of the tool point (kinematics computed with velocities).
  Eigen::Vector3d toolPosition(const KinematicsWorkspace& kin) const;
  Eigen::Vector3d toolVelocity(const KinematicsWorkspace& kin) const;

  /// q̈_o for the state in `kin` (forwardKinematics with q̇ already done) and the target.
  void compute(const Model& model, const KinematicsWorkspace& kin, const Eigen::Ref<const Eigen::VectorXd>& qd,
               const CartesianTarget& target, Eigen::Ref<Eigen::VectorXd> qdd_out);

  /// Smallest singular value of the last task Jacobian (estimated by inverse iteration), and the damping
  /// used.
  double lastSigmaMin() const noexcept { return sigma_min_; }
  double lastDamping() const noexcept { return lambda_; }

 private:
  CartesianImpedanceParams params_;
  int link_;
  template <int T>
  void solveTask(const Eigen::Ref<const Eigen::VectorXd>& qd, Eigen::Ref<Eigen::VectorXd> qdd_out);

  Matrix6Xd J6_;
  Matrix6Xd J_;         // the task rows: 3 (position) or 6 (position and orientation)
  Eigen::VectorXd xdd_, tmp_, null_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1> eigvec_;  // last smallest-eigenvalue vector of J Jᵀ
  double sigma_min_ = 0, lambda_ = 0;
};

}  // namespace riskspace
