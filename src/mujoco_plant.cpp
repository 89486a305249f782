// The MuJoCo dynamic plant (see mujoco_plant.hpp).
//
// Set-up, in three passes:
//  1. The robot's URDF is sanitized (visual and collision elements removed: their meshes are not available;
//     <dynamics> removed: no joint damping or friction; joints the model locked made fixed at the model's
//     origin; a <mujoco> compiler element that keeps every link a body of its own) and loaded by MuJoCo's
//     URDF importer.
//  2. That model is saved as MJCF (mj_saveLastXML). MuJoCo 2.2 writes numbers with 6 significant digits,
//     so the body, inertial and joint attributes are rewritten from the loaded model at full precision.
//     The MJCF then gets the model's collision bodies as geoms on the links' bodies, a static body that
//     places the robot at Model::base(), one mocap body "env/<name>" per environment body, an explicit
//     contact pair for every (robot geom, environment geom), and the simulation options (timestep, gravity
//     -9.81 z, Euler; no geom-derived inertia). Joint ranges stay: MuJoCo enforces the URDF's limits.
//  3. The MJCF is loaded; dofs, links, geoms and mocap bodies are mapped by name. A model link without a
//     MuJoCo body of its name (none with fusestatic off) has a NaN linkPose.
//
// MuJoCo's contacts are soft (default solref/solimp) and generated only while geoms overlap (margin 0), so
// deepestContact() is negative whenever there is a contact. Box-sphere and box-capsule depths are
// MuJoCo's own once a capsule's segment enters a box (not the penetration depth); the others are exact.
//
// State invariant during the cycle: everything that depends on positions and velocities (kinematics,
// contacts, inertia, bias forces) is computed for the current state, so dynamics(), contacts and
// linkPose() read it without another pass. setState runs mj_forward, setEnvironment mj_step1, and step
// runs mj_step2 (integration with the applied torques) followed by mj_step1 at the new state.
#include "riskspace/mujoco_plant.hpp"

#include "riskspace/errors.hpp"

#ifdef RISKSPACE_HAVE_MUJOCO

#include <mujoco/mujoco.h>
#include <tinyxml.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <type_traits>
#include <vector>

namespace riskspace {

namespace {

// Contacts come from explicit <pair>s of a robot geom and an environment geom only; every geom has contype =
// conaffinity = 0, so MuJoCo's own pair generation finds nothing (no self-contacts, no environment-environment
// contacts). Explicit pairs also bypass MuJoCo's body filters, which drop contacts between mocap bodies and
// the robot's static links (the base: both are welded to the world).
constexpr double kPointRadius = 1e-6;  // a Point becomes a sphere this small (MuJoCo needs a positive size)
constexpr const char* kEnvPrefix = "env/";  // environment bodies are named "env/<name>" (no clash with links)

// mj_loadXML / mj_saveLastXML share MuJoCo's global "last loaded XML": serialize our use of it.
std::mutex& mujocoXmlMutex() {
  static std::mutex m;
  return m;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string nums(std::initializer_list<double> vs) {
  std::string s;
  for (double v : vs) {
    if (!s.empty()) s += ' ';
    s += num(v);
  }
  return s;
}

std::string vec3(const Eigen::Vector3d& v) { return nums({v.x(), v.y(), v.z()}); }
std::string quatWxyz(const Eigen::Quaterniond& q) { return nums({q.w(), q.x(), q.y(), q.z()}); }

// URDF roll-pitch-yaw of a rotation: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

// A temporary file that removes itself.
struct TempFile {
  std::string path;
  TempFile() = default;
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (!path.empty()) std::remove(path.c_str());
  }
  // Creates an empty file (mkstemp); InputError naming `source` on failure.
  void create(const std::string& source) {
    std::string tmpl;
    try {
      tmpl = (std::filesystem::temp_directory_path() / "riskspace_mujoco_XXXXXX").string();
    } catch (const std::filesystem::filesystem_error& e) {
      throw InputError(source, 0, "mujoco", "", std::string("no temporary directory: ") + e.what());
    }
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    const int fd = mkstemp(buf.data());
    if (fd < 0) throw InputError(source, 0, "mujoco", tmpl, "cannot create a temporary file");
    ::close(fd);
    path = buf.data();
  }
  void write(const std::string& text, const std::string& source) const {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    const bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (f) std::fclose(f);
    if (!ok) throw InputError(source, 0, "mujoco", path, "cannot write a temporary file");
  }
};

std::string print(const TiXmlDocument& doc) {
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return printer.Str();
}

void removeChildren(TiXmlElement* e, const char* name) {
  while (TiXmlElement* c = e->FirstChildElement(name)) e->RemoveChild(c);
}

// Step 1: the URDF MuJoCo gets.
std::string sanitizeUrdf(const Model& model, const std::string& urdf_text, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(urdf_text.c_str());
  if (doc.Error()) throw InputError(source, doc.ErrorRow(), "urdf", "", std::string("XML: ") + doc.ErrorDesc());
  TiXmlElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Value()) != "robot")
    throw InputError(source, 0, "urdf", robot ? robot->Value() : "", "root element is not <robot>");

