// ModelBuilder: ordering, dofs, supports, locking, mimics, defaults, and the tree checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "riskspace/errors.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/model.hpp"
#include "riskspace/robots.hpp"

namespace riskspace {
namespace {

Link makeLink(const std::string& name, const std::string& parent, JointType type = JointType::Revolute,
              const std::string& joint = "") {
  Link l;
  l.name = name;
  l.parent_name = parent;
  if (!parent.empty()) {
    l.joint.name = joint.empty() ? parent + "_to_" + name : joint;
    l.joint.type = type;
    l.joint.axis = Eigen::Vector3d::UnitZ();
    l.joint.origin.translation() = Eigen::Vector3d(0, 0, 0.1);
  }
  return l;
}

std::string errorOf(const ModelBuilder& b) {
  try {
    b.build();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelBuilder, OrdersParentsFirstAndAssignsDofsInOrder) {
  ModelBuilder b("tree", "test");
  b.addLink(makeLink("c", "b"));
  b.addLink(makeLink("fixed_leaf", "b", JointType::Fixed));
  b.addLink(makeLink("b", "a"));
  b.addLink(makeLink("a", ""));
  b.addLink(makeLink("d", "c", JointType::Prismatic));
  const Model m = b.build();
  ASSERT_EQ(m.numLinks(), 5);
  for (int i = 1; i < m.numLinks(); ++i) EXPECT_LT(m.link(i).parent, i);
  EXPECT_EQ(m.link(0).name, "a");
  EXPECT_EQ(m.dof(), 3);  // b, c, d; fixed_leaf has none
  EXPECT_EQ(m.link(m.dofLink(0)).name, "b");
  EXPECT_EQ(m.link(m.dofLink(1)).name, "c");
  EXPECT_EQ(m.link(m.dofLink(2)).name, "d");
  const auto support = m.support(m.linkIndex("d"));
  ASSERT_EQ(support.size(), 3u);
  EXPECT_EQ(m.link(support[0]).name, "b");
  EXPECT_EQ(m.link(support[2]).name, "d");
  EXPECT_EQ(m.support(m.linkIndex("fixed_leaf")).size(), 1u);
  EXPECT_TRUE(m.isAncestor(m.linkIndex("b"), m.linkIndex("d")));
  EXPECT_FALSE(m.isAncestor(m.linkIndex("d"), m.linkIndex("b")));
  EXPECT_FALSE(m.isAncestor(m.linkIndex("fixed_leaf"), m.linkIndex("d")));
  // Flange default: down the single-child chain from the last moving joint.
  EXPECT_EQ(m.link(m.flange()).name, "d");
}

TEST(ModelBuilder, HomeDefaultsInsideTheLimits) {
  ModelBuilder b("r", "test");
  b.addLink(makeLink("base", ""));
  Link l = makeLink("l1", "base");
  l.joint.limits.has_position = true;
  l.joint.limits.lower = -3.0;
  l.joint.limits.upper = -0.1;
  b.addLink(l);
  const Model m = b.build();
  EXPECT_DOUBLE_EQ(m.home()[0], -1.55);  // 0 is outside [-3, -0.1]: middle of the range
}

TEST(ModelBuilder, LockedJointBecomesFixedAtItsValue) {
  ModelBuilder b("r", "test");
  b.addLink(makeLink("base", ""));
  b.addLink(makeLink("l1", "base"));
  Link l2 = makeLink("l2", "l1", JointType::Prismatic, "slide");
  l2.joint.axis = Eigen::Vector3d::UnitY();
  b.addLink(l2);
  Link l3 = makeLink("l3", "l1", JointType::Prismatic, "slide_mimic");
  l3.joint.axis = Eigen::Vector3d::UnitY();
  l3.joint.mimic = "slide";
  l3.joint.multiplier = -2.0;
  l3.joint.offset = 0.01;
  b.addLink(l3);
  b.lockJoint("slide", 0.03);
  const Model m = b.build();
  EXPECT_EQ(m.dof(), 1);
  const Link& s = m.link(m.linkIndex("l2"));
  EXPECT_EQ(s.joint.type, JointType::Fixed);
  EXPECT_NEAR(s.joint.origin.translation().y(), 0.03, 1e-15);
  EXPECT_NE(s.joint.note.find("locked prismatic at 0.03"), std::string::npos) << s.joint.note;
  const Link& mm = m.link(m.linkIndex("l3"));
  EXPECT_EQ(mm.joint.type, JointType::Fixed);
  EXPECT_NEAR(mm.joint.origin.translation().y(), -2.0 * 0.03 + 0.01, 1e-15);
}

TEST(ModelBuilder, MimicSharesTheMastersDof) {
  ModelBuilder b("r", "test");
  b.addLink(makeLink("base", ""));
  b.addLink(makeLink("l1", "base", JointType::Revolute, "master"));
  Link l2 = makeLink("l2", "base", JointType::Revolute, "follower");
  l2.joint.mimic = "master";
  l2.joint.multiplier = 0.5;
  l2.joint.offset = 0.2;
  b.addLink(l2);
  const Model m = b.build();
  ASSERT_EQ(m.dof(), 1);
  EXPECT_EQ(m.link(m.linkIndex("l2")).joint.dof, 0);
  KinematicsWorkspace ws(m);
  forwardKinematics(m, ws, Eigen::VectorXd::Constant(1, 0.6));
  const Eigen::AngleAxisd aa(ws.links[static_cast<size_t>(m.linkIndex("l2"))].pose.linear());
  EXPECT_NEAR(aa.angle(), 0.5 * 0.6 + 0.2, 1e-14);
}

TEST(ModelBuilderErrors, TreeProblems) {
  {
    ModelBuilder b("r", "robot.yaml");
    b.addLink(makeLink("base", ""));
    b.addLink(makeLink("l1", "nowhere"), 17);
    const std::string e = errorOf(b);
    EXPECT_NE(e.find("robot.yaml:17"), std::string::npos) << e;
    EXPECT_NE(e.find("missing parent"), std::string::npos) << e;
    EXPECT_NE(e.find("'nowhere'"), std::string::npos) << e;
  }
  {
    ModelBuilder b("r", "robot.yaml");
    b.addLink(makeLink("base", ""));
    b.addLink(makeLink("a", "base"));
    b.addLink(makeLink("b", "base"));
    b.addLink(makeLink("a", "b", JointType::Revolute, "again"));
    EXPECT_NE(errorOf(b).find("link has two parents"), std::string::npos) << errorOf(b);
  }
  {
    ModelBuilder b("r", "robot.yaml");
    b.addLink(makeLink("base", ""));
    b.addLink(makeLink("x", "y"));
    b.addLink(makeLink("y", "x"));
    EXPECT_NE(errorOf(b).find("cycle"), std::string::npos) << errorOf(b);
  }
  {
    ModelBuilder b("r", "robot.yaml");
    b.addLink(makeLink("base", ""));
    b.addLink(makeLink("other_root", ""));
    EXPECT_NE(errorOf(b).find("two root links"), std::string::npos) << errorOf(b);
  }
}

TEST(ModelBuilderErrors, BadValues) {
  auto with = [](auto mutate) {
    ModelBuilder b("r", "robot.yaml");
    b.addLink(makeLink("base", ""));
    Link l = makeLink("l1", "base");
    mutate(l);
    b.addLink(l, 5);
    return errorOf(b);
  };
  EXPECT_NE(with([](Link& l) { l.joint.origin.translation().x() = std::nan(""); }).find("origin is not finite"),
            std::string::npos);
  EXPECT_NE(with([](Link& l) { l.joint.axis.setZero(); }).find("axis must be a non-zero"), std::string::npos);
  EXPECT_NE(with([](Link& l) {
              l.joint.limits.has_position = true;
              l.joint.limits.lower = 1;
              l.joint.limits.upper = -1;
            }).find("lower limit above upper limit"),
            std::string::npos);
  EXPECT_NE(with([](Link& l) { l.bodies.push_back({"b", Sphere{Eigen::Vector3d::Zero(), -0.1}, ""}); })
                .find("radius must be positive"),
            std::string::npos);
  EXPECT_NE(with([](Link& l) { l.bodies.push_back({"b", Capsule{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0}, ""}); })
                .find("radius must be positive"),
            std::string::npos);
  EXPECT_NE(with([](Link& l) { l.inertial.mass = -1; }).find("mass must be non-negative"), std::string::npos);
  EXPECT_NE(with([](Link& l) { l.joint.mimic = "ghost"; }).find("'ghost'"), std::string::npos);
  const std::string e = with([](Link& l) { l.bodies.push_back({"b", Sphere{Eigen::Vector3d::Zero(), -0.1}, ""}); });
  EXPECT_NE(e.find("robot.yaml:5"), std::string::npos) << e;
  EXPECT_NE(e.find("(value: '-0.1')"), std::string::npos) << e;
}

TEST(ModelBuilderErrors, LockOutsideLimits) {
  ModelBuilder b("r", "robot.yaml");
  b.addLink(makeLink("base", ""));
  Link l = makeLink("l1", "base", JointType::Prismatic, "slide");
  l.joint.limits.has_position = true;
  l.joint.limits.lower = 0;
  l.joint.limits.upper = 0.04;
  b.addLink(l);
  b.lockJoint("slide", 0.05);
  EXPECT_NE(errorOf(b).find("outside the joint's limits"), std::string::npos) << errorOf(b);
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

// The built-in Panda carries Franka's published jerk limits from its sidecar; withLimit replaces one.
TEST(ModelLimits, ThePandaCarriesFrankasJerkLimits) {
  const Model m = loadBuiltinRobot("panda");
  ASSERT_EQ(m.dof(), 7);
  const double jerk[7] = {7500, 3750, 5000, 6250, 7500, 10000, 10000};
  for (int d = 0; d < 7; ++d) EXPECT_EQ(m.jerkLimits()[d], jerk[d]) << m.dofNames()[static_cast<size_t>(d)];
  EXPECT_EQ(m.accelerationLimits()[1], 7.5);
  const Model softer = m.withLimit(1, Model::Limit::Jerk, 1000.0);
  EXPECT_EQ(softer.jerkLimits()[1], 1000.0);
  EXPECT_EQ(softer.link(softer.dofLink(1)).joint.limits.jerk, 1000.0);
  EXPECT_EQ(softer.jerkLimits()[0], 7500.0);
  EXPECT_THROW(m.withLimit(1, Model::Limit::Jerk, 0.0), InputError);
  EXPECT_THROW(m.withLimit(9, Model::Limit::Acceleration, 1.0), InputError);
  // The UR5e publishes none.
  EXPECT_EQ(loadBuiltinRobot("ur5e").jerkLimits()[0], std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace riskspace
