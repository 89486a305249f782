#include "robot_yaml.hpp"

#include "riskspace/errors.hpp"

namespace riskspace::detail {

Eigen::Isometry3d parsePose(const YamlField& f) {
  f.checkKeys({"xyz", "rpy"});
  const Eigen::Vector3d xyz = f.has("xyz") ? f["xyz"].asVector3() : Eigen::Vector3d::Zero();
  const Eigen::Vector3d rpy = f.has("rpy") ? f["rpy"].asVector3() : Eigen::Vector3d::Zero();
  return poseFromXyzRpy(xyz, rpy);
}

namespace {

double positive(const YamlField& f) {
  const double v = f.asDouble();
  if (!(v > 0)) f.failValue(f.node().Scalar(), "must be positive");
  return v;
}

}  // namespace

std::vector<CollisionBody> parseBodies(const YamlField& list, const std::string& link_name, const std::string& from) {
  list.requireSequence();
  std::vector<CollisionBody> bodies;
  for (size_t i = 0; i < list.size(); ++i) {
    const YamlField b = list.at(i);
    b.requireMap();
    const std::string type = b["type"].asString();
    CollisionBody body;
    body.from = from;
    body.name = b.has("name") ? b["name"].asString() : link_name + "/" + std::to_string(i);
    if (type == "capsule") {
      b.checkKeys({"type", "name", "note", "a", "b", "radius"});
      Capsule c;
      c.a = b["a"].asVector3();
      c.b = b["b"].asVector3();
      c.radius = positive(b["radius"]);
      body.shape = c;
    } else if (type == "sphere") {
      b.checkKeys({"type", "name", "note", "center", "radius"});
      Sphere s;
      s.center = b["center"].asVector3();
      s.radius = positive(b["radius"]);
      body.shape = s;
    } else if (type == "box") {
      b.checkKeys({"type", "name", "note", "size", "xyz", "rpy"});
      Box bx;
      const Eigen::Vector3d size = b["size"].asVector3();
      if (!(size.array() > 0).all()) b["size"].fail("box edge lengths must be positive");
      bx.half_extents = 0.5 * size;
      const Eigen::Vector3d xyz = b.has("xyz") ? b["xyz"].asVector3() : Eigen::Vector3d::Zero();
      const Eigen::Vector3d rpy = b.has("rpy") ? b["rpy"].asVector3() : Eigen::Vector3d::Zero();
      bx.pose = poseFromXyzRpy(xyz, rpy);
      body.shape = bx;
    } else if (type == "convex") {
      b.checkKeys({"type", "name", "note", "vertices"});
      const YamlField vs = b["vertices"];
      vs.requireSequence();
      Convex cv;
      for (size_t k = 0; k < vs.size(); ++k) cv.vertices.push_back(vs.at(k).asVector3());
      if (cv.vertices.empty()) vs.fail("a convex body needs at least one vertex");
      body.shape = cv;
    } else {
      b["type"].failValue(type, "unknown collision body type; expected capsule, sphere, box or convex");
    }
    bodies.push_back(std::move(body));
  }
  return bodies;
}

std::set<std::string> applyRobotOptions(ModelBuilder& builder, const YamlField& root, bool flange_is_link_name) {
  std::set<std::string> replaced;
  if (flange_is_link_name && root.has("flange")) {
    const YamlField f = root["flange"];
    const std::string name = f.asString();
    if (!builder.hasLink(name)) f.failValue(name, "no link with this name");
    builder.setFlange(name);
  }
  if (root.has("locked_joints")) {
    const YamlField locks = root["locked_joints"];
    for (const auto& key : locks.keys()) {
      if (!builder.hasJoint(key)) locks[key].failValue(key, "no joint with this name");
      builder.lockJoint(key, locks[key].asDouble());
    }
  }
  if (root.has("acceleration_limits")) {
    const YamlField acc = root["acceleration_limits"];
    for (const auto& key : acc.keys()) {
      if (!builder.hasJoint(key)) acc[key].failValue(key, "no joint with this name");
      builder.setAccelerationLimit(key, positive(acc[key]));
    }
  }
  if (root.has("jerk_limits")) {
    const YamlField jerk = root["jerk_limits"];
    for (const auto& key : jerk.keys()) {
      if (!builder.hasJoint(key)) jerk[key].failValue(key, "no joint with this name");
      builder.setJerkLimit(key, positive(jerk[key]));
    }
  }
  if (root.has("home")) {
    const YamlField home = root["home"];
    if (home.isSequence()) {
      const std::vector<double> v = home.asDoubles();
      builder.setHome(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
    } else {
      std::vector<std::pair<std::string, double>> named;
      for (const auto& key : home.keys()) named.emplace_back(key, home[key].asDouble());
      builder.setHome(std::move(named));
    }
  }
  if (root.has("base")) builder.setBase(parsePose(root["base"]));
  if (root.has("disable_collisions")) {
    const YamlField dc = root["disable_collisions"];
    dc.requireSequence();
    for (size_t i = 0; i < dc.size(); ++i) {
      const YamlField e = dc.at(i);
      e.checkKeys({"links", "reason"});
      const YamlField links = e["links"];
      links.requireSequence();
      if (links.size() != 2) links.fail("expected two link names");
      for (size_t k = 0; k < 2; ++k)
        if (!builder.hasLink(links.at(k).asString())) links.at(k).failValue(links.at(k).asString(), "no link with this name");
      builder.disableCollision(links.at(0).asString(), links.at(1).asString(), e.has("reason") ? e["reason"].asString() : "");
    }
  }
  if (root.has("collision")) {
    const YamlField col = root["collision"];
    for (const auto& link : col.keys()) {
      if (!builder.hasLink(link)) col[link].failValue(link, "no link with this name");
      builder.setBodies(link, parseBodies(col[link], link, "sidecar " + root.source()));
      replaced.insert(link);
    }
  }
  return replaced;
}

namespace {

// capsule | convex | capsules K
MeshFit parseMeshFit(const YamlField& f) {
  const std::string text = f.asString();
  MeshFit fit;
  if (text == "capsule") return fit;
  if (text == "convex") {
    fit.kind = MeshFit::Kind::Convex;
    return fit;
  }
  if (text.rfind("capsules ", 0) == 0) {
    char* end = nullptr;
    const std::string n = text.substr(9);
    const long k = std::strtol(n.c_str(), &end, 10);
    if (end != n.c_str() && *end == '\0' && k >= 1 && k <= 16) {
      fit.kind = MeshFit::Kind::Capsules;
      fit.count = static_cast<int>(k);
      return fit;
    }
  }
  f.failValue(text, "expected capsule, convex or 'capsules K' (K from 1 to 16)");
}

}  // namespace

SidecarExtras applySidecar(ModelBuilder& builder, const std::string& text, const std::string& source) {
  const YamlField root = YamlField::parse(text, source);
  if (!root.node() || root.node().IsNull()) return {};
  root.requireMap();
  root.checkKeys({"description", "flange", "home", "locked_joints", "acceleration_limits", "jerk_limits", "collision", "base",
                  "disable_collisions", "package_path", "srdf", "unprotected", "mesh_fit", "fit_meshes"});
  SidecarExtras x;
  x.replaced = applyRobotOptions(builder, root, true);
  if (root.has("package_path")) {
    const YamlField pp = root["package_path"];
    if (pp.isScalar()) x.package_path.push_back(pp.asString());
    else
      for (size_t i = 0; i < pp.size(); ++i) x.package_path.push_back(pp.at(i).asString());
  }
  if (root.has("srdf")) x.srdf = root["srdf"].asString();
  if (root.has("unprotected")) {
    const YamlField un = root["unprotected"];
    un.requireSequence();
    for (size_t i = 0; i < un.size(); ++i) {
      const std::string name = un.at(i).asString();
      if (!builder.hasLink(name)) un.at(i).failValue(name, "no link with this name");
      x.unprotected.insert(name);
    }
  }
  if (root.has("mesh_fit")) {
    const YamlField mf = root["mesh_fit"];
    if (mf.isScalar()) {
      x.mesh_fit[""] = parseMeshFit(mf);
    } else {
      mf.requireMap();
      for (const auto& key : mf.keys()) {
        if (key != "default" && !builder.hasLink(key)) mf[key].failValue(key, "no link with this name (or 'default')");
        x.mesh_fit[key == "default" ? "" : key] = parseMeshFit(mf[key]);
      }
    }
  }
  if (root.has("fit_meshes")) x.fit_meshes = root["fit_meshes"].asBool();
  return x;
}

}  // namespace riskspace::detail