  for (TiXmlElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    removeChildren(l, "visual");
    removeChildren(l, "collision");
  }
  for (TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    removeChildren(j, "dynamics");  // no damping, no friction: the plant is the rigid-body model
    const char* type = j->Attribute("type");
    const char* name = j->Attribute("name");
    const TiXmlElement* child = j->FirstChildElement("child");
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (!type || !name || !child_link || std::string(type) == "fixed") continue;
    const int li = model.linkIndex(child_link);
    if (li < 0) continue;  // not in the model: MuJoCo's joint count check reports it if it matters
    const Joint& mj = model.link(li).joint;
    if (mj.name != name || mj.type != JointType::Fixed) continue;
    // Locked by the model (directly, or a mimic of a locked joint): fixed at the model's origin, which
    // has the locked value folded in (URDF joints have tip = identity; origin * tip covers the general case).
    const Eigen::Isometry3d o = mj.origin * mj.tip;
    j->SetAttribute("type", "fixed");
    for (const char* e : {"origin", "axis", "limit", "mimic", "calibration", "safety_controller"}) removeChildren(j, e);
    TiXmlElement origin("origin");
    origin.SetAttribute("xyz", vec3(o.translation()));
    origin.SetAttribute("rpy", vec3(rpy(o.rotation())));
    j->InsertEndChild(origin);
  }
  removeChildren(robot, "mujoco");
  TiXmlElement mujoco("mujoco");
  TiXmlElement compiler("compiler");
  compiler.SetAttribute("discardvisual", "true");
  compiler.SetAttribute("fusestatic", "false");
  compiler.SetAttribute("balanceinertia", "true");
  mujoco.InsertEndChild(compiler);
  if (robot->FirstChild())
    robot->InsertBeforeChild(robot->FirstChild(), mujoco);
  else
    robot->InsertEndChild(mujoco);
  return print(doc);
}

