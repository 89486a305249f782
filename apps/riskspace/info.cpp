// `riskspace info`: what a robot model contains, and where its links are for a configuration.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <type_traits>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/urdf.hpp"

namespace riskspace::cli {
namespace {

using nlohmann::json;

struct InfoOptions {
  std::string robot;
  std::string q;
  bool json = false;
  std::string srdf, mesh_fit, sidecar;
  bool fit_meshes = false;
};

MeshFit parseMeshFitFlag(const std::string& text) {
  MeshFit f;
  if (text == "capsule") return f;
  if (text == "convex") {
    f.kind = MeshFit::Kind::Convex;
    return f;
  }
  if (text.rfind("capsules:", 0) == 0) {
    char* end = nullptr;
    const std::string n = text.substr(9);
    const long k = std::strtol(n.c_str(), &end, 10);
    if (end != n.c_str() && *end == '\0' && k >= 1 && k <= 16) {
      f.kind = MeshFit::Kind::Capsules;
      f.count = static_cast<int>(k);
      return f;
    }
  }
  throw InputError("command line", 0, "--mesh-fit", text, "expected capsule, convex or capsules:K (K from 1 to 16)");
}

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json poseJson(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond qt(t.linear());
  json rot = json::array();
  for (int r = 0; r < 3; ++r) rot.push_back(json::array({t.linear()(r, 0), t.linear()(r, 1), t.linear()(r, 2)}));
  return json{{"position", vec(t.translation())},
              {"quaternion_wxyz", json::array({qt.w(), qt.x(), qt.y(), qt.z()})},
              {"rotation", rot}};
}

json shapeJson(const Shape& shape) {
  return std::visit(
      [](const auto& s) -> json {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Point>) {
          return json{{"shape", "point"}, {"position", vec(s.position)}};
        } else if constexpr (std::is_same_v<T, Convex>) {
          json v = json::array();
          for (const auto& p : s.vertices) v.push_back(vec(p));
          return json{{"shape", "convex"}, {"vertices", v}};
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return json{{"shape", "sphere"}, {"center", vec(s.center)}, {"radius", s.radius}};
        } else if constexpr (std::is_same_v<T, Capsule>) {
          return json{{"shape", "capsule"}, {"a", vec(s.a)}, {"b", vec(s.b)}, {"radius", s.radius},
                      {"length", (s.b - s.a).norm()}};
        } else if constexpr (std::is_same_v<T, Box>) {
          json j = poseJson(s.pose);
          j["shape"] = "box";
          j["half_extents"] = vec(s.half_extents);
          return j;
        }
      },
      shape);
}

std::string fmtNum(double v, int precision = 4) { return formatFixed(v, precision); }

std::string vecText(const Eigen::Vector3d& v, int precision = 4) { return formatVector(v, precision); }

std::string shapeText(const Shape& shape) {
  return std::visit(
      [](const auto& s) -> std::string {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Point>) {
          return "at " + vecText(s.position);
        } else if constexpr (std::is_same_v<T, Convex>) {
          return std::to_string(s.vertices.size()) + " vertices";
        } else if constexpr (std::is_same_v<T, Sphere>) {
          return "center " + vecText(s.center) + "  radius " + fmtNum(s.radius);
        } else if constexpr (std::is_same_v<T, Capsule>) {
          return "a " + vecText(s.a) + "  b " + vecText(s.b) + "  radius " + fmtNum(s.radius) + "  length " +
                 fmtNum((s.b - s.a).norm());
        } else if constexpr (std::is_same_v<T, Box>) {
          return "center " + vecText(s.pose.translation()) + "  size " + vecText(2.0 * s.half_extents);
        }
      },
      shape);
}

Eigen::VectorXd parseQ(const Model& model, const std::string& text) {
  if (text == "home") return model.home();
  if (text == "zero") return Eigen::VectorXd::Zero(model.dof());
  std::vector<double> values;
  std::stringstream ss(text);
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (tok.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError("command line", 0, "--q", tok, "not a finite number");
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != model.dof())
    throw InputError("command line", 0, "--q", text,
                     "expected " + std::to_string(model.dof()) + " comma-separated values (one per dof), 'home' or 'zero'");
  return Eigen::Map<const Eigen::VectorXd>(values.data(), model.dof());
}

