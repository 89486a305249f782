#include "riskspace/urdf.hpp"

#include <cctype>
#include <console_bridge/console.h>
#include <tinyxml.h>

#include <cstring>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "riskspace/errors.hpp"
#include "robot_yaml.hpp"
#include "yaml_util.hpp"

namespace riskspace {
namespace {

// ---- pre-validation on the XML, for messages with line numbers -------------------------------

class XmlChecker {
 public:
  explicit XmlChecker(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const TiXmlNode* e, const std::string& field, const std::string& value,
                         const std::string& problem) const {
    throw InputError(source_, e ? e->Row() : 0, field, value, problem);
  }

  // Reads `count` whitespace-separated numbers from an attribute; `def` when absent (nullptr: required).
  std::vector<double> numbers(const TiXmlElement* e, const char* attr, size_t count, const std::string& field,
                              const std::vector<double>* def) const {
    const char* text = e->Attribute(attr);
    const std::string f = field + " " + attr;
    if (!text) {
      if (def) return *def;
      fail(e, f, "", "required attribute is missing");
    }
    std::istringstream in{std::string(text)};
    std::vector<double> out;
    std::string tok;
    while (in >> tok) {
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0') fail(e, f, text, "'" + tok + "' is not a number");
      if (!std::isfinite(v)) fail(e, f, text, "not a finite number");
      out.push_back(v);
    }
    if (out.size() != count) fail(e, f, text, "expected " + std::to_string(count) + " numbers");
    return out;
  }

  void origin(const TiXmlElement* parent, const std::string& field) const {
    static const std::vector<double> zero3{0, 0, 0};
    for (const TiXmlElement* o = parent->FirstChildElement("origin"); o; o = o->NextSiblingElement("origin")) {
      numbers(o, "xyz", 3, field + " <origin>", &zero3);
      numbers(o, "rpy", 3, field + " <origin>", &zero3);
    }
  }

  double positive(const TiXmlElement* e, const char* attr, const std::string& field) const {
    const double v = numbers(e, attr, 1, field, nullptr)[0];
    if (!(v > 0)) fail(e, field + " " + attr, e->Attribute(attr), std::string(attr) + " must be positive");
    return v;
  }

  void geometry(const TiXmlElement* g, const std::string& field) const {
    const TiXmlElement* shape = g->FirstChildElement();
    if (!shape) fail(g, field + " <geometry>", "", "empty geometry");
    const std::string kind = shape->Value();
    const std::string f = field + " <" + kind + ">";
    if (kind == "sphere") {
      positive(shape, "radius", f);
    } else if (kind == "cylinder" || kind == "capsule") {
      positive(shape, "radius", f);
      // A cylinder of length 0 (a disc, as some URDFs draw a mounting plate) is covered by a sphere.
      const double len = numbers(shape, "length", 1, f, nullptr)[0];
      if (!(len > 0) && !(kind == "cylinder" && len == 0))
        fail(shape, f + " length", shape->Attribute("length"), "length must be positive");
    } else if (kind == "box") {
      const auto size = numbers(shape, "size", 3, f, nullptr);
      for (double s : size)
        if (!(s > 0)) fail(shape, f + " size", shape->Attribute("size"), "box sizes must be positive");
    } else if (kind == "mesh") {
      if (!shape->Attribute("filename") || !*shape->Attribute("filename"))
        fail(shape, f + " filename", "", "a mesh needs a filename");
      static const std::vector<double> one3{1, 1, 1};
      const auto scale = numbers(shape, "scale", 3, f, &one3);
      for (double v : scale)
        if (v == 0) fail(shape, f + " scale", shape->Attribute("scale"), "a mesh scale must not be 0");
    } else {
      fail(shape, field + " <geometry>", kind, "unknown geometry (expected sphere, box, cylinder or mesh)");
    }
  }