// Loads `path` with mj_loadXML; InputError with MuJoCo's message on failure.
mjModel* loadXml(const std::string& path, const std::string& source, const std::string& what) {
  char err[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m) {
    std::string msg = err;
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    while (!msg.empty() && msg.back() == ' ') msg.pop_back();
    throw InputError(source, 0, "mujoco", what,
                     "MuJoCo rejects the model (lines are those of riskspace's sanitized copy): " + msg);
  }
  return m;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

// Step 2a: body, inertial and joint attributes from the loaded model, at full precision.
void restorePrecision(TiXmlElement* e, const mjModel* m0) {
  for (TiXmlElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const std::string tag = c->Value();
    if (tag == "body") {
      const char* name = c->Attribute("name");
      const int b = name ? mj_name2id(m0, mjOBJ_BODY, name) : -1;
      if (b > 0) {
        c->SetAttribute("pos", nums({m0->body_pos[3 * b], m0->body_pos[3 * b + 1], m0->body_pos[3 * b + 2]}));
        c->SetAttribute("quat", nums({m0->body_quat[4 * b], m0->body_quat[4 * b + 1], m0->body_quat[4 * b + 2],
                                      m0->body_quat[4 * b + 3]}));
        c->RemoveAttribute("euler");
        c->RemoveAttribute("axisangle");
        c->RemoveAttribute("xyaxes");
        c->RemoveAttribute("zaxis");
        if (TiXmlElement* in = c->FirstChildElement("inertial")) {
          in->SetAttribute("pos", nums({m0->body_ipos[3 * b], m0->body_ipos[3 * b + 1], m0->body_ipos[3 * b + 2]}));
          in->SetAttribute("quat", nums({m0->body_iquat[4 * b], m0->body_iquat[4 * b + 1], m0->body_iquat[4 * b + 2],
                                         m0->body_iquat[4 * b + 3]}));
          in->SetAttribute("mass", num(m0->body_mass[b]));
          in->RemoveAttribute("fullinertia");
          in->SetAttribute("diaginertia",
                           nums({m0->body_inertia[3 * b], m0->body_inertia[3 * b + 1], m0->body_inertia[3 * b + 2]}));
        }
      }
      restorePrecision(c, m0);
    } else if (tag == "joint") {
      const char* name = c->Attribute("name");
      const int j = name ? mj_name2id(m0, mjOBJ_JOINT, name) : -1;
      if (j >= 0) {
        c->SetAttribute("pos", nums({m0->jnt_pos[3 * j], m0->jnt_pos[3 * j + 1], m0->jnt_pos[3 * j + 2]}));
        c->SetAttribute("axis", nums({m0->jnt_axis[3 * j], m0->jnt_axis[3 * j + 1], m0->jnt_axis[3 * j + 2]}));
        if (c->Attribute("range")) c->SetAttribute("range", nums({m0->jnt_range[2 * j], m0->jnt_range[2 * j + 1]}));
      }
      c->SetAttribute("damping", "0");
      c->SetAttribute("frictionloss", "0");
    }
  }
}

void collectBodies(TiXmlElement* e, std::map<std::string, TiXmlElement*>& out) {
  for (TiXmlElement* c = e->FirstChildElement("body"); c; c = c->NextSiblingElement("body")) {
    if (const char* name = c->Attribute("name")) out[name] = c;
    collectBodies(c, out);
  }
}

// A MuJoCo geom element for a shape given in its body's frame.
TiXmlElement geomElement(const Shape& shape, const std::string& name) {
  TiXmlElement g("geom");
  g.SetAttribute("name", name);
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Point>) {
          g.SetAttribute("type", "sphere");
          g.SetAttribute("pos", vec3(s.position));
          g.SetAttribute("size", num(kPointRadius));
        } else if constexpr (std::is_same_v<T, Sphere>) {
          g.SetAttribute("type", "sphere");
          g.SetAttribute("pos", vec3(s.center));
          g.SetAttribute("size", num(s.radius));
        } else if constexpr (std::is_same_v<T, Capsule>) {
          if ((s.b - s.a).norm() <= 1e-12) {
            g.SetAttribute("type", "sphere");
            g.SetAttribute("pos", vec3(s.a));
          } else {
            g.SetAttribute("type", "capsule");
            g.SetAttribute("fromto", vec3(s.a) + " " + vec3(s.b));
          }
          g.SetAttribute("size", num(s.radius));
        } else if constexpr (std::is_same_v<T, Box>) {
          g.SetAttribute("type", "box");
          g.SetAttribute("pos", vec3(s.pose.translation()));
          g.SetAttribute("quat", quatWxyz(Eigen::Quaterniond(s.pose.rotation())));
          g.SetAttribute("size", vec3(s.half_extents));
        } else {
          // Convex: approximated by its bounding box, axis-aligned in the body frame (conservative: MuJoCo
          // may report contacts the hull itself would not have). A mesh asset would need a non-degenerate
          // hull, which Convex does not promise.
          Eigen::Vector3d lo = s.vertices.front(), hi = s.vertices.front();
          for (const Eigen::Vector3d& v : s.vertices) {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
          }
          g.SetAttribute("type", "box");
          g.SetAttribute("pos", vec3(0.5 * (lo + hi)));
          g.SetAttribute("size", vec3((0.5 * (hi - lo)).cwiseMax(Eigen::Vector3d::Constant(kPointRadius))));
        }
      },
      shape);
  g.SetAttribute("contype", 0);
  g.SetAttribute("conaffinity", 0);
  return g;
}