json modelJson(const Model& model) {
  json j;
  j["schema"] = "riskspace.info/1";
  j["robot"] = model.name();
  j["source"] = model.source();
  j["dof"] = model.dof();
  j["dof_names"] = model.dofNames();
  j["flange"] = model.link(model.flange()).name;
  j["base"] = poseJson(model.base());
  j["home"] = std::vector<double>(model.home().data(), model.home().data() + model.dof());
  json joints = json::array(), links = json::array(), bodies = json::array();
  for (const Link& l : model.links()) {
    const std::string parent = l.parent >= 0 ? model.link(l.parent).name : "";
    links.push_back(json{{"name", l.name},
                         {"parent", l.parent >= 0 ? json(parent) : json(nullptr)},
                         {"mass", l.inertial.mass},
                         {"com", vec(l.inertial.com)}});
    if (l.parent >= 0) {
      const Joint& jt = l.joint;
      json jj{{"name", jt.name},
              {"type", jointTypeName(jt.type)},
              {"parent", parent},
              {"child", l.name},
              {"dof", jt.dof >= 0 ? json(jt.dof) : json(nullptr)}};
      if (jt.type != JointType::Fixed) {
        jj["continuous"] = !jt.limits.has_position;
        jj["lower"] = jt.limits.has_position ? number(jt.limits.lower) : json(nullptr);
        jj["upper"] = jt.limits.has_position ? number(jt.limits.upper) : json(nullptr);
        jj["velocity"] = number(jt.limits.velocity);
        jj["acceleration"] = number(jt.limits.acceleration);
        jj["jerk"] = number(jt.limits.jerk);
        jj["effort"] = number(jt.limits.effort);
        jj["mimic"] = jt.mimic.empty() ? json(nullptr)
                                       : json{{"joint", jt.mimic}, {"multiplier", jt.multiplier}, {"offset", jt.offset}};
      }
      if (!jt.note.empty()) jj["note"] = jt.note;
      joints.push_back(jj);
    }
    for (const CollisionBody& b : l.bodies) {
      json jb = shapeJson(b.shape);
      jb["link"] = l.name;
      jb["name"] = b.name;
      jb["from"] = b.from;
      bodies.push_back(jb);
    }
  }
  j["joints"] = joints;
  j["links"] = links;
  j["collision_bodies"] = bodies;
  json protection = json::array();
  for (int i = 0; i < model.numLinks(); ++i)
    protection.push_back(json{{"link", model.link(i).name}, {"protection", linkProtection(model, i)}});
  j["link_protection"] = protection;
  json disabled = json::array();
  for (const auto& d : model.disabledCollisions())
    disabled.push_back(json{{"link_a", d.link_a}, {"link_b", d.link_b}, {"reason", d.reason}});
  j["disabled_collisions"] = disabled;
  j["warnings"] = model.warnings();
  return j;
}

void printText(const Model& model, const Eigen::VectorXd* q, const KinematicsWorkspace* ws) {
  std::cout << "robot   " << model.name() << "\nsource  " << model.source() << "\ndof     " << model.dof()
            << "\nlinks   " << model.numLinks() << "\nflange  " << model.link(model.flange()).name << "\n\n";
  std::printf("joints\n  %-3s %-30s %-10s %10s %10s %9s %9s %8s  %s\n", "dof", "name", "type", "lower", "upper",
              "velocity", "accel", "effort", "note");
  for (const Link& l : model.links()) {
    if (l.parent < 0) continue;
    const Joint& j = l.joint;
    const std::string dof = j.dof >= 0 ? std::to_string(j.dof) : "-";
    std::string note = j.note;
    if (!j.mimic.empty()) note = "mimics " + j.mimic + " (x" + fmtNum(j.multiplier, 3) + " + " + fmtNum(j.offset, 3) + ")";
    if (j.type == JointType::Fixed) {
      std::printf("  %-3s %-30s %-10s %10s %10s %9s %9s %8s  %s\n", dof.c_str(), j.name.c_str(), "fixed", "", "", "",
                  "", "", note.c_str());
    } else {
      const bool pos = j.limits.has_position;
      std::printf("  %-3s %-30s %-10s %10s %10s %9s %9s %8s  %s\n", dof.c_str(), j.name.c_str(),
                  pos ? jointTypeName(j.type) : "continuous", pos ? fmtNum(j.limits.lower).c_str() : "-",
                  pos ? fmtNum(j.limits.upper).c_str() : "-", fmtNum(j.limits.velocity, 3).c_str(),
                  fmtNum(j.limits.acceleration, 3).c_str(), fmtNum(j.limits.effort, 1).c_str(), note.c_str());
    }
  }
  std::printf("\ncollision bodies (%d, link frame, metres)\n", model.numBodies());
  for (const Link& l : model.links())
    for (const CollisionBody& b : l.bodies)
      std::printf("  %-22s %-26s %-8s %s\n", l.name.c_str(), b.name.c_str(), shapeKindName(b.shape),
                  shapeText(b.shape).c_str());
  std::printf("\nprotection (what covers each link)\n");
  for (int i = 0; i < model.numLinks(); ++i)
    std::printf("  %-22s %s\n", model.link(i).name.c_str(), linkProtection(model, i).c_str());
  if (!model.disabledCollisions().empty()) {
    std::printf("\nself-collision pairs not checked\n");
    for (const auto& d : model.disabledCollisions())
      std::printf("  %-22s %-22s %s\n", d.link_a.c_str(), d.link_b.c_str(), d.reason.c_str());
  }
  if (!model.warnings().empty()) {
    std::printf("\nwarnings\n");
    for (const auto& w : model.warnings()) std::printf("  %s\n", w.c_str());
  }
  if (q && ws) {
    std::printf("\nlink poses in the world at q = [");
    for (int i = 0; i < q->size(); ++i) std::printf("%s%s", i ? ", " : "", fmtNum((*q)[i]).c_str());
    std::printf("]\n  %-22s %-30s %s\n", "link", "position [m]", "quaternion (w, x, y, z)");
    for (int i = 0; i < model.numLinks(); ++i) {
      const Eigen::Isometry3d& t = ws->links[static_cast<size_t>(i)].pose;
      const Eigen::Quaterniond qt(t.linear());
      std::printf("  %-22s %-30s (%s, %s, %s, %s)%s\n", model.link(i).name.c_str(), vecText(t.translation()).c_str(),
                  fmtNum(qt.w()).c_str(), fmtNum(qt.x()).c_str(), fmtNum(qt.y()).c_str(), fmtNum(qt.z()).c_str(),
                  i == model.flange() ? "  <- flange" : "");
    }
  }
}