  void check(const TiXmlElement* robot) {
    // Links.
    for (const TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
      const char* name = l->Attribute("name");
      if (!name || !*name) fail(l, "<link>", "", "link without a name");
      const std::string field = "link '" + std::string(name) + "'";
      if (!link_line_.emplace(name, l->Row()).second)
        fail(l, field, name, "link name is used twice (first at line " + std::to_string(link_line_[name]) + ")");
      if (const TiXmlElement* in = l->FirstChildElement("inertial")) {
        origin(in, field + " <inertial>");
        if (const TiXmlElement* mass = in->FirstChildElement("mass")) {
          const double m = numbers(mass, "value", 1, field + " <inertial> <mass>", nullptr)[0];
          if (m < 0) fail(mass, field + " <inertial> <mass> value", mass->Attribute("value"), "mass must be non-negative");
        }
        if (const TiXmlElement* inertia = in->FirstChildElement("inertia")) {
          for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
            static const std::vector<double> zero{0};
            numbers(inertia, a, 1, field + " <inertial> <inertia>", &zero);
          }
        }
      }
      for (const TiXmlElement* c = l->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
        origin(c, field + " <collision>");
        const TiXmlElement* g = c->FirstChildElement("geometry");
        if (!g) fail(c, field + " <collision>", "", "collision without <geometry>");
        geometry(g, field + " <collision>");
      }
    }
    // Joints.
    static const std::set<std::string> supported{"revolute", "continuous", "prismatic", "fixed"};
    std::map<std::string, std::pair<std::string, int>> child_of;  // child link -> (joint, line)
    std::vector<std::pair<const TiXmlElement*, std::string>> mimics;
    for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char* name = j->Attribute("name");
      if (!name || !*name) fail(j, "<joint>", "", "joint without a name");
      const std::string field = "joint '" + std::string(name) + "'";
      if (!joint_line_.emplace(name, j->Row()).second)
        fail(j, field, name, "joint name is used twice (first at line " + std::to_string(joint_line_[name]) + ")");
      const char* type = j->Attribute("type");
      if (!type) fail(j, field + " type", "", "joint without a type");
      if (!supported.count(type)) {
        if (std::string(type) == "floating" || std::string(type) == "planar")
          fail(j, field + " type", type, "joint type not supported (expected revolute, continuous, prismatic or fixed)");
        fail(j, field + " type", type, "unknown joint type (expected revolute, continuous, prismatic or fixed)");
      }
      const TiXmlElement* parent = j->FirstChildElement("parent");
      const TiXmlElement* child = j->FirstChildElement("child");
      if (!parent || !parent->Attribute("link")) fail(j, field + " <parent link>", "", "joint without a parent link");
      if (!child || !child->Attribute("link")) fail(j, field + " <child link>", "", "joint without a child link");
      const std::string p = parent->Attribute("link"), c = child->Attribute("link");
      if (!link_line_.count(p)) fail(parent, field + " <parent link>", p, "no link with this name (missing parent)");
      if (!link_line_.count(c)) fail(child, field + " <child link>", c, "no link with this name (missing child)");
      if (p == c) fail(child, field + " <child link>", c, "a link cannot be its own parent");
      auto [it, inserted] = child_of.emplace(c, std::make_pair(std::string(name), j->Row()));
      if (!inserted)
        fail(child, field + " <child link>", c,
             "link '" + c + "' has two parents: joint '" + it->second.first + "' (line " +
                 std::to_string(it->second.second) + ") and joint '" + name + "'");
      origin(j, field);
      // A fixed joint's axis is not used (URDFs in the wild write 0 0 0 there).
      if (const TiXmlElement* axis = std::string(type) == "fixed" ? nullptr : j->FirstChildElement("axis")) {
        const auto a = numbers(axis, "xyz", 3, field + " <axis>", nullptr);
        if (std::hypot(a[0], a[1], a[2]) < 1e-12) fail(axis, field + " <axis> xyz", axis->Attribute("xyz"), "axis is zero");
      }
      const std::string t = type;
      const TiXmlElement* limit = j->FirstChildElement("limit");
      if ((t == "revolute" || t == "prismatic") && !limit)
        fail(j, field + " <limit>", "", "revolute and prismatic joints need a <limit> element");
      if (limit) {
        static const std::vector<double> zero{0};
        const double lo = numbers(limit, "lower", 1, field + " <limit>", &zero)[0];
        const double hi = numbers(limit, "upper", 1, field + " <limit>", &zero)[0];
        if (t != "continuous" && lo > hi)
          fail(limit, field + " <limit>", std::string(limit->Attribute("lower")) + " > " + limit->Attribute("upper"),
               "lower limit above upper limit");
        const double v = numbers(limit, "velocity", 1, field + " <limit>", &zero)[0];
        if (v < 0) fail(limit, field + " <limit> velocity", limit->Attribute("velocity"), "velocity limit must be non-negative");
        const double e = numbers(limit, "effort", 1, field + " <limit>", &zero)[0];
        if (e < 0) fail(limit, field + " <limit> effort", limit->Attribute("effort"), "effort limit must be non-negative");
      }
      if (const TiXmlElement* mimic = j->FirstChildElement("mimic")) {
        static const std::vector<double> one{1}, zero{0};
        numbers(mimic, "multiplier", 1, field + " <mimic>", &one);
        numbers(mimic, "offset", 1, field + " <mimic>", &zero);
        if (!mimic->Attribute("joint")) fail(mimic, field + " <mimic joint>", "", "mimic without a joint");
        mimics.emplace_back(mimic, mimic->Attribute("joint"));
      }
    }
    for (const auto& [e, master] : mimics)
      if (!joint_line_.count(master)) fail(e, "<mimic joint>", master, "no joint with this name");
    int roots = 0;
    std::string first_root;
    for (const auto& [name, line] : link_line_) {
      if (child_of.count(name)) continue;
      if (++roots == 1) first_root = name;
      else
        throw InputError(source_, line, "link '" + name + "'", name,
                         "two root links (links no joint has as child): '" + first_root + "' and '" + name + "'");
    }
    if (link_line_.empty()) fail(robot, "<robot>", "", "no <link> elements");
    if (roots == 0) fail(robot, "<robot>", "", "no root link: the joints form a cycle");
  }

