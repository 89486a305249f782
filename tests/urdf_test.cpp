// URDF loading: the built-in robots, capsules from primitives and sidecars, and the bad-input errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "riskspace/errors.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/urdf.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(::testing::TempDir()) / "riskspace_urdf_test";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture text not found: " << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

// Loads `xml` from a file named `name`; returns the InputError (fails the test if none).
InputError loadError(const std::string& name, const std::string& xml) {
  const std::string path = writeTemp(name, xml);
  try {
    loadUrdf(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error for " << name;
  return InputError(path, 0, "", "", "no error");
}

int lineOf(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

const std::string& ur5eXml() { return builtinRobotFile("ur5e.urdf"); }
const std::string& pandaXml() { return builtinRobotFile("panda.urdf"); }

TEST(Urdf, Ur5eWithSidecar) {
  const Model m = loadBuiltinRobot("ur5e");
  EXPECT_EQ(m.name(), "ur5e_robot");
  ASSERT_EQ(m.dof(), 6);
  const std::vector<std::string> names{"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                       "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
  EXPECT_EQ(m.dofNames(), names);
  EXPECT_NEAR(m.upperLimits()[2], M_PI, 1e-12);
  EXPECT_NEAR(m.lowerLimits()[0], -2 * M_PI, 1e-12);
  EXPECT_NEAR(m.velocityLimits()[4], M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(m.effortLimits()[3], 28.0);
  EXPECT_EQ(m.link(m.flange()).name, "tool0");
  EXPECT_DOUBLE_EQ(m.link(m.linkIndex("shoulder_link")).inertial.mass, 3.7);
  // The meshes were replaced by the sidecar's capsules, with a warning per link.
  EXPECT_EQ(m.numBodies(), 8);
  for (const char* l : {"base_link_inertia", "shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link",
                        "wrist_2_link", "wrist_3_link"}) {
    const Link& link = m.link(m.linkIndex(l));
    ASSERT_FALSE(link.bodies.empty()) << l;
    for (const auto& b : link.bodies) EXPECT_TRUE(std::holds_alternative<Capsule>(b.shape)) << l;
  }
  int mesh_warnings = 0;
  for (const auto& w : m.warnings()) mesh_warnings += w.find("mesh collision geometry skipped") != std::string::npos;
  EXPECT_EQ(mesh_warnings, 7);
  // Home is the sidecar's.
  EXPECT_NEAR(m.home()[1], -M_PI / 2, 1e-15);
}

TEST(Urdf, Ur5eWithoutSidecarReadsItsMeshesOrSaysWhereItLooked) {
  // No package path: the first mesh's package:// does not resolve (the links would be unprotected).
  try {
    loadUrdfString(ur5eXml(), "ur5e.urdf", std::nullopt, "", UrdfOptions{{}, true, {}, false});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "ur5e.urdf");
    EXPECT_EQ(e.value(), "package://ur_description/meshes/ur5e/collision/base.stl");
    EXPECT_EQ(e.field(), "link 'base_link_inertia' <collision> <mesh> filename");
  }
  // With the package path: one fitted capsule per mesh.
  UrdfOptions o;
  o.package_path = {std::string(RISKSPACE_SOURCE_DIR) + "/data/robots/meshes"};
  const Model m = loadUrdfString(ur5eXml(), "ur5e.urdf", std::nullopt, "", o);
  EXPECT_EQ(m.numBodies(), 7);
  for (const Link& l : m.links())
    for (const auto& b : l.bodies) EXPECT_EQ(b.from.rfind("fitted capsule from mesh package://ur_description/", 0), 0u) << b.from;
}

TEST(Urdf, PandaCylindersWithEndSpheresBecomeCapsules) {
  const Model m = loadBuiltinRobot("panda");
  ASSERT_EQ(m.dof(), 7);
  EXPECT_EQ(m.link(m.flange()).name, "panda_link8");
  // 11 links carry collision geometry; link5 and link7 have two capsules each: 13 capsules, no spheres left.
  EXPECT_EQ(m.numBodies(), 13);
  for (const Link& l : m.links())
    for (const auto& b : l.bodies) {
      ASSERT_TRUE(std::holds_alternative<Capsule>(b.shape)) << b.name;
      EXPECT_EQ(b.from, "urdf cylinder + 2 end spheres");
    }
  // link1: cylinder length 0.283 at z = -0.1915, spheres at z = -0.05 and -0.333, radius 0.09.
  const auto& c = std::get<Capsule>(m.link(m.linkIndex("panda_link1")).bodies.at(0).shape);
  EXPECT_DOUBLE_EQ(c.radius, 0.09);
  EXPECT_NEAR(std::min(c.a.z(), c.b.z()), -0.333, 1e-12);
  EXPECT_NEAR(std::max(c.a.z(), c.b.z()), -0.05, 1e-12);
  // The fingers are locked open by the sidecar (the mimic finger follows).
  const Link& left = m.link(m.linkIndex("panda_leftfinger"));
  EXPECT_EQ(left.joint.type, JointType::Fixed);
  EXPECT_NEAR(left.joint.origin.translation().y(), 0.04, 1e-15);
  EXPECT_NEAR(m.link(m.linkIndex("panda_rightfinger")).joint.origin.translation().y(), -0.04, 1e-15);
  EXPECT_DOUBLE_EQ(m.accelerationLimits()[1], 7.5);
  // Inertials: panda_link8 has mass 0, accepted.
  EXPECT_DOUBLE_EQ(m.link(m.linkIndex("panda_link8")).inertial.mass, 0.0);
  EXPECT_NEAR(m.link(m.linkIndex("panda_link1")).inertial.mass, 4.970684, 1e-12);
}

TEST(Urdf, LoneCylinderAndBox) {
  const std::string xml = R"(<robot name="r">
  <link name="a">
    <collision><origin xyz="0 0 0.5"/><geometry><cylinder radius="0.1" length="0.4"/></geometry></collision>
    <collision><origin xyz="1 0 0" rpy="0 0 0.3"/><geometry><box size="0.2 0.4 0.6"/></geometry></collision>
  </link>
</robot>)";
  const Model m = loadUrdfString(xml, "lone.urdf");
  ASSERT_EQ(m.numBodies(), 2);
  const auto& bodies = m.link(0).bodies;
  const auto& box = std::get<Box>(bodies[0].shape);
  EXPECT_TRUE(box.half_extents.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_NEAR(box.pose.translation().x(), 1.0, 1e-15);
  const auto& cap = std::get<Capsule>(bodies[1].shape);
  EXPECT_NEAR((cap.b - cap.a).norm(), 0.4, 1e-15);  // covers the cylinder: same length, same radius
  EXPECT_DOUBLE_EQ(cap.radius, 0.1);
  ASSERT_EQ(m.warnings().size(), 1u);
  EXPECT_NE(m.warnings()[0].find("without end spheres"), std::string::npos);
}

TEST(Urdf, SidecarNextToTheFileIsFound) {
  const std::string urdf = writeTemp("myarm.urdf", ur5eXml());
  writeTemp("myarm.riskspace.yaml", builtinRobotFile("ur5e.riskspace.yaml"));
  const Model m = loadUrdf(urdf);
  EXPECT_EQ(m.numBodies(), 8);
  EXPECT_EQ(m.source(), urdf);
  UrdfOptions no_sidecar;
  no_sidecar.use_sidecar = false;
  no_sidecar.package_path = {std::string(RISKSPACE_SOURCE_DIR) + "/data/robots/meshes"};
  EXPECT_EQ(loadUrdf(urdf, no_sidecar).numBodies(), 7);  // fitted to the meshes instead
}

// ---- bad input: every error names the file, the line, the element and the value --------------

TEST(UrdfErrors, MalformedXml) {
  const std::string xml = ur5eXml().substr(0, ur5eXml().find("<joint name=\"elbow_joint\"") + 30);
  const InputError e = loadError("truncated.urdf", xml);
  EXPECT_NE(std::string(e.what()).find("malformed XML"), std::string::npos) << e.what();
  EXPECT_GT(e.line(), 0);
}

TEST(UrdfErrors, UnknownJointType) {
  const std::string xml = replaceOnce(ur5eXml(), R"(<joint name="elbow_joint" type="revolute">)",
                                      R"(<joint name="elbow_joint" type="hinge">)");
  const InputError e = loadError("hinge.urdf", xml);
  EXPECT_EQ(e.field(), "joint 'elbow_joint' type");
  EXPECT_EQ(e.value(), "hinge");
  EXPECT_EQ(e.line(), lineOf(xml, R"(<joint name="elbow_joint" type="hinge">)"));
  EXPECT_NE(e.problem().find("unknown joint type"), std::string::npos);
}

TEST(UrdfErrors, LinkWithTwoParents) {
  const std::string extra = R"(<joint name="second_parent" type="fixed">
    <parent link="base_link"/>
    <child link="forearm_link"/>
  </joint>
</robot>)";
  const std::string xml = replaceOnce(ur5eXml(), "</robot>", extra);
  const InputError e = loadError("two_parents.urdf", xml);
  EXPECT_EQ(e.value(), "forearm_link");
  EXPECT_NE(e.problem().find("two parents"), std::string::npos) << e.what();
  EXPECT_NE(e.problem().find("elbow_joint"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), lineOf(xml, R"(<child link="forearm_link"/>
  </joint>
</robot>)"));
}

TEST(UrdfErrors, MissingParent) {
  const std::string xml = replaceOnce(ur5eXml(), R"(<parent link="upper_arm_link"/>)", R"(<parent link="upperarm"/>)");
  const InputError e = loadError("missing_parent.urdf", xml);
  EXPECT_EQ(e.field(), "joint 'elbow_joint' <parent link>");
  EXPECT_EQ(e.value(), "upperarm");
  EXPECT_NE(e.problem().find("missing parent"), std::string::npos);
}

TEST(UrdfErrors, NonPositiveRadius) {
  for (const char* bad : {"0", "-0.09"}) {
    const std::string xml = replaceOnce(pandaXml(), R"(<sphere radius="0.09"/>)", std::string("<sphere radius=\"") + bad + "\"/>");
    const InputError e = loadError("radius.urdf", xml);
    EXPECT_EQ(e.field(), "link 'panda_link0' <collision> <sphere> radius");
    EXPECT_EQ(e.value(), bad);
    EXPECT_NE(e.problem().find("positive"), std::string::npos);
  }
}

TEST(UrdfErrors, NanInOrigin) {
  const std::string xml = replaceOnce(ur5eXml(), R"(<origin rpy="0 0 0" xyz="-0.425 0 0"/>)",
                                      R"(<origin rpy="0 0 0" xyz="nan 0 0"/>)");
  const InputError e = loadError("nan.urdf", xml);
  EXPECT_EQ(e.field(), "joint 'elbow_joint' <origin> xyz");
  EXPECT_EQ(e.value(), "nan 0 0");
  EXPECT_NE(e.problem().find("not a finite number"), std::string::npos);
  EXPECT_EQ(e.line(), lineOf(xml, "nan 0 0"));
}

TEST(UrdfErrors, OtherBoundaryCases) {
  // Floating joints are rejected, not silently treated as fixed.
  {
    const std::string xml = replaceOnce(ur5eXml(), R"(type="fixed">
    <parent link="base_link"/>)", R"(type="floating">
    <parent link="base_link"/>)");
    const InputError e = loadError("floating.urdf", xml);
    EXPECT_EQ(e.value(), "floating");
    EXPECT_NE(e.problem().find("not supported"), std::string::npos);
  }
  // A sidecar with a typo gets a suggestion.
  {
    const std::string urdf = writeTemp("typo.urdf", ur5eXml());
    writeTemp("typo.riskspace.yaml", "flange: tool0\ncolision: {}\n");
    try {
      loadUrdf(urdf);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 2);
      EXPECT_EQ(e.value(), "colision");
      EXPECT_NE(e.problem().find("did you mean 'collision'"), std::string::npos) << e.what();
    }
  }
  // A sidecar capsule with a negative radius.
  {
    const std::string urdf = writeTemp("negcap.urdf", ur5eXml());
    writeTemp("negcap.riskspace.yaml",
              "collision:\n  forearm_link:\n    - {type: capsule, a: [0,0,0], b: [1,0,0], radius: -1}\n");
    try {
      loadUrdf(urdf);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "collision.forearm_link[0].radius");
      EXPECT_EQ(e.value(), "-1");
      EXPECT_EQ(e.line(), 3);
    }
  }
  // A missing file.
  try {
    loadUrdf("/nonexistent/robot.urdf");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace riskspace
