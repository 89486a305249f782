// A dynamic plant on MuJoCo (2.2.x), loaded from the robot's own URDF: an independent model of the robot's
// dynamics (mass matrix, bias forces) and an independent collision check (MuJoCo's contacts between the
// robot and the environment share no code with riskspace's geometry).
//
// Available when riskspace is built with MuJoCo (RISKSPACE_HAVE_MUJOCO); otherwise constructing one throws.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "riskspace/model.hpp"
#include "riskspace/scene.hpp"

namespace riskspace {

/// True when this build has MuJoCo.
bool haveMujoco();

class MujocoPlant {
 public:
  /// `urdf_text` is the URDF the model was loaded from (`urdf_source` names it in errors). MuJoCo parses it
  /// after its mesh geometry is removed and the model's locked joints are made fixed; the model's collision
  /// bodies become MuJoCo capsules/spheres/boxes on the same links, and every environment body of `scene`
  /// a mocap body. Contacts are generated between robot and environment only. `timestep` [s] is MuJoCo's.
  /// InputError when MuJoCo rejects the model, when a joint of the model has no MuJoCo counterpart, or when
  /// this build has no MuJoCo.
  MujocoPlant(const Model& model, const std::string& urdf_text, const std::string& urdf_source, const Scene& scene,
              double timestep);
  ~MujocoPlant();
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  /// Joint positions and velocities, in the model's dof order.
  void setState(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd);
  void getState(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) const;

  /// M(q) (n x n) and F(q, q̇) (Coriolis, centrifugal and gravity forces, MuJoCo's qfrc_bias) at the current
  /// state, in the model's dof order, so that M q̈ + F = τ.
  void dynamics(Eigen::Ref<Eigen::MatrixXd> M, Eigen::Ref<Eigen::VectorXd> F);

  /// Places the environment's mocap bodies (free-end capsules: midpoint and direction; MuJoCo keeps the
  /// capsule's initial length). A hidden body is moved a million metres away, beyond every contact.
  void setEnvironment(const SceneState& scene);

  /// One MuJoCo step of `timestep` with joint torques τ (model dof order).
  void step(const Eigen::Ref<const Eigen::VectorXd>& tau);

  /// Contacts between a robot geom and an environment geom after the last step (or setState).
  int robotEnvironmentContacts() const;
  /// The deepest such contact's distance (negative: penetration); +inf without contacts.
  double deepestContact() const;

  /// MuJoCo's world pose of a model link (for cross-checks against riskspace's kinematics).
  Eigen::Isometry3d linkPose(int link) const;

  double time() const;

  /// MuJoCo's warnings on this plant since it was built (mjData.warning: numbers of each kind added up),
  /// and the text of the kinds that occurred, e.g. "unstable simulation (bad QACC): 3". MuJoCo resets its
  /// state after a bad acceleration, so any warning means the run is not physical from there on. MuJoCo's
  /// own printing of warnings to stdout is off in riskspace; these are what it would have printed.
  long warningCount() const;
  std::string warningText() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace riskspace