// How an environment body's mocap frame relates to its body frame (and to free end points).
enum class EnvKind { Rigid, Sphere, Capsule };

struct EnvInfo {
  EnvKind kind = EnvKind::Rigid;
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();  // body frame -> mocap frame
  int mocap = -1;
};

// Environment geoms of capsules and spheres sit at the mocap body's origin (capsules along its z axis), so
// that the same geom serves rigid motion and free end points.
EnvInfo envInfo(const Shape& shape) {
  EnvInfo info;
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    info.kind = EnvKind::Sphere;
    info.local.translation() = s->center;
  } else if (const auto* p = std::get_if<Point>(&shape)) {
    info.kind = EnvKind::Sphere;
    info.local.translation() = p->position;
  } else if (const auto* c = std::get_if<Capsule>(&shape)) {
    const Eigen::Vector3d d = c->b - c->a;
    info.kind = d.norm() > 1e-12 ? EnvKind::Capsule : EnvKind::Sphere;
    info.local.translation() = 0.5 * (c->a + c->b);
    if (info.kind == EnvKind::Capsule)
      info.local.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  }
  return info;
}

TiXmlElement envGeom(const Shape& shape, const EnvInfo& info, const std::string& name) {
  if (info.kind == EnvKind::Rigid) return geomElement(shape, name);
  TiXmlElement g("geom");
  g.SetAttribute("name", name);
  if (const auto* c = std::get_if<Capsule>(&shape); c && info.kind == EnvKind::Capsule) {
    g.SetAttribute("type", "capsule");
    g.SetAttribute("size", nums({c->radius, 0.5 * (c->b - c->a).norm()}));
  } else {
    g.SetAttribute("type", "sphere");
    const double r = std::holds_alternative<Sphere>(shape)    ? std::get<Sphere>(shape).radius
                     : std::holds_alternative<Capsule>(shape) ? std::get<Capsule>(shape).radius
                                                              : kPointRadius;
    g.SetAttribute("size", num(r));
  }
  g.SetAttribute("contype", 0);
  g.SetAttribute("conaffinity", 0);
  return g;
}

TiXmlElement* childOrNew(TiXmlElement* parent, const char* name, bool front) {
  if (TiXmlElement* e = parent->FirstChildElement(name)) return e;
  TiXmlElement e(name);
  TiXmlNode* n = front && parent->FirstChild() ? parent->InsertBeforeChild(parent->FirstChild(), e)
                                               : parent->InsertEndChild(e);
  return n->ToElement();
}

std::string uniqueBodyName(const mjModel* m0, std::string name) {
  while (mj_name2id(m0, mjOBJ_BODY, name.c_str()) >= 0) name += "_";
  return name;
}

}  // namespace

struct MujocoPlant::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int n = 0;
  std::vector<int> qpos_adr, dof_adr;  // per model dof
  std::vector<int> link_body;          // per model link; -1: no MuJoCo body
  std::vector<char> geom_side;         // per MuJoCo geom: 0 none, 1 robot, 2 environment
  std::vector<EnvInfo> env;            // per scene body
  std::vector<mjtNum> full_m;          // nv x nv
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

bool haveMujoco() { return true; }

namespace {
// MuJoCo's warnings are counted per mjData (warningCount); its default handler would print each kind's
// first occurrence to stdout, even under `riskspace run -q`, and with parallel sweeps interleaved.
void quietWarning(const char*) {}
}  // namespace

long MujocoPlant::warningCount() const {
  long n = 0;
  for (int k = 0; k < mjNWARNING; ++k) n += impl_->d->warning[k].number;
  return n;
}

std::string MujocoPlant::warningText() const {
  static const char* names[mjNWARNING] = {"inertia too small", "contact buffer full", "constraint buffer full",
                                          "VGEOM buffer full", "bad QPOS", "bad QVEL", "unstable simulation (bad QACC)",
                                          "bad CTRL"};
  std::string out;
  for (int k = 0; k < mjNWARNING; ++k)
    if (impl_->d->warning[k].number > 0)
      out += (out.empty() ? "" : ", ") + std::string(names[k]) + ": " + std::to_string(impl_->d->warning[k].number);
  return out;
}

