#include "riskspace/dh.hpp"

#include <fstream>
#include <sstream>

#include "riskspace/errors.hpp"
#include "robot_yaml.hpp"
#include "yaml_util.hpp"

namespace riskspace {
namespace {

using detail::YamlField;

Eigen::Isometry3d rotX(double a) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return t;
}
Eigen::Isometry3d rotZ(double a) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}
Eigen::Isometry3d transX(double a) { return Eigen::Isometry3d(Eigen::Translation3d(a, 0, 0)); }
Eigen::Isometry3d transZ(double d) { return Eigen::Isometry3d(Eigen::Translation3d(0, 0, d)); }

struct DhRow {
  double a = 0, d = 0, alpha = 0, theta = 0;
};

DhRow readRow(const YamlField& f) {
  DhRow r;
  r.a = f.has("a") ? f["a"].asDouble() : 0.0;
  r.d = f.has("d") ? f["d"].asDouble() : 0.0;
  r.alpha = f.has("alpha") ? f["alpha"].asDouble() : 0.0;
  r.theta = f.has("theta") ? f["theta"].asDouble() : 0.0;
  return r;
}

}  // namespace

Model loadDhYamlString(const std::string& yaml, const std::string& source) {
  const YamlField root = YamlField::parse(yaml, source);
  root.requireMap();
  root.checkKeys({"name", "description", "convention", "base_link", "joints", "flange", "home", "base",
                  "collision", "locked_joints", "acceleration_limits", "jerk_limits", "disable_collisions"});
  const std::string name = root.has("name") ? root["name"].asString() : "robot";
  const YamlField conv = root["convention"];
  const std::string convention = conv.asString();
  if (convention != "standard" && convention != "modified")
    conv.failValue(convention, "unknown DH convention; expected 'standard' or 'modified' (Craig)");
  const bool standard = convention == "standard";

  ModelBuilder builder(name, source);
  Link base;
  base.name = root.has("base_link") ? root["base_link"].asString() : "base";
  builder.addLink(base, root.line());

  const YamlField joints = root["joints"];
  joints.requireSequence();
  if (joints.size() == 0) joints.fail("a DH table needs at least one joint");
  std::string parent = base.name;
  for (size_t i = 0; i < joints.size(); ++i) {
    const YamlField jf = joints.at(i);
    jf.requireMap();
    jf.checkKeys({"name", "link", "type", "a", "d", "alpha", "theta", "limits", "inertial"});
    const DhRow row = readRow(jf);
    Link link;
    link.name = jf.has("link") ? jf["link"].asString() : "link" + std::to_string(i + 1);
    link.parent_name = parent;
    Joint& j = link.joint;
    j.name = jf.has("name") ? jf["name"].asString() : "joint" + std::to_string(i + 1);
    const std::string type = jf.has("type") ? jf["type"].asString() : "revolute";
    if (type == "revolute") j.type = JointType::Revolute;
    else if (type == "prismatic") j.type = JointType::Prismatic;
    else jf["type"].failValue(type, "unknown joint type; expected revolute or prismatic");
    j.axis = Eigen::Vector3d::UnitZ();
    // The joint variable adds to theta (revolute) or d (prismatic); both commute with the z motion.
    if (standard) {
      j.origin = Eigen::Isometry3d::Identity();
      j.tip = rotZ(row.theta) * transZ(row.d) * transX(row.a) * rotX(row.alpha);
    } else {
      j.origin = rotX(row.alpha) * transX(row.a) * rotZ(row.theta) * transZ(row.d);
      j.tip = Eigen::Isometry3d::Identity();
    }
    if (jf.has("limits")) {
      const YamlField lf = jf["limits"];
      lf.checkKeys({"lower", "upper", "velocity", "effort", "acceleration"});
      if (lf.has("lower") != lf.has("upper")) lf.fail("give both lower and upper, or neither (continuous joint)");
      if (lf.has("lower")) {
        j.limits.has_position = true;
        j.limits.lower = lf["lower"].asDouble();
        j.limits.upper = lf["upper"].asDouble();
        if (j.limits.lower > j.limits.upper) lf["lower"].fail("lower limit above upper limit");
      }
      if (lf.has("velocity")) j.limits.velocity = lf["velocity"].asDouble();
      if (lf.has("effort")) j.limits.effort = lf["effort"].asDouble();
      if (lf.has("acceleration")) j.limits.acceleration = lf["acceleration"].asDouble();
    }
    if (jf.has("inertial")) {
      const YamlField in = jf["inertial"];
      in.checkKeys({"mass", "com", "inertia"});
      link.inertial.mass = in["mass"].asDouble();
      if (in.has("com")) link.inertial.com = in["com"].asVector3();
      if (in.has("inertia")) {
        const std::vector<double> v = in["inertia"].asDoubles();
        if (v.size() != 6) in["inertia"].fail("expected [ixx, ixy, ixz, iyy, iyz, izz]");
        link.inertial.inertia << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
      }
    }
    parent = link.name;
    builder.addLink(std::move(link), jf.line());
  }
  if (root.has("flange")) {
    const YamlField ff = root["flange"];
    ff.checkKeys({"name", "a", "d", "alpha", "theta"});
    const DhRow row = readRow(ff);
    Link flange;
    flange.name = ff.has("name") ? ff["name"].asString() : "flange";
    flange.parent_name = parent;
    flange.joint.name = parent + "-" + flange.name;
    flange.joint.type = JointType::Fixed;
    flange.joint.origin = standard ? rotZ(row.theta) * transZ(row.d) * transX(row.a) * rotX(row.alpha)
                                   : rotX(row.alpha) * transX(row.a) * rotZ(row.theta) * transZ(row.d);
    builder.addLink(std::move(flange), ff.line());
  }
  detail::applyRobotOptions(builder, root, false);
  return builder.build();
}

Model loadDhYaml(const std::string& path) {
  return loadDhYamlString(readInputFile(path, "dh", kMaxDescriptionBytes), path);
}

}  // namespace riskspace
