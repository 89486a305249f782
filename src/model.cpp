#include "riskspace/model.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <type_traits>

#include "joint_motion.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

const char* jointTypeName(JointType type) { return enumName(type); }

double Model::reach() const {
  std::vector<double> r(links_.size(), 0.0);
  double most = 0.0;
  for (size_t i = 0; i < links_.size(); ++i) {  // parents come before their children
    const Link& l = links_[i];
    const Joint& j = l.joint;
    double here = j.origin.translation().norm() + j.tip.translation().norm();
    if (j.type == JointType::Prismatic && std::isfinite(j.limits.lower) && std::isfinite(j.limits.upper))
      here += std::max(std::abs(j.limits.lower), std::abs(j.limits.upper));
    r[i] = (l.parent >= 0 ? r[static_cast<size_t>(l.parent)] : 0.0) + here;
    most = std::max(most, r[i]);
  }
  return most;
}

int Model::linkIndex(std::string_view name) const {
  for (int i = 0; i < numLinks(); ++i)
    if (links_[static_cast<size_t>(i)].name == name) return i;
  return -1;
}

int Model::dofIndex(std::string_view joint_name) const {
  for (int i = 0; i < dof_; ++i)
    if (dof_names_[static_cast<size_t>(i)] == joint_name) return i;
  return -1;
}

bool Model::isAncestor(int ancestor, int link) const {
  for (int l = link; l >= 0; l = links_[static_cast<size_t>(l)].parent)
    if (l == ancestor) return true;
  return false;
}

Model Model::withBase(const Eigen::Isometry3d& world_T_root) const {
  Model m = *this;
  m.base_ = world_T_root;
  return m;
}

Model Model::withLimit(int dof, Limit which, double value, const std::string& source) const {
  const std::string src = source.empty() ? source_ : source;
  const char* what = which == Limit::Velocity       ? "velocity limit"
                     : which == Limit::Acceleration ? "acceleration limit"
                     : which == Limit::Effort       ? "effort limit"
                                                    : "jerk limit";
  if (dof < 0 || dof >= dof_) throw InputError(src, 0, what, std::to_string(dof), "no such dof (the model has " + std::to_string(dof_) + ")");
  if (!(value > 0)) throw InputError(src, 0, dof_names_[static_cast<size_t>(dof)] + " " + what, formatNumber(value), "must be positive (.inf: unknown)");
  Model m = *this;
  Eigen::VectorXd& v = which == Limit::Velocity       ? m.velocity_
                       : which == Limit::Acceleration ? m.acceleration_
                       : which == Limit::Effort       ? m.effort_
                                                      : m.jerk_;
  v[dof] = value;
  for (Link& l : m.links_)
    if (l.joint.dof == dof) {
      double& field = which == Limit::Velocity       ? l.joint.limits.velocity
                      : which == Limit::Acceleration ? l.joint.limits.acceleration
                      : which == Limit::Effort       ? l.joint.limits.effort
                                                     : l.joint.limits.jerk;
      field = value;
    }
  return m;
}

// ------------------------------------------------------------------------------------------------
// ModelBuilder

ModelBuilder::ModelBuilder(std::string name, std::string source)
    : name_(std::move(name)), source_(std::move(source)) {}

void ModelBuilder::addLink(Link link, int line) {
  links_.push_back(std::move(link));
  lines_.push_back(line);
}

void ModelBuilder::lockJoint(const std::string& joint_name, double value) {
  locks_.emplace_back(joint_name, value);
}

void ModelBuilder::setBodies(const std::string& link_name, std::vector<CollisionBody> bodies) {
  for (auto& l : links_) {
    if (l.name == link_name) {
      l.bodies = std::move(bodies);
      return;
    }
  }
  throw InputError(source_, 0, "collision", link_name, "no link with this name");
}

void ModelBuilder::setJerkLimit(const std::string& joint_name, double limit) { jerk_limits_.emplace_back(joint_name, limit); }

void ModelBuilder::setAccelerationLimit(const std::string& joint_name, double limit) {
  acc_limits_.emplace_back(joint_name, limit);
}