MujocoPlant::MujocoPlant(const Model& model, const std::string& urdf_text, const std::string& urdf_source,
                         const Scene& scene, double timestep)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  mju_user_warning = quietWarning;
  if (!(std::isfinite(timestep) && timestep > 0))
    throw InputError(urdf_source, 0, "timestep", num(timestep), "must be positive and finite");

  // 1. The URDF through MuJoCo's importer, and back out as MJCF.
  const std::string urdf = sanitizeUrdf(model, urdf_text, urdf_source);
  TempFile urdf_file, mjcf_file, final_file;
  urdf_file.create(urdf_source);
  urdf_file.write(urdf, urdf_source);
  mjcf_file.create(urdf_source);
  ModelPtr m0;
  {
    std::lock_guard<std::mutex> lock(mujocoXmlMutex());
    m0.reset(loadXml(urdf_file.path, urdf_source, "urdf"));
    char err[1024] = "";
    const int ok = mj_saveLastXML(mjcf_file.path.c_str(), m0.get(), err, sizeof err);
    mj_freeLastXML();
    if (!ok) throw InputError(urdf_source, 0, "mujoco", "mjcf", std::string("MuJoCo cannot save the model: ") + err);
  }

  // 2. The MJCF with full-precision numbers, collision geoms, the base, the environment and the options.
  TiXmlDocument doc;
  if (!doc.LoadFile(mjcf_file.path.c_str()))
    throw InputError(urdf_source, doc.ErrorRow(), "mujoco", "mjcf", std::string("saved MJCF: ") + doc.ErrorDesc());
  TiXmlElement* root = doc.RootElement();
  TiXmlElement* world = root ? root->FirstChildElement("worldbody") : nullptr;
  if (!world) throw InputError(urdf_source, 0, "mujoco", "mjcf", "saved MJCF has no <worldbody>");
  restorePrecision(world, m0.get());

  TiXmlElement* compiler = childOrNew(root, "compiler", true);
  compiler->SetAttribute("angle", "radian");
  compiler->SetAttribute("inertiafromgeom", "false");  // the added geoms carry no mass
  TiXmlElement* size = childOrNew(root, "size", false);
  const int nenv = static_cast<int>(scene.bodies.size());
  const int ncon = std::clamp(8 * model.numBodies() * std::max(nenv, 1), 100, 20000);
  size->SetAttribute("nconmax", ncon);
  size->SetAttribute("njmax", 6 * ncon + 2 * model.dof());
  TiXmlElement* option = childOrNew(root, "option", false);
  option->SetAttribute("timestep", num(timestep));
  option->SetAttribute("gravity", "0 0 -9.81");
  option->SetAttribute("integrator", "Euler");

  // The robot under a static body at Model::base().
  const std::string base_name = uniqueBodyName(m0.get(), "riskspace_base");
  {
    TiXmlElement base("body");
    base.SetAttribute("name", base_name);
    base.SetAttribute("pos", vec3(model.base().translation()));
    base.SetAttribute("quat", quatWxyz(Eigen::Quaterniond(model.base().rotation()).normalized()));
    std::vector<TiXmlNode*> moved;
    for (TiXmlNode* c = world->FirstChild(); c; c = c->NextSibling()) moved.push_back(c);
    for (TiXmlNode* c : moved) {
      if (c->ToElement()) base.InsertEndChild(*c);
      world->RemoveChild(c);
    }
    world->InsertEndChild(base);
  }
  std::map<std::string, TiXmlElement*> bodies;
  collectBodies(world, bodies);

  // Collision bodies of the model on the bodies of their links.
  std::vector<std::string> robot_geoms, env_geoms;
  for (int l = 0; l < model.numLinks(); ++l) {
    const Link& link = model.link(l);
    if (link.bodies.empty()) continue;
    auto it = bodies.find(link.name);
    if (it == bodies.end()) {
      if (l != 0)
        throw InputError(urdf_source, 0, "link " + link.name, link.name,
                         "has collision bodies but no MuJoCo body of that name");
      it = bodies.find(base_name);  // a root MuJoCo merged into its world (a link called "world")
    }
    for (const CollisionBody& cb : link.bodies) {
      robot_geoms.push_back("robot/" + cb.name);
      it->second->InsertEndChild(geomElement(cb.shape, robot_geoms.back()));
    }
  }

  // The environment: one mocap body per body.
  I.env.resize(scene.bodies.size());
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    const EnvironmentBody& eb = scene.bodies[i];
    I.env[i] = envInfo(eb.shape);
    const Eigen::Isometry3d pose = eb.pose * I.env[i].local;
    TiXmlElement b("body");
    b.SetAttribute("name", kEnvPrefix + eb.name);
    b.SetAttribute("mocap", "true");
    b.SetAttribute("pos", vec3(pose.translation()));
    b.SetAttribute("quat", quatWxyz(Eigen::Quaterniond(pose.rotation()).normalized()));
    env_geoms.push_back(kEnvPrefix + eb.name);
    b.InsertEndChild(envGeom(eb.shape, I.env[i], env_geoms.back()));
    world->InsertEndChild(b);
  }
  if (!robot_geoms.empty() && !env_geoms.empty()) {
    TiXmlElement* contact = childOrNew(root, "contact", false);
    for (const std::string& rg : robot_geoms)
      for (const std::string& eg : env_geoms) {
        TiXmlElement pair("pair");
        pair.SetAttribute("geom1", rg);
        pair.SetAttribute("geom2", eg);
        contact->InsertEndChild(pair);
      }
  }

  // 3. The final model.
  final_file.create(urdf_source);
  final_file.write(print(doc), urdf_source);
  {
    std::lock_guard<std::mutex> lock(mujocoXmlMutex());
    I.m = loadXml(final_file.path, urdf_source, "mjcf");
    mj_freeLastXML();
  }
  const mjModel* m = I.m;

  I.n = model.dof();
  if (m->njnt != I.n || m->nv != I.n || m->nq != I.n)
    throw InputError(urdf_source, 0, "joints", std::to_string(m->njnt),
                     "MuJoCo has " + std::to_string(m->njnt) + " joints (" + std::to_string(m->nv) +
                         " dofs) where the model has " + std::to_string(I.n) +
                         " dofs (mimic joints that are not locked are not supported)");
  I.qpos_adr.resize(static_cast<size_t>(I.n));
  I.dof_adr.resize(static_cast<size_t>(I.n));
  for (int k = 0; k < I.n; ++k) {
    const std::string& name = model.dofNames()[static_cast<size_t>(k)];
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0) throw InputError(urdf_source, 0, "joint " + name, name, "MuJoCo has no joint of this name");
    const JointType type = model.link(model.dofLink(k)).joint.type;
    const int want = type == JointType::Prismatic ? mjJNT_SLIDE : mjJNT_HINGE;
    if (m->jnt_type[j] != want)
      throw InputError(urdf_source, 0, "joint " + name, jointTypeName(type), "MuJoCo's joint is of another type");
    I.qpos_adr[static_cast<size_t>(k)] = m->jnt_qposadr[j];
    I.dof_adr[static_cast<size_t>(k)] = m->jnt_dofadr[j];
  }
  const int base_body = mj_name2id(m, mjOBJ_BODY, base_name.c_str());
  I.link_body.assign(static_cast<size_t>(model.numLinks()), -1);
  for (int l = 0; l < model.numLinks(); ++l) {
    int b = mj_name2id(m, mjOBJ_BODY, model.link(l).name.c_str());
    if (l == 0 && b <= 0) b = base_body;  // a root called "world" is MuJoCo's world: the base body is its frame
    I.link_body[static_cast<size_t>(l)] = b > 0 ? b : -1;
  }
  I.geom_side.assign(static_cast<size_t>(m->ngeom), 0);
  for (const auto& [names, side] : {std::pair{&robot_geoms, 1}, std::pair{&env_geoms, 2}})
    for (const std::string& name : *names) {
      const int g = mj_name2id(m, mjOBJ_GEOM, name.c_str());
      if (g >= 0) I.geom_side[static_cast<size_t>(g)] = static_cast<char>(side);
    }
  for (size_t i = 0; i < scene.bodies.size(); ++i) {
    const int b = mj_name2id(m, mjOBJ_BODY, (kEnvPrefix + scene.bodies[i].name).c_str());
    I.env[i].mocap = b >= 0 ? m->body_mocapid[b] : -1;
    if (I.env[i].mocap < 0)
      throw InputError(urdf_source, 0, "scene body " + scene.bodies[i].name, scene.bodies[i].name,
                       "MuJoCo has no mocap body for it");
  }
  I.full_m.assign(static_cast<size_t>(m->nv) * static_cast<size_t>(m->nv), 0.0);

  I.d = mj_makeData(m);
  if (!I.d) throw InputError(urdf_source, 0, "mujoco", "", "MuJoCo cannot allocate its data");
  mj_forward(m, I.d);
}

MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::setState(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qd) {
  Impl& I = *impl_;
  for (int k = 0; k < I.n; ++k) {
    I.d->qpos[I.qpos_adr[static_cast<size_t>(k)]] = q[k];
    I.d->qvel[I.dof_adr[static_cast<size_t>(k)]] = qd[k];
  }
  mj_forward(I.m, I.d);
}

void MujocoPlant::getState(Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) const {
  const Impl& I = *impl_;
  for (int k = 0; k < I.n; ++k) {
    q[k] = I.d->qpos[I.qpos_adr[static_cast<size_t>(k)]];
    qd[k] = I.d->qvel[I.dof_adr[static_cast<size_t>(k)]];
  }
}

void MujocoPlant::dynamics(Eigen::Ref<Eigen::MatrixXd> M, Eigen::Ref<Eigen::VectorXd> F) {
  Impl& I = *impl_;
  const int nv = I.m->nv;
  mj_fullM(I.m, I.full_m.data(), I.d->qM);
  for (int r = 0; r < I.n; ++r) {
    const size_t ar = static_cast<size_t>(I.dof_adr[static_cast<size_t>(r)]);
    for (int c = 0; c < I.n; ++c)
      M(r, c) = I.full_m[ar * static_cast<size_t>(nv) + static_cast<size_t>(I.dof_adr[static_cast<size_t>(c)])];
    F[r] = I.d->qfrc_bias[ar];
  }
}