  int linkLine(const std::string& n) const { auto it = link_line_.find(n); return it == link_line_.end() ? 0 : it->second; }
  int jointLine(const std::string& n) const { auto it = joint_line_.find(n); return it == joint_line_.end() ? 0 : it->second; }

 private:
  const std::string& source_;
  std::map<std::string, int> link_line_;
  std::map<std::string, int> joint_line_;
};

// ---- urdfdom -----------------------------------------------------------------------------------

// XML parsers recurse per nesting level: a deeply nested file (10⁵ levels) overflows the stack inside
// them. So the nesting is measured first, by a linear scan that recurses nowhere, and a file nested deeper
// than kMaxXmlDepth is refused (a URDF nests 5 deep, an SRDF 3). Comments, CDATA, processing instructions
// and declarations are skipped; quoted attribute values may hold '>'.
constexpr int kMaxXmlDepth = 100;

// More <link> elements than a model may have: refused before urdfdom builds them all.
void checkLinkCount(const std::string& xml, const std::string& source) {
  std::size_t count = 0;
  int line = 1;
  for (std::size_t i = 0; i < xml.size(); ++i) {
    if (xml[i] == '\n') ++line;
    if (xml[i] == '<' && xml.compare(i + 1, 4, "link") == 0 && i + 5 < xml.size() &&
        (std::isspace(static_cast<unsigned char>(xml[i + 5])) || xml[i + 5] == '>' || xml[i + 5] == '/') && ++count > kMaxLinks)
      throw InputError(source, line, "link", "", "more than the " + std::to_string(kMaxLinks) + " links a model may have (docs/reliability.md)");
  }
}