void ModelBuilder::setFlange(std::string link_name) { flange_ = std::move(link_name); }

void ModelBuilder::setHome(Eigen::VectorXd home) {
  home_ = std::move(home);
  has_home_ = true;
}

void ModelBuilder::setHome(std::vector<std::pair<std::string, double>> home_by_joint) {
  home_by_joint_ = std::move(home_by_joint);
  has_home_ = false;
}

void ModelBuilder::setBase(const Eigen::Isometry3d& world_T_root) { base_ = world_T_root; }

void ModelBuilder::addWarning(std::string warning) { warnings_.push_back(std::move(warning)); }

void ModelBuilder::disableCollision(const std::string& link_a, const std::string& link_b, const std::string& reason) {
  disabled_.push_back({link_a, link_b, reason});
}

bool Model::collisionDisabled(const std::string& a, const std::string& b) const {
  for (const auto& d : disabled_)
    if ((d.link_a == a && d.link_b == b) || (d.link_a == b && d.link_b == a)) return true;
  return false;
}

bool ModelBuilder::hasLink(const std::string& name) const {
  return std::any_of(links_.begin(), links_.end(), [&](const Link& l) { return l.name == name; });
}

bool ModelBuilder::hasJoint(const std::string& name) const {
  return std::any_of(links_.begin(), links_.end(),
                     [&](const Link& l) { return !l.parent_name.empty() && l.joint.name == name; });
}

namespace {

// Shortest text that reads back as the same double.
std::string fmt(double v) { return formatNumber(v); }

bool finiteIso(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

bool finiteVec(const Eigen::Vector3d& v) { return v.allFinite(); }

std::string vecStr(const Eigen::Vector3d& v) { return fmt(v.x()) + " " + fmt(v.y()) + " " + fmt(v.z()); }

void checkShape(const std::string& source, int line, const std::string& link,
                const CollisionBody& body) {
  const std::string field = "link '" + link + "' collision body '" + body.name + "'";
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Point>) {
          if (!finiteVec(s.position))
            throw InputError(source, line, field + " point", vecStr(s.position), "not finite");
        } else if constexpr (std::is_same_v<T, Convex>) {
          if (s.vertices.empty()) throw InputError(source, line, field + " convex vertices", "", "a convex body needs vertices");
          for (const auto& v : s.vertices)
            if (!finiteVec(v)) throw InputError(source, line, field + " convex vertex", vecStr(v), "not finite");
        } else if constexpr (std::is_same_v<T, Sphere>) {
          if (!(std::isfinite(s.radius) && s.radius > 0))
            throw InputError(source, line, field + " sphere radius", fmt(s.radius), "radius must be positive and finite");
          if (!finiteVec(s.center))
            throw InputError(source, line, field + " sphere center", vecStr(s.center), "not finite");
        } else if constexpr (std::is_same_v<T, Capsule>) {
          if (!(std::isfinite(s.radius) && s.radius > 0))
            throw InputError(source, line, field + " capsule radius", fmt(s.radius), "radius must be positive and finite");
          if (!finiteVec(s.a) || !finiteVec(s.b))
            throw InputError(source, line, field + " capsule end points", vecStr(s.a) + " / " + vecStr(s.b), "not finite");
        } else {
          if (!(s.half_extents.allFinite() && (s.half_extents.array() > 0).all()))
            throw InputError(source, line, field + " box half extents", vecStr(s.half_extents), "must be positive and finite");
          if (!finiteIso(s.pose))
            throw InputError(source, line, field + " box pose", "", "not finite");
        }
      },
      body.shape);
}

}  // namespace