void MujocoPlant::setEnvironment(const SceneState& scene) {
  Impl& I = *impl_;
  const size_t count = std::min(scene.bodies.size(), I.env.size());
  for (size_t i = 0; i < count; ++i) {
    const BodyMotion& bm = scene.bodies[i];
    const EnvInfo& info = I.env[i];
    mjtNum* pos = I.d->mocap_pos + 3 * info.mocap;
    mjtNum* quat = I.d->mocap_quat + 4 * info.mocap;
    if (!bm.visible) {  // not there: far beyond every robot geom (no contact), as it was oriented
      pos[0] = 1e6 + 10.0 * static_cast<double>(i);
      pos[1] = pos[2] = 1e6;
      continue;
    }
    if (bm.free_ends && info.kind != EnvKind::Rigid) {
      if (!(bm.p0.allFinite() && bm.p1.allFinite())) continue;  // keep the last placement
      if (info.kind == EnvKind::Sphere) {
        for (int k = 0; k < 3; ++k) pos[k] = bm.p0[k];
        continue;
      }
      const Eigen::Vector3d mid = 0.5 * (bm.p0 + bm.p1);
      const Eigen::Vector3d dir = bm.p1 - bm.p0;
      for (int k = 0; k < 3; ++k) pos[k] = mid[k];
      if (dir.norm() > 1e-12) {  // else: keep the last direction
        const Eigen::Quaterniond r = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir);
        quat[0] = r.w(), quat[1] = r.x(), quat[2] = r.y(), quat[3] = r.z();
      }
    } else {
      if (!bm.pose.matrix().allFinite()) continue;
      const Eigen::Isometry3d p = bm.pose * info.local;
      const Eigen::Quaterniond r = Eigen::Quaterniond(p.rotation()).normalized();
      for (int k = 0; k < 3; ++k) pos[k] = p.translation()[k];
      quat[0] = r.w(), quat[1] = r.x(), quat[2] = r.y(), quat[3] = r.z();
    }
  }
  mj_step1(I.m, I.d);  // kinematics and contacts with the environment where it is now
}