void checkXmlNesting(const std::string& xml, const std::string& source) {
  int depth = 0, line = 1;
  const size_t n = xml.size();
  auto skipTo = [&](size_t from, const char* end) {
    const size_t at = xml.find(end, from);
    const size_t stop = at == std::string::npos ? n : at + std::strlen(end);
    for (size_t k = from; k < stop && k < n; ++k) line += xml[k] == '\n';
    return stop;
  };
  for (size_t i = 0; i < n;) {
    const char c = xml[i];
    if (c == '\n') ++line;
    if (c != '<') {
      ++i;
      continue;
    }
    if (xml.compare(i, 4, "<!--") == 0) {
      i = skipTo(i + 4, "-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      i = skipTo(i + 9, "]]>");
    } else if (i + 1 < n && (xml[i + 1] == '?' || xml[i + 1] == '!')) {
      i = skipTo(i + 2, ">");
    } else if (i + 1 < n && xml[i + 1] == '/') {
      if (depth > 0) --depth;
      i = skipTo(i + 2, ">");
    } else {
      // An opening tag: to its '>' outside quotes; "/>" closes it at once.
      size_t k = i + 1;
      char quote = 0;
      for (; k < n; ++k) {
        if (xml[k] == '\n') ++line;
        if (quote) {
          if (xml[k] == quote) quote = 0;
        } else if (xml[k] == '"' || xml[k] == '\'') {
          quote = xml[k];
        } else if (xml[k] == '>') {
          break;
        }
      }
      const bool self_closing = k < n && k > i + 1 && xml[k - 1] == '/';
      if (!self_closing && ++depth > kMaxXmlDepth)
        throw InputError(source, line, "XML", "", "elements nested more than " + std::to_string(kMaxXmlDepth) +
                                                      " deep (a URDF nests 5): refused before parsing");
      i = k < n ? k + 1 : n;
    }
  }
}

class CaptureLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

urdf::ModelInterfaceSharedPtr parseWithUrdfdom(const std::string& xml, const std::string& source) {
  // console_bridge's output handler is process-wide.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CaptureLog capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception;
  requireUtf8Text(xml, source);
  checkXmlNesting(xml, source);
  checkLinkCount(xml, source);
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = !exception.empty() ? exception : capture.messages;
    if (why.empty()) why = "urdfdom rejected the file";
    throw InputError(source, 0, "urdf", "", why);
  }
  return model;
}

Eigen::Isometry3d toIso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

Eigen::Vector3d toVec(const urdf::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

struct MeshRef {
  std::string uri;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

// Collision geometry of one link: spheres, boxes, capsules (cylinder + two end spheres); meshes into `meshes`.
std::vector<CollisionBody> convertCollision(const urdf::Link& link, ModelBuilder& builder, bool* had_mesh,
                                            std::vector<MeshRef>* meshes) {
  struct Cyl {
    Eigen::Vector3d a, b;
    double r, len;
  };
  std::vector<Cyl> cylinders;
  std::vector<Sphere> spheres;
  std::vector<CollisionBody> bodies;
  *had_mesh = false;
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    const Eigen::Isometry3d pose = toIso(c->origin);
    switch (c->geometry->type) {
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(*c->geometry);
        spheres.push_back(Sphere{pose.translation(), s.radius});
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*c->geometry);
        bodies.push_back(CollisionBody{"", Box{pose, 0.5 * toVec(b.dim)}, "urdf box"});
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(*c->geometry);
        const Eigen::Vector3d axis = pose.linear().col(2);
        cylinders.push_back(Cyl{pose.translation() - 0.5 * cy.length * axis, pose.translation() + 0.5 * cy.length * axis,
                                cy.radius, cy.length});
        break;
      }
      case urdf::Geometry::MESH: {
        *had_mesh = true;
        const auto& m = static_cast<const urdf::Mesh&>(*c->geometry);
        meshes->push_back(MeshRef{m.filename, toVec(m.scale), pose});
        break;
      }
    }
  }
  std::vector<bool> used(spheres.size(), false);
  for (const Cyl& cy : cylinders) {
    // End spheres: same radius, centred on the cylinder's end faces.
    const double tol = std::max(1e-4, 1e-3 * cy.len);
    int ia = -1, ib = -1;
    for (size_t k = 0; k < spheres.size(); ++k) {
      if (used[k] || std::abs(spheres[k].radius - cy.r) > 1e-6 * std::max(1.0, cy.r)) continue;
      if (ia < 0 && (spheres[k].center - cy.a).norm() <= tol) ia = static_cast<int>(k);
      else if (ib < 0 && (spheres[k].center - cy.b).norm() <= tol) ib = static_cast<int>(k);
    }
    if (ia >= 0 && ib >= 0) {
      used[static_cast<size_t>(ia)] = used[static_cast<size_t>(ib)] = true;
      bodies.push_back(CollisionBody{"", Capsule{spheres[static_cast<size_t>(ia)].center, spheres[static_cast<size_t>(ib)].center, cy.r},
                                     "urdf cylinder + 2 end spheres"});
    } else {
      builder.addWarning("link '" + link.name + "': cylinder (radius " + fmt(cy.r) + ", length " + fmt(cy.len) +
                         ") without end spheres covered by a capsule of the same radius and length");
      bodies.push_back(CollisionBody{"", Capsule{cy.a, cy.b, cy.r}, "urdf cylinder (covering capsule)"});
    }
  }
  for (size_t k = 0; k < spheres.size(); ++k)
    if (!used[k]) bodies.push_back(CollisionBody{"", spheres[k], "urdf sphere"});
  return bodies;
}