void runInfo(const InfoOptions& opt) {
  UrdfOptions uo;
  uo.srdf_path = opt.srdf;
  uo.fit_meshes = opt.fit_meshes;
  uo.sidecar_path = opt.sidecar;
  if (!opt.mesh_fit.empty()) uo.mesh_fit = parseMeshFitFlag(opt.mesh_fit);
  const Model model = loadRobot(opt.robot, uo);
  std::unique_ptr<KinematicsWorkspace> ws;
  Eigen::VectorXd q;
  if (!opt.q.empty()) {
    q = parseQ(model, opt.q);
    ws = std::make_unique<KinematicsWorkspace>(model);
    forwardKinematics(model, *ws, q);
  }
  if (opt.json) {
    json j = modelJson(model);
    if (ws) {
      j["q"] = std::vector<double>(q.data(), q.data() + q.size());
      json poses = json::array();
      for (int i = 0; i < model.numLinks(); ++i) {
        json p = poseJson(ws->links[static_cast<size_t>(i)].pose);
        p["link"] = model.link(i).name;
        poses.push_back(p);
      }
      j["link_poses"] = poses;
      j["flange_pose"] = poseJson(ws->links[static_cast<size_t>(model.flange())].pose);
    }
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  } else {
    printText(model, ws ? &q : nullptr, ws.get());
  }
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto opt = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Print a robot's joints, limits and collision bodies (and link poses)");
  std::string names;
  for (const auto& n : builtinRobotNames()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("robot", opt->robot, "built-in robot (" + names + ") or path to a URDF or DH YAML file")->required();
  cmd->add_option("--q", opt->q, "joint positions v1,...,vn (or 'home', 'zero'): print the world pose of every link");
  cmd->add_flag("--json", opt->json, "machine-readable output (schema: docs/cli.md)");
  addPackagePathOption(cmd);
  cmd->add_option("--sidecar", opt->sidecar, "a URDF robot's sidecar file in place of its own");
  cmd->add_option("--srdf", opt->srdf, "an SRDF whose <disable_collisions> pairs are not checked for self-collision");
  cmd->add_flag("--fit-meshes", opt->fit_meshes,
                "fit bodies to the URDF's collision meshes also where the sidecar gives the link's bodies");
  cmd->add_option("--mesh-fit", opt->mesh_fit, "how bodies are fitted to a mesh: capsule (default), convex or capsules:K");
  cmd->callback([opt] { runInfo(*opt); });
}

void addPackagePathOption(CLI::App* cmd) {
  cmd->add_option_function<std::string>(
      "--package-path",
      [](const std::string& dirs) {
        const char* old = std::getenv("RISKSPACE_PACKAGE_PATH");
        const std::string value = old && *old ? dirs + ":" + old : dirs;
        ::setenv("RISKSPACE_PACKAGE_PATH", value.c_str(), 1);
      },
      "DIR[:DIR...]: where package://NAME/ mesh URIs are looked for (a folder holding NAME/, or NAME itself), "
      "ahead of RISKSPACE_PACKAGE_PATH");
}

}  // namespace riskspace::cli