void MujocoPlant::step(const Eigen::Ref<const Eigen::VectorXd>& tau) {
  Impl& I = *impl_;
  for (int k = 0; k < I.m->nv; ++k) I.d->qfrc_applied[k] = 0.0;
  for (int k = 0; k < I.n; ++k) I.d->qfrc_applied[I.dof_adr[static_cast<size_t>(k)]] = tau[k];
  mj_step2(I.m, I.d);  // accelerations at the current state, Euler integration
  mj_step1(I.m, I.d);  // positions, velocities, contacts, M and bias at the new state
}

int MujocoPlant::robotEnvironmentContacts() const {
  const Impl& I = *impl_;
  int count = 0;
  for (int c = 0; c < I.d->ncon; ++c) {
    const mjContact& con = I.d->contact[c];
    const char s1 = I.geom_side[static_cast<size_t>(con.geom1)], s2 = I.geom_side[static_cast<size_t>(con.geom2)];
    if (s1 && s2 && s1 != s2) ++count;
  }
  return count;
}

double MujocoPlant::deepestContact() const {
  const Impl& I = *impl_;
  double deepest = std::numeric_limits<double>::infinity();
  for (int c = 0; c < I.d->ncon; ++c) {
    const mjContact& con = I.d->contact[c];
    const char s1 = I.geom_side[static_cast<size_t>(con.geom1)], s2 = I.geom_side[static_cast<size_t>(con.geom2)];
    if (s1 && s2 && s1 != s2) deepest = std::min(deepest, static_cast<double>(con.dist));
  }
  return deepest;
}

Eigen::Isometry3d MujocoPlant::linkPose(int link) const {
  const Impl& I = *impl_;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const int b = link >= 0 && link < static_cast<int>(I.link_body.size()) ? I.link_body[static_cast<size_t>(link)] : -1;
  if (b < 0) {
    pose.matrix().setConstant(std::numeric_limits<double>::quiet_NaN());
    return pose;
  }
  const mjtNum* x = I.d->xmat + 9 * b;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = x[3 * r + c];
    pose.translation()[r] = I.d->xpos[3 * b + r];
  }
  return pose;
}

double MujocoPlant::time() const { return impl_->d->time; }

}  // namespace riskspace

#else  // no MuJoCo: the plant reports that it is unavailable

namespace riskspace {

struct MujocoPlant::Impl {};

bool haveMujoco() { return false; }

MujocoPlant::MujocoPlant(const Model&, const std::string&, const std::string& urdf_source, const Scene&, double) {
  throw InputError(urdf_source, 0, "plant", "mujoco", "this build of riskspace has no MuJoCo plant");
}
MujocoPlant::~MujocoPlant() = default;
void MujocoPlant::setState(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&) {}
void MujocoPlant::getState(Eigen::Ref<Eigen::VectorXd>, Eigen::Ref<Eigen::VectorXd>) const {}
void MujocoPlant::dynamics(Eigen::Ref<Eigen::MatrixXd>, Eigen::Ref<Eigen::VectorXd>) {}
void MujocoPlant::setEnvironment(const SceneState&) {}
void MujocoPlant::step(const Eigen::Ref<const Eigen::VectorXd>&) {}
int MujocoPlant::robotEnvironmentContacts() const { return 0; }
double MujocoPlant::deepestContact() const { return 0.0; }
Eigen::Isometry3d MujocoPlant::linkPose(int) const { return Eigen::Isometry3d::Identity(); }
double MujocoPlant::time() const { return 0.0; }
long MujocoPlant::warningCount() const { return 0; }
std::string MujocoPlant::warningText() const { return ""; }

}  // namespace riskspace

#endif