std::string readFile(const std::string& path, const std::string& what) { return readInputFile(path, what, kMaxDescriptionBytes); }


std::vector<std::string> splitColons(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : text) {
    if (ch == ':') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::string fitName(const MeshFit& f) {
  switch (f.kind) {
    case MeshFit::Kind::Capsule: return "capsule";
    case MeshFit::Kind::Capsules: return std::to_string(f.count) + " capsules";
    case MeshFit::Kind::Convex: return "convex hull";
  }
  return "";
}

constexpr const char* kUnprotectedNote = "unprotected: listed in the sidecar's `unprotected`";

}  // namespace

std::string resolveMeshUri(const std::string& uri, const std::string& urdf_dir, const std::vector<std::string>& package_path,
                           bool use_env, const std::string& urdf_source, int line, const std::string& field) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string pkg = "package://", file = "file://";
  if (uri.rfind(pkg, 0) == 0) {
    const std::string rest = uri.substr(pkg.size());
    const size_t slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const std::string inner = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (name.empty()) throw InputError(urdf_source, line, field, uri, "a package:// URI needs a package name");
    std::vector<std::string> dirs = package_path;
    const char* env = use_env ? std::getenv("RISKSPACE_PACKAGE_PATH") : nullptr;
    if (env)
      for (const auto& d : splitColons(env)) dirs.push_back(d);
    std::string looked;
    for (const auto& d : dirs) {
      const fs::path dir(d);
      std::vector<fs::path> roots{dir / name};  // a folder holding the package
      fs::path norm = dir.lexically_normal();
      if (norm.filename().empty()) norm = norm.parent_path();
      if (norm.filename() == name) roots.push_back(dir);  // the package itself
      for (const fs::path& root : roots) {
        looked += (looked.empty() ? "" : ", ") + root.string();
        if (!fs::is_directory(root, ec)) continue;
        const fs::path f = root / inner;
        if (fs::is_regular_file(f, ec)) return f.string();
        throw InputError(urdf_source, line, field, uri,
                         "package '" + name + "' is " + root.string() + ", but it has no file " + inner);
      }
    }
    std::string where = dirs.empty() ? std::string("no package folders are given") : "looked in: " + looked;
    throw InputError(urdf_source, line, field, uri,
                     "package '" + name + "' not found (" + where +
                         "); give the folder that holds it with --package-path, UrdfOptions::package_path, the sidecar's "
                         "package_path or RISKSPACE_PACKAGE_PATH");
  }
  std::string path = uri;
  if (uri.rfind(file, 0) == 0) path = uri.substr(file.size());
  else if (uri.find("://") != std::string::npos)
    throw InputError(urdf_source, line, field, uri, "unsupported URI scheme (expected package://, file:// or a path)");
  fs::path p(path);
  if (p.is_relative()) p = fs::path(urdf_dir) / p;
  if (!fs::is_regular_file(p, ec)) throw InputError(urdf_source, line, field, uri, "no mesh file at " + p.string());
  return p.string();
}