Model ModelBuilder::build() const {
  const std::string& src = source_;
  if (links_.empty()) throw InputError(src, 0, "robot", name_, "the model has no links");
  if (links_.size() > kMaxLinks)
    throw InputError(src, lines_[kMaxLinks], "robot", std::to_string(links_.size()) + " links",
                     "more than the " + std::to_string(kMaxLinks) + " links a model may have (docs/reliability.md)");

  // Names and the root.
  std::map<std::string, size_t> by_name;
  std::map<std::string, size_t> joint_by_name;
  int root = -1;
  for (size_t i = 0; i < links_.size(); ++i) {
    const Link& l = links_[i];
    if (l.name.empty()) throw InputError(src, lines_[i], "link", "", "a link has an empty name");
    auto [it, inserted] = by_name.emplace(l.name, i);
    if (!inserted) {
      const Link& other = links_[it->second];
      if (!l.parent_name.empty() && !other.parent_name.empty())
        throw InputError(src, lines_[i], "link '" + l.name + "'", l.name,
                         "link has two parents: joint '" + other.joint.name + "' (parent '" +
                             other.parent_name + "') and joint '" + l.joint.name + "' (parent '" +
                             l.parent_name + "')");
      throw InputError(src, lines_[i], "link '" + l.name + "'", l.name, "link is defined twice");
    }
    if (l.parent_name.empty()) {
      if (root >= 0)
        throw InputError(src, lines_[i], "link '" + l.name + "'", l.name,
                         "two root links (links without a parent): '" + links_[static_cast<size_t>(root)].name +
                             "' and '" + l.name + "'");
      root = static_cast<int>(i);
    } else {
      if (l.joint.name.empty())
        throw InputError(src, lines_[i], "link '" + l.name + "' joint", "", "the joint has an empty name");
      auto [jt, jinserted] = joint_by_name.emplace(l.joint.name, i);
      if (!jinserted)
        throw InputError(src, lines_[i], "joint '" + l.joint.name + "'", l.joint.name, "joint name is used twice");
    }
  }
  for (size_t i = 0; i < links_.size(); ++i) {
    const Link& l = links_[i];
    if (!l.parent_name.empty() && !by_name.count(l.parent_name))
      throw InputError(src, lines_[i], "joint '" + l.joint.name + "' parent", l.parent_name,
                       "no link with this name (missing parent)");
  }
  if (root < 0)
    throw InputError(src, 0, "robot", name_, "no root link: every link has a parent (the joints form a cycle)");

  // Depth-first order from the root; children in the order they were added.
  std::vector<std::vector<size_t>> children(links_.size());
  for (size_t i = 0; i < links_.size(); ++i)
    if (!links_[i].parent_name.empty()) children[by_name.at(links_[i].parent_name)].push_back(i);
  std::vector<size_t> order;
  order.reserve(links_.size());
  std::vector<size_t> stack{static_cast<size_t>(root)};
  while (!stack.empty()) {
    size_t i = stack.back();
    stack.pop_back();
    order.push_back(i);
    for (auto it = children[i].rbegin(); it != children[i].rend(); ++it) stack.push_back(*it);
  }
  if (order.size() != links_.size()) {
    for (size_t i = 0; i < links_.size(); ++i)
      if (std::find(order.begin(), order.end(), i) == order.end())
        throw InputError(src, lines_[i], "link '" + links_[i].name + "'", links_[i].name,
                         "link is not connected to the root '" + links_[static_cast<size_t>(root)].name +
                             "' (its joints form a cycle)");
  }

  Model m;
  m.name_ = name_;
  m.source_ = source_;
  m.base_ = base_;
  m.warnings_ = warnings_;
  m.links_.reserve(order.size());
  std::vector<int> line_of;
  for (size_t i : order) {
    m.links_.push_back(links_[i]);
    line_of.push_back(lines_[i]);
  }
  const int nl = m.numLinks();
  for (int i = 0; i < nl; ++i) {
    Link& l = m.links_[static_cast<size_t>(i)];
    l.parent = l.parent_name.empty() ? -1 : m.linkIndex(l.parent_name);
    if (l.parent < 0) {
      l.joint = Joint{};
      l.joint.name = "";
    }
  }

  // Per-joint checks.
  auto findJoint = [&](const std::string& jname) -> Link* {
    for (auto& l : m.links_)
      if (l.parent >= 0 && l.joint.name == jname) return &l;
    return nullptr;
  };
  for (int i = 0; i < nl; ++i) {
    Link& l = m.links_[static_cast<size_t>(i)];
    const int line = line_of[static_cast<size_t>(i)];
    if (l.parent < 0) continue;
    Joint& j = l.joint;
    const std::string jf = "joint '" + j.name + "'";
    if (!finiteIso(j.origin)) throw InputError(src, line, jf + " origin", "", "origin is not finite");
    if (!finiteIso(j.tip)) throw InputError(src, line, jf + " tip", "", "tip transform is not finite");
    if (j.type != JointType::Fixed) {
      const double n = j.axis.norm();
      if (!(std::isfinite(n) && n > 1e-12))
        throw InputError(src, line, jf + " axis", vecStr(j.axis), "axis must be a non-zero finite vector");
      j.axis /= n;
      const JointLimits& lim = j.limits;
      if (lim.has_position) {
        if (!std::isfinite(lim.lower) || !std::isfinite(lim.upper))
          throw InputError(src, line, jf + " limit", fmt(lim.lower) + " " + fmt(lim.upper), "position limits must be finite");
        if (lim.lower > lim.upper)
          throw InputError(src, line, jf + " limit", fmt(lim.lower) + " > " + fmt(lim.upper), "lower limit above upper limit");
      }
      if (std::isnan(lim.velocity) || lim.velocity <= 0)
        throw InputError(src, line, jf + " limit velocity", fmt(lim.velocity), "velocity limit must be positive");
      if (std::isnan(lim.acceleration) || lim.acceleration <= 0)
        throw InputError(src, line, jf + " acceleration limit", fmt(lim.acceleration), "acceleration limit must be positive");
      if (std::isnan(lim.effort) || lim.effort < 0)
        throw InputError(src, line, jf + " limit effort", fmt(lim.effort), "effort limit must be non-negative");
      if (!std::isfinite(j.multiplier) || !std::isfinite(j.offset))
        throw InputError(src, line, jf + " mimic", fmt(j.multiplier) + " " + fmt(j.offset), "not finite");
    }
    if (!j.mimic.empty()) {
      Link* master = findJoint(j.mimic);
      if (!master) throw InputError(src, line, jf + " mimic joint", j.mimic, "no joint with this name");
      if (!master->joint.mimic.empty())
        throw InputError(src, line, jf + " mimic joint", j.mimic, "a mimic joint cannot follow another mimic joint");
    }
    const Inertial& in = l.inertial;
    if (!std::isfinite(in.mass) || in.mass < 0)
      throw InputError(src, line, "link '" + l.name + "' inertial mass", fmt(in.mass), "mass must be non-negative and finite");
    if (!in.com.allFinite() || !in.inertia.allFinite())
      throw InputError(src, line, "link '" + l.name + "' inertial", "", "centre of mass or inertia is not finite");
  }
  for (int i = 0; i < nl; ++i)
    for (const auto& b : m.links_[static_cast<size_t>(i)].bodies)
      checkShape(src, line_of[static_cast<size_t>(i)], m.links_[static_cast<size_t>(i)].name, b);

  // Acceleration limits from set-up.
  for (const auto& [jname, limit] : acc_limits_) {
    Link* l = findJoint(jname);
    if (!l) throw InputError(src, 0, "acceleration_limits", jname, "no joint with this name");
    if (!(limit > 0)) throw InputError(src, 0, "acceleration_limits " + jname, fmt(limit), "must be positive");
    l->joint.limits.acceleration = limit;
  }
  for (const auto& [jname, limit] : jerk_limits_) {
    Link* l = findJoint(jname);
    if (!l) throw InputError(src, 0, "jerk_limits", jname, "no joint with this name");
    if (!(limit > 0)) throw InputError(src, 0, "jerk_limits " + jname, fmt(limit), "must be positive");
    l->joint.limits.jerk = limit;
  }

  // Locked joints become fixed; their mimics too.
  for (const auto& [jname, value] : locks_) {
    Link* l = findJoint(jname);
    if (!l) throw InputError(src, 0, "locked_joints", jname, "no joint with this name");
    Joint& j = l->joint;
    if (j.type == JointType::Fixed) throw InputError(src, 0, "locked_joints", jname, "joint is already fixed");
    if (!std::isfinite(value) || (j.limits.has_position && (value < j.limits.lower || value > j.limits.upper)))
      throw InputError(src, 0, "locked_joints " + jname, fmt(value), "lock value outside the joint's limits [" +
                                                                          fmt(j.limits.lower) + ", " + fmt(j.limits.upper) + "]");
    auto lock = [](Joint& jj, double v) {
      jj.origin = detail::jointTransform(jj, v);
      jj.tip = Eigen::Isometry3d::Identity();
      jj.note = std::string("locked ") + jointTypeName(jj.type) + " at " + fmt(v);
      jj.type = JointType::Fixed;
      jj.mimic.clear();
    };
    for (auto& other : m.links_)
      if (other.parent >= 0 && other.joint.mimic == jname)
        lock(other.joint, other.joint.multiplier * value + other.joint.offset);
    lock(j, value);
  }

  // Dofs in link order; mimic joints take their master's dof.
  m.dof_ = 0;
  for (auto& l : m.links_) {
    l.joint.dof = -1;
    if (l.parent >= 0 && l.joint.type != JointType::Fixed && l.joint.mimic.empty()) {
      l.joint.dof = m.dof_++;
      l.joint.multiplier = 1.0;
      l.joint.offset = 0.0;
    }
  }
  for (auto& l : m.links_) {
    if (l.parent >= 0 && l.joint.type != JointType::Fixed && !l.joint.mimic.empty()) {
      Link* master = findJoint(l.joint.mimic);
      if (master->joint.dof < 0) {
        // Master is fixed: the mimic joint sits at its offset.
        const double v = l.joint.offset;
        l.joint.origin = detail::jointTransform(l.joint, v);
        l.joint.tip = Eigen::Isometry3d::Identity();
        l.joint.note = "mimics fixed joint '" + l.joint.mimic + "', fixed at " + fmt(v);
        l.joint.type = JointType::Fixed;
      } else {
        l.joint.dof = master->joint.dof;
      }
    }
  }

  const int n = m.dof_;
  m.dof_link_.assign(static_cast<size_t>(n), -1);
  m.dof_names_.assign(static_cast<size_t>(n), "");
  m.lower_.resize(n);
  m.upper_.resize(n);
  m.velocity_.resize(n);
  m.acceleration_.resize(n);
  m.effort_.resize(n);
  m.jerk_.resize(n);
  m.has_position_.assign(static_cast<size_t>(n), 0);
  for (int i = 0; i < nl; ++i) {
    const Link& l = m.links_[static_cast<size_t>(i)];
    if (l.joint.dof >= 0 && l.joint.mimic.empty()) {
      const int d = l.joint.dof;
      m.dof_link_[static_cast<size_t>(d)] = i;
      m.dof_names_[static_cast<size_t>(d)] = l.joint.name;
      const JointLimits& lim = l.joint.limits;
      m.has_position_[static_cast<size_t>(d)] = lim.has_position ? 1 : 0;
      m.lower_[d] = lim.has_position ? lim.lower : -std::numeric_limits<double>::infinity();
      m.upper_[d] = lim.has_position ? lim.upper : std::numeric_limits<double>::infinity();
      m.velocity_[d] = lim.velocity;
      m.acceleration_[d] = lim.acceleration;
      m.effort_[d] = lim.effort;
      m.jerk_[d] = lim.jerk;
    }
  }

  // Shortcuts for the kinematics. A fixed joint's origin and tip are merged.
  for (auto& l : m.links_) {
    Joint& j = l.joint;
    if (j.type == JointType::Fixed) {
      j.origin = j.origin * j.tip;
      j.tip = Eigen::Isometry3d::Identity();
    }
    j.shortcut = JointShortcut{};
    j.shortcut.tip_identity = j.tip.matrix().isIdentity(0.0);
    for (int k = 0; k < 3; ++k) {
      const double c = j.axis[k];
      if ((c == 1.0 || c == -1.0) && j.axis[(k + 1) % 3] == 0.0 && j.axis[(k + 2) % 3] == 0.0) {
        j.shortcut.axis = k;
        j.shortcut.sign = c;
      }
    }
  }

  // Support lists.
  m.support_offset_.assign(static_cast<size_t>(nl) + 1, 0);
  m.support_data_.clear();
  m.support_joints_.clear();
  for (int i = 0; i < nl; ++i) {
    std::vector<int> chain;
    for (int l = i; l >= 0; l = m.links_[static_cast<size_t>(l)].parent)
      if (m.links_[static_cast<size_t>(l)].joint.dof >= 0) chain.push_back(l);
    std::reverse(chain.begin(), chain.end());
    m.support_data_.insert(m.support_data_.end(), chain.begin(), chain.end());
    for (int l : chain) {
      const Joint& j = m.links_[static_cast<size_t>(l)].joint;
      m.support_joints_.push_back({l, j.dof, j.multiplier, j.type == JointType::Revolute});
    }
    m.support_offset_[static_cast<size_t>(i) + 1] = static_cast<int>(m.support_data_.size());
  }

  // Flange: named, or follow single children down from the last moving joint.
  if (!flange_.empty()) {
    m.flange_ = m.linkIndex(flange_);
    if (m.flange_ < 0) throw InputError(src, 0, "flange", flange_, "no link with this name");
  } else {
    int f = n > 0 ? m.dof_link_[static_cast<size_t>(n - 1)] : 0;
    for (;;) {
      int only = -1, count = 0;
      for (int i = 0; i < nl; ++i)
        if (m.links_[static_cast<size_t>(i)].parent == f) {
          only = i;
          ++count;
        }
      if (count != 1) break;
      f = only;
    }
    m.flange_ = f;
  }

  // Home configuration.
  if (has_home_) {
    if (home_.size() != n)
      throw InputError(src, 0, "home", std::to_string(home_.size()) + " values",
                       "expected " + std::to_string(n) + " values (one per dof)");
    for (int d = 0; d < n; ++d) {
      if (!std::isfinite(home_[d]) || home_[d] < m.lower_[d] || home_[d] > m.upper_[d])
        throw InputError(src, 0, "home[" + std::to_string(d) + "] (" + m.dof_names_[static_cast<size_t>(d)] + ")",
                         fmt(home_[d]), "outside the joint's limits [" + fmt(m.lower_[d]) + ", " + fmt(m.upper_[d]) + "]");
    }
    m.home_ = home_;
  } else {
    m.home_ = Eigen::VectorXd::Zero(n);
    for (int d = 0; d < n; ++d)
      if (0.0 < m.lower_[d] || 0.0 > m.upper_[d]) m.home_[d] = 0.5 * (m.lower_[d] + m.upper_[d]);
    for (const auto& [jname, value] : home_by_joint_) {
      const int d = m.dofIndex(jname);
      if (d < 0) throw InputError(src, 0, "home", jname, "no moving joint with this name");
      if (!std::isfinite(value) || value < m.lower_[d] || value > m.upper_[d])
        throw InputError(src, 0, "home." + jname, fmt(value),
                         "outside the joint's limits [" + fmt(m.lower_[d]) + ", " + fmt(m.upper_[d]) + "]");
      m.home_[d] = value;
    }
  }
  if (!finiteIso(m.base_)) throw InputError(src, 0, "base", "", "base pose is not finite");
  for (const auto& d : disabled_)
    for (const std::string& l : {d.link_a, d.link_b})
      if (m.linkIndex(l) < 0) throw InputError(src, 0, "disable_collisions", l, "no link with this name");
  m.disabled_ = disabled_;

  // Body names unique across the model.
  m.num_bodies_ = 0;
  for (auto& l : m.links_) {
    for (size_t k = 0; k < l.bodies.size(); ++k) {
      if (l.bodies[k].name.empty()) l.bodies[k].name = l.name + "/" + std::to_string(k);
      ++m.num_bodies_;
    }
  }
  if (const std::string w = robotSizeWarning(m); !w.empty()) m.warnings_.push_back(w);
  return m;
}

std::string robotSizeWarning(const Model& m) {
  const double reach = m.reach();
  if (reach <= kMaxPlausibleReach) return "";
  return "the robot reaches up to " + formatSignificant(reach, 3) +
         " m from its base (its joint offsets added up), where industrial arms reach at most about 3.5 m: a model in "
         "millimetres read as metres?";
}

}  // namespace riskspace
