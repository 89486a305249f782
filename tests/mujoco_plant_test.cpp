// The MuJoCo plant against riskspace (two independent imports of the same URDF): link poses, the mass
// matrix and gravity forces built from the model's inertials, the consistency of one Euler step with the
// computed dynamics, gravity compensation, and contacts against riskspace's exact distances.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "random_model.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/geometry.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/mujoco_plant.hpp"
#include "riskspace/robots.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

const std::string& urdfOf(const std::string& robot) { return builtinRobotFile(robot + ".urdf"); }

Isometry3d randomPose(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Isometry3d t = Isometry3d::Identity();
  t.translation() = test::randomPoint(rng, scale);
  t.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  return t;
}

double maxAbs(const MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

// ---------------------------------------------------------------------------------------------------------
// Kinematics: MuJoCo's body poses equal riskspace's link poses.

class MujocoRobot : public ::testing::TestWithParam<const char*> {};

TEST_P(MujocoRobot, LinkPosesMatchRiskspaceKinematics) {
  const std::string robot = GetParam();
  std::mt19937_64 rng(test::seed());
  const int n = test::samples(200);
  Isometry3d moved = Isometry3d::Identity();
  moved.translation() = Vector3d(0.3, -0.2, 0.75);
  moved.linear() = (Eigen::AngleAxisd(0.7, Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.4, Vector3d(1, 1, 0).normalized()))
                       .toRotationMatrix();
  for (const Isometry3d& base : {Isometry3d::Identity(), moved}) {
    const Model model = loadBuiltinRobot(robot).withBase(base);
    MujocoPlant plant(model, urdfOf(robot), robot + ".urdf", Scene{}, 1e-3);
    KinematicsWorkspace ws(model);
    double err = 0;
    long comparisons = 0;
    for (int s = 0; s < n; ++s) {
      const VectorXd q = test::randomConfiguration(model, rng);
      plant.setState(q, VectorXd::Zero(model.dof()));
      forwardKinematics(model, ws, q);
      for (int l = 0; l < model.numLinks(); ++l) {
        const Isometry3d p = plant.linkPose(l);
        ASSERT_TRUE(p.matrix().allFinite()) << "link " << model.link(l).name << " has no MuJoCo body";
        err = std::max(err, maxAbs(p.matrix() - ws.links[static_cast<size_t>(l)].pose.matrix()));
        ++comparisons;
      }
      VectorXd q2(model.dof()), qd2(model.dof());
      plant.getState(q2, qd2);
      EXPECT_EQ(q2, q);
      EXPECT_TRUE(qd2.isZero(0.0));
    }
    std::printf("[ mujoco   ] %-5s base %s: %d configurations, %ld link comparisons: max |pose| %.3g\n",
                robot.c_str(), base.isApprox(Isometry3d::Identity()) ? "identity" : "moved   ", n, comparisons, err);
    EXPECT_GT(comparisons, 0);
    EXPECT_LT(err, 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Dynamics.

// M(q) and F(q, q̇) from riskspace's model (its inertials, Jacobians and bias accelerations), independently
// of MuJoCo. Per link, with the centre of mass c, the angular velocity ω and the inertia I (world axes):
//   M = sum m Jcᵀ Jc + Jωᵀ I Jω,   F = sum m Jcᵀ (J̇c q̇ + (0, 0, 9.81)) + Jωᵀ (I J̇ω q̇ + ω × I ω).
void rigidBodyReference(const Model& model, const VectorXd& q, const VectorXd& qd, MatrixXd& M, VectorXd& F) {
  KinematicsWorkspace ws(model);
  forwardKinematics(model, ws, q, qd);
  const int n = model.dof();
  M.setZero(n, n);
  F.setZero(n);
  Matrix6Xd J(6, n);
  Eigen::Matrix3Xd Jc(3, n);
  for (int l = 0; l < model.numLinks(); ++l) {
    const Inertial& in = model.link(l).inertial;
    if (in.mass <= 0) continue;
    const Isometry3d& pose = ws.links[static_cast<size_t>(l)].pose;
    const Vector3d c = pose * in.com;
    pointJacobian(model, ws, l, c, Jc);
    frameJacobian(model, ws, l, J);
    const Eigen::Matrix3d I = pose.linear() * in.inertia * pose.linear().transpose();
    const auto Jw = J.bottomRows(3);
    M += in.mass * Jc.transpose() * Jc + Jw.transpose() * I * Jw;
    const Vector3d w = frameVelocity(ws, l).tail<3>();
    const Vector3d dw = frameBiasAcceleration(ws, l).tail<3>();
    F += in.mass * Jc.transpose() * (pointBiasAcceleration(ws, l, c) + Vector3d(0, 0, 9.81)) +
         Jw.transpose() * (I * dw + w.cross(I * w));
  }
}

TEST_P(MujocoRobot, MassMatrixAndBiasForcesMatchTheModelsInertials) {
  const std::string robot = GetParam();
  const Model model = loadBuiltinRobot(robot);
  MujocoPlant plant(model, urdfOf(robot), robot + ".urdf", Scene{}, 1e-3);
  std::mt19937_64 rng(test::seed() + 1);
  const int n = test::samples(200), dof = model.dof();
  MatrixXd M(dof, dof), Mref;
  VectorXd F(dof), Fref;
  double err_m = 0, err_f = 0, asym = 0, min_eig = std::numeric_limits<double>::infinity();
  for (int s = 0; s < n; ++s) {
    const VectorXd q = test::randomConfiguration(model, rng);
    const VectorXd qd = s % 4 == 0 ? VectorXd(VectorXd::Zero(dof)) : test::randomVelocity(model, rng);
    plant.setState(q, qd);
    plant.dynamics(M, F);
    rigidBodyReference(model, q, qd, Mref, Fref);
    asym = std::max(asym, maxAbs(M - M.transpose()));
    min_eig = std::min(min_eig, Eigen::SelfAdjointEigenSolver<MatrixXd>(M).eigenvalues().minCoeff());
    err_m = std::max(err_m, maxAbs(M - Mref) / std::max(1.0, maxAbs(Mref)));
    err_f = std::max(err_f, (F - Fref).cwiseAbs().maxCoeff() / std::max(1.0, Fref.cwiseAbs().maxCoeff()));
  }
  std::printf("[ mujoco   ] %-5s %d states: M symmetric to %.3g, min eigenvalue %.3g; vs the model's inertials: "
              "max rel |M| %.3g, |F| %.3g\n",
              robot.c_str(), n, asym, min_eig, err_m, err_f);
  EXPECT_LT(asym, 1e-12);
  EXPECT_GT(min_eig, 0.0);
  EXPECT_TRUE(Eigen::LLT<MatrixXd>(M).info() == Eigen::Success);
  // MuJoCo 2.2 takes a URDF's full inertia apart with mju_eig3, which stops early: the Panda's link 1
  // inertia comes back 4.6e-7 off (the UR5e's inertias are diagonal, so exact).
  const double tol = robot == "panda" ? 1e-6 : 1e-9;
  EXPECT_LT(err_m, tol);
  EXPECT_LT(err_f, tol);
}

TEST_P(MujocoRobot, OneStepFollowsTheComputedDynamics) {
  const std::string robot = GetParam();
  const Model model = loadBuiltinRobot(robot);
  const double dt = 1e-4;
  MujocoPlant plant(model, urdfOf(robot), robot + ".urdf", Scene{}, dt);
  std::mt19937_64 rng(test::seed() + 2);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  const int n = test::samples(200), dof = model.dof();
  MatrixXd M(dof, dof);
  VectorXd F(dof), q1(dof), qd1(dof);
  double err_acc = 0, err_pos = 0, err_time = 0, err_coriolis = 0;
  for (int s = 0; s < n; ++s) {
    const VectorXd q = test::randomConfiguration(model, rng);
    const VectorXd qd = test::randomVelocity(model, rng);
    VectorXd qdd(dof);
    for (int i = 0; i < dof; ++i) qdd[i] = u(rng);
    plant.setState(q, qd);
    plant.dynamics(M, F);
    // The velocity terms of F are quadratic in q̇: F(q, 2 q̇) - G = 4 (F(q, q̇) - G), F(q, -q̇) = F(q, q̇).
    MatrixXd Mx(dof, dof);
    VectorXd G(dof), F2(dof), Fminus(dof);
    plant.setState(q, VectorXd::Zero(dof));
    plant.dynamics(Mx, G);
    plant.setState(q, 2 * qd);
    plant.dynamics(Mx, F2);
    plant.setState(q, -qd);
    plant.dynamics(Mx, Fminus);
    const double scale = std::max(1.0, F.cwiseAbs().maxCoeff());
    err_coriolis = std::max(err_coriolis, std::max((F2 - G - 4 * (F - G)).cwiseAbs().maxCoeff(),
                                                   (Fminus - F).cwiseAbs().maxCoeff()) / scale);
    plant.setState(q, qd);
    const double t0 = plant.time();
    plant.step(M * qdd + F);
    plant.getState(q1, qd1);
    const VectorXd acc = (qd1 - qd) / dt;
    err_acc = std::max(err_acc, (acc - qdd).cwiseAbs().maxCoeff() / qdd.cwiseAbs().maxCoeff());
    err_pos = std::max(err_pos, (q1 - (q + dt * qd1)).cwiseAbs().maxCoeff());  // semi-implicit Euler
    err_time = std::max(err_time, std::abs(plant.time() - t0 - dt));
  }
  std::printf("[ mujoco   ] %-5s %d steps of %g s with τ = M q̈ + F: max rel |q̈ - q̈ des| %.3g, |q - (q0 + dt q̇)| %.3g, "
              "time %.3g; F quadratic in q̇ to %.3g\n",
              robot.c_str(), n, dt, err_acc, err_pos, err_time, err_coriolis);
  EXPECT_LT(err_acc, 1e-6);
  EXPECT_LT(err_pos, 1e-12);
  EXPECT_LT(err_time, 1e-12);
  EXPECT_LT(err_coriolis, 1e-9);
}

TEST_P(MujocoRobot, GravityCompensationHoldsTheRobotStill) {
  const std::string robot = GetParam();
  const Model model = loadBuiltinRobot(robot);
  MujocoPlant plant(model, urdfOf(robot), robot + ".urdf", Scene{}, 1e-3);
  std::mt19937_64 rng(test::seed() + 3);
  const int dof = model.dof();
  MatrixXd M(dof, dof);
  VectorXd F(dof), q(dof), qd(dof);
  const VectorXd q0 = test::randomConfiguration(model, rng);
  plant.setState(q0, VectorXd::Zero(dof));
  double drift = 0;
  for (int k = 0; k < 1000; ++k) {
    plant.dynamics(M, F);
    plant.step(F);
    plant.getState(q, qd);
    drift = std::max(drift, (q - q0).cwiseAbs().maxCoeff());
  }
  // The same with the gravity torques of riskspace's model (independent of MuJoCo's).
  MatrixXd Mref;
  VectorXd G;
  rigidBodyReference(model, q0, VectorXd::Zero(dof), Mref, G);
  plant.setState(q0, VectorXd::Zero(dof));
  double drift_ref = 0;
  for (int k = 0; k < 1000; ++k) {
    plant.step(G);
    plant.getState(q, qd);
    drift_ref = std::max(drift_ref, (q - q0).cwiseAbs().maxCoeff());
  }
  // Without compensation the robot falls: the checks above are not vacuous.
  plant.setState(q0, VectorXd::Zero(dof));
  for (int k = 0; k < 100; ++k) plant.step(VectorXd::Zero(dof));
  plant.getState(q, qd);
  const double fall = (q - q0).cwiseAbs().maxCoeff();
  std::printf("[ mujoco   ] %-5s gravity compensation, 1000 steps of 1 ms: max drift %.3g with MuJoCo's F, %.3g with "
              "the model's G (uncompensated after 100 steps: %.3g)\n",
              robot.c_str(), drift, drift_ref, fall);
  EXPECT_LT(drift, 1e-6);
  EXPECT_LT(drift_ref, 1e-6);
  EXPECT_GT(fall, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Robots, MujocoRobot, ::testing::Values("ur5e", "panda"));

// ---------------------------------------------------------------------------------------------------------
// Contacts.

EnvironmentBody envBody(const std::string& name, Shape shape) {
  EnvironmentBody b;
  b.name = name;
  b.shape = std::move(shape);
  return b;
}

TEST(MujocoContacts, SphereOnTheForearm) {
  const Model model = loadBuiltinRobot("ur5e");
  Scene scene;
  scene.bodies.push_back(envBody("ball", Sphere{Vector3d::Zero(), 0.05}));
  MujocoPlant plant(model, urdfOf("ur5e"), "ur5e.urdf", scene, 1e-3);
  const VectorXd q = model.home();
  plant.setState(q, VectorXd::Zero(model.dof()));
  const int forearm = model.linkIndex("forearm_link");
  ASSERT_GE(forearm, 0);
  const Isometry3d pose = plant.linkPose(forearm);
  // The forearm tube is [(0, 0, 0.007), (-0.3922, 0, 0.007)], radius 0.045, in the forearm frame: a ball
  // 0.06 m from its axis (on the side away from the upper arm) overlaps it by 0.035 m.
  SceneState state(scene);
  state.setStill(0, Isometry3d(Eigen::Translation3d(pose * Vector3d(-0.196, 0, 0.007 - 0.06))));
  plant.setEnvironment(state);
  const int touching = plant.robotEnvironmentContacts();
  const double depth = plant.deepestContact();
  // Moved 0.2 m further away from the axis.
  state.setStill(0, Isometry3d(Eigen::Translation3d(pose * Vector3d(-0.196, 0, 0.007 - 0.26))));
  plant.setEnvironment(state);
  const int apart = plant.robotEnvironmentContacts();
  const double apart_depth = plant.deepestContact();
  // The same as free ends (a sphere sits at p0).
  state.setEndsStill(0, pose * Vector3d(-0.196, 0, 0.007 - 0.06), Vector3d(100, 100, 100));
  plant.setEnvironment(state);
  const double free_depth = plant.deepestContact();
  std::printf("[ mujoco   ] ur5e forearm: ball overlapping: %d contacts, deepest %.9g (expected -0.035); 0.2 m away: "
              "%d contacts\n",
              touching, depth, apart);
  EXPECT_GT(touching, 0);
  EXPECT_NEAR(depth, -0.035, 1e-9);
  EXPECT_NEAR(free_depth, -0.035, 1e-9);
  EXPECT_EQ(apart, 0);
  EXPECT_EQ(apart_depth, std::numeric_limits<double>::infinity());
}

TEST(MujocoContacts, SelfContactsAreNeverCounted) {
  const Model model = loadBuiltinRobot("ur5e");
  Scene scene;
  scene.bodies.push_back(envBody("far", Sphere{Vector3d::Zero(), 0.05}));
  scene.bodies[0].pose.translation() = Vector3d(10, 10, 10);
  MujocoPlant plant(model, urdfOf("ur5e"), "ur5e.urdf", scene, 1e-3);
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(test::seed() + 4);
  const int n = test::samples(200);
  int self_overlapping = 0, counted = 0;
  for (int s = 0; s < n; ++s) {
    const VectorXd q = test::randomConfiguration(model, rng);
    plant.setState(q, VectorXd::Zero(model.dof()));
    counted += plant.robotEnvironmentContacts();
    EXPECT_EQ(plant.deepestContact(), std::numeric_limits<double>::infinity());
    // Does the robot overlap itself here (bodies on links that are neither the same nor adjacent)?
    forwardKinematics(model, ws, q);
    bool overlap = false;
    for (int la = 0; la < model.numLinks() && !overlap; ++la)
      for (int lb = la + 1; lb < model.numLinks() && !overlap; ++lb) {
        if (model.link(lb).parent == la || model.link(la).parent == lb) continue;
        for (const CollisionBody& a : model.link(la).bodies)
          for (const CollisionBody& b : model.link(lb).bodies)
            if (distance(WorldShape::placed(a.shape, ws.links[static_cast<size_t>(la)].pose),
                         WorldShape::placed(b.shape, ws.links[static_cast<size_t>(lb)].pose))
                    .distance < 0)
              overlap = true;
      }
    self_overlapping += overlap;
  }
  std::printf("[ mujoco   ] ur5e %d configurations, %d of them self-overlapping: %d contacts counted\n", n,
              self_overlapping, counted);
  EXPECT_EQ(counted, 0);
  EXPECT_GT(self_overlapping, 0);  // the check saw self-overlaps
}

// Random environment bodies near random robot bodies: MuJoCo reports contacts exactly when riskspace's
// distance is negative, and its deepest contact is riskspace's signed distance.
TEST(MujocoContacts, AgreeWithRiskspaceDistances) {
  struct Kind {
    const char* name;
    Shape shape;
    bool free_ends;
    bool exact_when_deep;  // MuJoCo's depth is exact also when the cores overlap
  };
  const Capsule cap{Vector3d(0.02, 0, -0.1), Vector3d(0.02, 0.05, 0.1), 0.04};
  const std::vector<Kind> kinds = {
      // (Sphere and capsule cores overlap only where segments cross exactly: random placements never do.)
      {"sphere", Sphere{Vector3d(0.01, -0.02, 0.03), 0.05}, false, true},
      {"capsule", cap, false, true},
      {"capsule (free ends)", cap, true, true},
      // MuJoCo's box-capsule and box-sphere depth is not the penetration depth once the robot capsule's
      // segment enters the box (it is about its radius there): compared only while the cores are apart.
      {"box", Box{Isometry3d(Eigen::Translation3d(0.01, 0.02, 0)), Vector3d(0.05, 0.04, 0.03)}, false, false},
  };
  const Vector3d far(20, 20, 20);
  std::mt19937_64 rng(test::seed() + 5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (const char* robot : {"ur5e", "panda"}) {
    const Model model = loadBuiltinRobot(robot);
    Scene scene;
    for (size_t k = 0; k < kinds.size(); ++k) {
      scene.bodies.push_back(envBody("body" + std::to_string(k), kinds[k].shape));
      scene.bodies.back().pose.translation() = far + Vector3d(static_cast<double>(k), 0, 0);
    }
    MujocoPlant plant(model, urdfOf(robot), std::string(robot) + ".urdf", scene, 1e-3);
    SceneState state(scene);
    KinematicsWorkspace ws(model);
    std::vector<std::pair<int, int>> robot_bodies;  // (link, body)
    for (int l = 0; l < model.numLinks(); ++l)
      for (size_t b = 0; b < model.link(l).bodies.size(); ++b) robot_bodies.emplace_back(l, static_cast<int>(b));
    const int n = test::samples(200);
    for (size_t k = 0; k < kinds.size(); ++k) {
      double err = 0;
      int overlapping = 0, separated = 0, mismatched = 0, deep_cases = 0;
      for (int s = 0; s < n; ++s) {
        const VectorXd q = test::randomConfiguration(model, rng);
        plant.setState(q, VectorXd::Zero(model.dof()));
        forwardKinematics(model, ws, q);
        // Aim at a random point of a random robot body's bounding sphere.
        const auto [l, b] = robot_bodies[static_cast<size_t>(u01(rng) * robot_bodies.size()) % robot_bodies.size()];
        const Isometry3d& lp = ws.links[static_cast<size_t>(l)].pose;
        Vector3d c;
        const double r = boundingRadius(model.link(l).bodies[static_cast<size_t>(b)].shape, &c);
        Isometry3d pose = randomPose(rng, 1.0);
        pose.translation() = lp * c + test::randomPoint(rng, r + 0.05);
        for (size_t j = 0; j < kinds.size(); ++j) state.setStill(static_cast<int>(j), scene.bodies[j].pose);
        WorldShape env = WorldShape::placed(kinds[k].shape, pose);
        if (kinds[k].free_ends) {
          state.setEndsStill(static_cast<int>(k), env.a, env.b);
        } else {
          state.setStill(static_cast<int>(k), pose);
        }
        plant.setEnvironment(state);
        double dmin = std::numeric_limits<double>::infinity();
        bool deep = false;
        for (const auto& [rl, rb] : robot_bodies) {
          const DistanceResult r = distance(WorldShape::placed(model.link(rl).bodies[static_cast<size_t>(rb)].shape,
                                                               ws.links[static_cast<size_t>(rl)].pose),
                                            env);
          if (r.distance < dmin) dmin = r.distance, deep = r.cores_overlap;
        }
        const int contacts = plant.robotEnvironmentContacts();
        if (std::abs(dmin) < 1e-6) continue;  // touching: either answer is right
        if (dmin < 0) {
          ++overlapping;
          deep_cases += deep;
          if (contacts == 0) ++mismatched;
          else if (plant.deepestContact() >= 0) ++mismatched;
          else if (!deep || kinds[k].exact_when_deep) err = std::max(err, std::abs(plant.deepestContact() - dmin));
        } else {
          ++separated;
          if (contacts != 0 || plant.deepestContact() != std::numeric_limits<double>::infinity()) ++mismatched;
        }
      }
      std::printf("[ mujoco   ] %-5s %-19s %3d overlapping (%3d with overlapping cores), %3d separated: %d disagree "
                  "on contact, max |depth - riskspace distance| %.3g%s\n",
                  robot, kinds[k].name, overlapping, deep_cases, separated, mismatched, err,
                  kinds[k].exact_when_deep ? "" : " (cores apart)");
      EXPECT_GT(overlapping, n / 10);
      EXPECT_GT(separated, n / 10);
      EXPECT_EQ(mismatched, 0);
      EXPECT_LT(err, 1e-9);
    }
  }
}

// Points become tiny spheres and convex hulls their bounding boxes (exact for a box-shaped hull).
TEST(MujocoContacts, PointsAndConvexHulls) {
  const Model model = loadBuiltinRobot("ur5e");
  Convex cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(i & 1 ? 0.05 : -0.05, i & 2 ? 0.04 : -0.04, i & 4 ? 0.03 : -0.03);
  Scene scene;
  scene.bodies.push_back(envBody("marker", Point{Vector3d(0.01, 0, 0)}));
  scene.bodies.push_back(envBody("crate", cube));
  for (auto& b : scene.bodies) b.pose.translation() = Vector3d(10, 10, 10);
  MujocoPlant plant(model, urdfOf("ur5e"), "ur5e.urdf", scene, 1e-3);
  const VectorXd q = model.home();
  plant.setState(q, VectorXd::Zero(model.dof()));
  KinematicsWorkspace ws(model);
  forwardKinematics(model, ws, q);
  const int forearm = model.linkIndex("forearm_link");
  const Isometry3d& fp = ws.links[static_cast<size_t>(forearm)].pose;
  SceneState state(scene);
  // The marker 0.02 m from the forearm tube's axis: 0.025 m deep (less the point's 1e-6 m radius).
  state.setStill(0, Isometry3d(Eigen::Translation3d(fp * Vector3d(-0.196 - 0.01, 0, 0.007 - 0.02))));
  plant.setEnvironment(state);
  const double point_depth = plant.deepestContact();
  // The crate, turned, overlapping the tube by a little.
  state.setStill(0, Isometry3d(Eigen::Translation3d(10, 10, 10)));
  Isometry3d crate = fp * Isometry3d(Eigen::Translation3d(-0.2, 0.01, 0.007 - 0.045 - 0.02));
  crate.linear() = crate.linear() * Eigen::AngleAxisd(0.3, Vector3d::UnitZ()).toRotationMatrix();
  state.setStill(1, crate);
  plant.setEnvironment(state);
  double expected = std::numeric_limits<double>::infinity();
  for (int l = 0; l < model.numLinks(); ++l)
    for (const CollisionBody& b : model.link(l).bodies)
      expected = std::min(expected, distance(WorldShape::placed(b.shape, ws.links[static_cast<size_t>(l)].pose),
                                             WorldShape::placed(cube, crate))
                                        .distance);
  const double crate_depth = plant.deepestContact();
  std::printf("[ mujoco   ] ur5e marker in the forearm: deepest %.9g (expected -0.025); crate: %.9g (riskspace %.9g)\n",
              point_depth, crate_depth, expected);
  EXPECT_NEAR(point_depth, -0.025 - 1e-6, 1e-9);
  ASSERT_LT(expected, 0);
  EXPECT_NEAR(crate_depth, expected, 1e-9);
}

// ---------------------------------------------------------------------------------------------------------
// Set-up errors.

TEST(MujocoPlantErrors, RejectsBadInput) {
  const Model ur5e = loadBuiltinRobot("ur5e");
  EXPECT_THROW(MujocoPlant(ur5e, "<robot name='x'><link", "broken.urdf", Scene{}, 1e-3), InputError);
  EXPECT_THROW(MujocoPlant(ur5e, urdfOf("ur5e"), "ur5e.urdf", Scene{}, 0.0), InputError);
  // The Panda's joints are not in the UR5e's URDF.
  EXPECT_THROW(MujocoPlant(loadBuiltinRobot("panda"), urdfOf("ur5e"), "ur5e.urdf", Scene{}, 1e-3), InputError);
  try {
    MujocoPlant(ur5e, "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
                      "<child link='missing'/></joint></robot>",
                "bad.urdf", Scene{}, 1e-3);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "bad.urdf");
    std::printf("[ mujoco   ] rejected: %s\n", e.what());
  }
  EXPECT_TRUE(haveMujoco());
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

using Eigen::VectorXd;

// The built-in robots' acceleration limits against their torques, on MuJoCo's mass matrix M(q) and gravity
// g(q) over random configurations (at rest). The UR5e's limits are derived from its torques (its sidecar):
// every a with |a_k| <= A_k must be deliverable, |M(q) a + g(q)|_j <= tau_max,j, i.e.
// sum_k |M_jk| A_k + |g_j| <= tau_max,j. Franka publishes the Panda's: each joint alone must be deliverable,
// M_jj A_j + |g_j| <= tau_max,j (all joints at their limits at once are not, in the worst configurations).
TEST(BuiltinLimits, AccelerationLimitsAreWithinTheTorques) {
  const double kInf = std::numeric_limits<double>::infinity();
  for (const char* name : {"ur5e", "panda"}) {
    const LoadedRobot r = loadRobotWithUrdf(name);
    const Model& m = r.model;
    const int n = m.dof();
    MujocoPlant plant(m, r.urdf_text, r.urdf_source, Scene{}, 1e-3);
    std::mt19937_64 rng(test::seed());
    Eigen::MatrixXd M(n, n);
    VectorXd F(n);
    const VectorXd& A = m.accelerationLimits();
    const VectorXd& tau = m.effortLimits();
    ASSERT_TRUE(A.allFinite()) << name << ": every joint has an acceleration limit";
    ASSERT_TRUE(tau.allFinite()) << name << ": every joint has an effort limit";
    double coupled = kInf, single = kInf;
    for (int s = 0; s < test::samples(5000); ++s) {
      VectorXd q(n);
      for (int j = 0; j < n; ++j)
        q[j] = std::uniform_real_distribution<double>(std::max(m.lowerLimits()[j], -M_PI), std::min(m.upperLimits()[j], M_PI))(rng);
      plant.setState(q, VectorXd::Zero(n));
      plant.dynamics(M, F);
      for (int j = 0; j < n; ++j) {
        coupled = std::min(coupled, (tau[j] - std::abs(F[j])) / M.row(j).cwiseAbs().dot(A));
        single = std::min(single, (tau[j] - std::abs(F[j])) / (M(j, j) * A[j]));
      }
    }
    std::printf("[ limits   ] %s: torque margin %.3f for all joints at their acceleration limits at once, %.3f for each alone\n",
                name, coupled, single);
    if (std::string(name) == "ur5e") {
      EXPECT_GE(coupled, 1.0);
    }
    EXPECT_GE(single, 1.0) << name;
  }
}

TEST(MujocoWarnings, AnUnstableStepIsCountedNotPrinted) {
  // A torque no motor gives makes MuJoCo's acceleration blow up: it warns (bad QACC) and resets its state.
  // The warning is counted on the plant (and from there in summary.json), and nothing goes to stdout.
  const Model model = loadBuiltinRobot("ur5e");
  MujocoPlant plant(model, urdfOf("ur5e"), "ur5e.urdf", Scene{}, 1e-3);
  plant.setState(model.home(), Eigen::VectorXd::Zero(model.dof()));
  EXPECT_EQ(plant.warningCount(), 0);
  EXPECT_EQ(plant.warningText(), "");
  testing::internal::CaptureStdout();
  plant.step(Eigen::VectorXd::Constant(model.dof(), 1e300));
  plant.step(Eigen::VectorXd::Constant(model.dof(), 1e300));
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_GE(plant.warningCount(), 1);
  EXPECT_NE(plant.warningText().find("unstable simulation (bad QACC)"), std::string::npos) << plant.warningText();
  EXPECT_EQ(printed, "");
}

}  // namespace
}  // namespace riskspace