std::vector<Model::DisabledPair> loadSrdfDisabledPairs(const std::string& path, const std::vector<std::string>& link_names) {
  const std::string xml = readFile(path, "srdf");
  requireUtf8Text(xml, path);
  checkXmlNesting(xml, path);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) throw InputError(path, doc.ErrorRow(), "XML", "", std::string("malformed XML: ") + doc.ErrorDesc());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw InputError(path, 1, "XML", "", "no <robot> root element (an SRDF's root is <robot>)");
  const std::set<std::string> links(link_names.begin(), link_names.end());
  std::vector<Model::DisabledPair> out;
  for (const TiXmlElement* e = robot->FirstChildElement("disable_collisions"); e; e = e->NextSiblingElement("disable_collisions")) {
    Model::DisabledPair p;
    for (const char* attr : {"link1", "link2"}) {
      const char* v = e->Attribute(attr);
      const std::string field = std::string("<disable_collisions> ") + attr;
      if (!v || !*v) throw InputError(path, e->Row(), field, "", "missing link name");
      if (!links.count(v)) throw InputError(path, e->Row(), field, v, "no link with this name in the robot");
      (std::string(attr) == "link1" ? p.link_a : p.link_b) = v;
    }
    const char* reason = e->Attribute("reason");
    p.reason = std::string("srdf") + (reason ? ": " + std::string(reason) : "");
    out.push_back(std::move(p));
  }
  return out;
}

std::string linkProtection(const Model& model, int link) {
  const Link& l = model.link(link);
  if (!l.bodies.empty()) {
    std::vector<std::string> froms;
    for (const auto& b : l.bodies)
      if (std::find(froms.begin(), froms.end(), b.from) == froms.end()) froms.push_back(b.from);
    std::string out;
    for (const auto& f : froms) out += (out.empty() ? "" : "; ") + f;
    return out;
  }
  const std::string note = "link '" + l.name + "': " + kUnprotectedNote;
  for (const auto& w : model.warnings())
    if (w == note) return "unprotected (listed in the sidecar)";
  return l.joint.type == JointType::Fixed ? "no bodies (fixed to its parent)" : "no bodies";
}

Model loadUrdfString(const std::string& xml, const std::string& source, const std::optional<std::string>& sidecar_yaml,
                     const std::string& sidecar_source) {
  return loadUrdfString(xml, source, sidecar_yaml, sidecar_source, UrdfOptions{});
}

Model loadUrdfString(const std::string& xml, const std::string& source, const std::optional<std::string>& sidecar_yaml,
                     const std::string& sidecar_source, const UrdfOptions& options) {
  namespace fs = std::filesystem;
  requireUtf8Text(xml, source);
  checkXmlNesting(xml, source);
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    throw InputError(source, doc.ErrorRow(), "XML", "", std::string("malformed XML: ") + doc.ErrorDesc());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw InputError(source, 1, "XML", "", "no <robot> root element");
  XmlChecker checker(source);
  checker.check(robot);

  const urdf::ModelInterfaceSharedPtr um = parseWithUrdfdom(xml, source);
  const char* robot_name = robot->Attribute("name");
  ModelBuilder builder(robot_name ? robot_name : um->getName(), source);

  std::set<std::string> mesh_links;
  std::vector<std::string> link_order;
  std::map<std::string, std::vector<MeshRef>> link_meshes;
  std::map<std::string, std::vector<CollisionBody>> link_primitives;
  std::map<std::string, std::vector<int>> mesh_lines;
  // Links in document order (urdfdom keeps them in a map).
  for (const TiXmlElement* le = robot->FirstChildElement("link"); le; le = le->NextSiblingElement("link")) {
    const std::string lname = le->Attribute("name");
    link_order.push_back(lname);
    for (const TiXmlElement* c = le->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision"))
      if (const TiXmlElement* g = c->FirstChildElement("geometry"))
        if (const TiXmlElement* m = g->FirstChildElement("mesh")) mesh_lines[lname].push_back(m->Row());
    const urdf::LinkConstSharedPtr ul = um->getLink(lname);
    if (!ul) throw InputError(source, le->Row(), "link '" + lname + "'", lname, "urdfdom did not keep this link");
    Link link;
    link.name = lname;
    int line = le->Row();
    if (const urdf::JointSharedPtr uj = ul->parent_joint) {
      line = checker.jointLine(uj->name);
      link.parent_name = uj->parent_link_name;
      Joint& j = link.joint;
      j.name = uj->name;
      j.origin = toIso(uj->parent_to_joint_origin_transform);
      j.axis = toVec(uj->axis);
      switch (uj->type) {
        case urdf::Joint::REVOLUTE: j.type = JointType::Revolute; j.limits.has_position = true; break;
        case urdf::Joint::CONTINUOUS: j.type = JointType::Revolute; j.limits.has_position = false; break;
        case urdf::Joint::PRISMATIC: j.type = JointType::Prismatic; j.limits.has_position = true; break;
        case urdf::Joint::FIXED: j.type = JointType::Fixed; j.axis = Eigen::Vector3d::UnitZ(); break;
        default:
          throw InputError(source, line, "joint '" + uj->name + "' type", "", "joint type not supported");
      }
      if (uj->limits && j.type != JointType::Fixed) {
        if (j.limits.has_position) {
          j.limits.lower = uj->limits->lower;
          j.limits.upper = uj->limits->upper;
        }
        if (uj->limits->velocity > 0) j.limits.velocity = uj->limits->velocity;
        else builder.addWarning("joint '" + uj->name + "': velocity limit 0 read as unknown");
        if (uj->limits->effort > 0) j.limits.effort = uj->limits->effort;
      }
      if (uj->mimic && j.type != JointType::Fixed) {
        j.mimic = uj->mimic->joint_name;
        j.multiplier = uj->mimic->multiplier;
        j.offset = uj->mimic->offset;
      }
    }
    if (ul->inertial) {
      const Eigen::Isometry3d p = toIso(ul->inertial->origin);
      link.inertial.mass = ul->inertial->mass;
      link.inertial.com = p.translation();
      const auto& in = *ul->inertial;
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      link.inertial.inertia = p.linear() * I * p.linear().transpose();
    }
    bool had_mesh = false;
    std::vector<MeshRef> meshes;
    link.bodies = convertCollision(*ul, builder, &had_mesh, &meshes);
    if (had_mesh) {
      mesh_links.insert(lname);
      link_meshes[lname] = std::move(meshes);
      link_primitives[lname] = link.bodies;
    }
    builder.addLink(std::move(link), line);
  }

  const std::string sidecar_name = sidecar_source.empty() ? "sidecar" : sidecar_source;
  detail::SidecarExtras extras;
  if (sidecar_yaml) extras = detail::applySidecar(builder, *sidecar_yaml, sidecar_name);
  const fs::path sidecar_dir = fs::path(sidecar_source).parent_path();
  auto besideSidecar = [&](const std::string& p) {
    const fs::path q(p);
    return (q.is_relative() ? sidecar_dir / q : q).string();
  };
  std::vector<std::string> package_path = options.package_path;
  for (const auto& d : extras.package_path) package_path.push_back(besideSidecar(d));
  const std::string urdf_dir = !options.urdf_dir.empty() ? options.urdf_dir : fs::path(source).parent_path().string();
  const bool fit_over_sidecar = options.fit_meshes || extras.fit_meshes;

  for (const auto& l : link_order) {
    if (!mesh_links.count(l)) continue;
    if (extras.replaced.count(l) && !fit_over_sidecar) {
      builder.addWarning("link '" + l + "': mesh collision geometry skipped; the sidecar's bodies replace it");
      continue;
    }
    if (extras.unprotected.count(l) && !extras.replaced.count(l)) {
      builder.addWarning("link '" + l + "': mesh collision geometry not read: the sidecar lists the link in `unprotected`");
      builder.setBodies(l, {});
      continue;
    }
    MeshFit fit = options.mesh_fit.value_or(MeshFit{});
    if (auto it = extras.mesh_fit.find(""); it != extras.mesh_fit.end()) fit = it->second;
    if (auto it = extras.mesh_fit.find(l); it != extras.mesh_fit.end()) fit = it->second;
    // Fitted bodies join the link's primitives (or replace the sidecar's bodies when asked to fit over them).
    std::vector<CollisionBody> bodies = link_primitives[l];
    const auto& refs = link_meshes[l];
    const auto& lines = mesh_lines[l];
    for (size_t k = 0; k < refs.size(); ++k) {
      const MeshRef& m = refs[k];
      const int line = k < lines.size() ? lines[k] : checker.linkLine(l);
      const std::string field = "link '" + l + "' <collision> <mesh> filename";
      const std::string path =
          resolveMeshUri(m.uri, urdf_dir, package_path, options.use_package_path_env, source, line, field);
      TriangleMesh mesh = loadMesh(path, field + " '" + m.uri + "' (" + source + ":" + std::to_string(line) + ")",
                                   options.mesh_limits);
      for (auto& v : mesh.vertices) v = m.pose * m.scale.cwiseProduct(v);
      if (m.scale.prod() < 0)  // a mirroring scale turns the triangles inside out: keep them facing out
        for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
      if (options.meshes_out) (*options.meshes_out)[l].push_back(mesh);
      for (Shape& s : fitMesh(mesh, fit))
        bodies.push_back(CollisionBody{"", std::move(s), "fitted " + fitName(fit) + " from mesh " + m.uri});
    }
    builder.setBodies(l, std::move(bodies));
  }

  std::vector<std::string> srdfs;
  if (!extras.srdf.empty()) srdfs.push_back(besideSidecar(extras.srdf));
  if (!options.srdf_path.empty()) srdfs.push_back(options.srdf_path);
  for (const auto& srdf : srdfs)
    for (const auto& p : loadSrdfDisabledPairs(srdf, link_order)) builder.disableCollision(p.link_a, p.link_b, p.reason);
  for (const auto& l : extras.unprotected) builder.addWarning("link '" + l + "': " + kUnprotectedNote);

  Model model = builder.build();
  // A link that moves and has no bodies leaves part of the robot unprotected: an error, unless listed.
  for (const Link& link : model.links()) {
    if (link.parent < 0 || link.joint.type == JointType::Fixed || !link.bodies.empty() || extras.unprotected.count(link.name))
      continue;
    throw InputError(source, checker.linkLine(link.name), "link '" + link.name + "'", link.name,
                     "the link moves (joint '" + link.joint.name +
                         "') but has no collision bodies: give it <collision> geometry or sidecar `collision` bodies, "
                         "or list it in the sidecar's `unprotected` to leave it unprotected on purpose");
  }
  return model;
}

Model loadUrdf(const std::string& path, const UrdfOptions& options) {
  const std::string xml = readFile(path, "urdf");
  std::optional<std::string> sidecar;
  std::string sidecar_path;
  if (options.use_sidecar) {
    if (!options.sidecar_path.empty()) {
      sidecar_path = options.sidecar_path;
      sidecar = readFile(sidecar_path, "sidecar");
    } else {
      const std::filesystem::path p(path);
      const std::filesystem::path candidate = p.parent_path() / (p.stem().string() + ".riskspace.yaml");
      if (std::filesystem::exists(candidate)) {
        sidecar_path = candidate.string();
        sidecar = readFile(sidecar_path, "sidecar");
      }
    }
  }
  return loadUrdfString(xml, path, sidecar, sidecar_path, options);
}

}  // namespace riskspace
