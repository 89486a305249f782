#include "riskspace/risk.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/shapes.hpp"

namespace riskspace {

using Eigen::Vector3d;

const char* riskShapingName(RiskShaping shaping) { return enumName(shaping); }

Shaped shapeRisk(RiskShaping shaping, double r) {
  switch (shaping) {
    case RiskShaping::Cubic: return {r * r * r, 3 * r * r, 6 * r};
    case RiskShaping::PaperCubic: return {r * r * r / 3, r * r, 2 * r};
    case RiskShaping::Quartic: return {r * r * r * r, 4 * r * r * r, 12 * r * r};
  }
  return {0, 0, 0};
}

const char* pairKindName(PairKind kind) { return enumName(kind); }

const char* riskStatusName(RiskStatus status) { return enumName(status); }

namespace {

// A shape in its own frame, as a WorldShape at the identity (hull pointer set by the caller).
WorldShape localShape(const Shape& shape) { return WorldShape::placed(shape, Eigen::Isometry3d::Identity()); }

const Convex* hullOf(const Shape& shape) { return std::holds_alternative<Convex>(shape) ? &std::get<Convex>(shape) : nullptr; }

WorldShape transformed(const WorldShape& l, const Eigen::Isometry3d& T, const Convex* hull) {
  WorldShape w = l;
  w.a = T * l.a;
  switch (l.kind) {
    case ShapeKind::Point:
    case ShapeKind::Sphere: w.b = w.a; break;
    case ShapeKind::Capsule: w.b = T * l.b; break;
    case ShapeKind::Box:
      w.b = w.a;
      w.R = T.linear() * l.R;
      break;
    case ShapeKind::Convex:
      w.b = w.a;
      w.R = T.linear() * l.R;
      w.hull = hull;
      break;
  }
  return w;
}

// Closest configuration to 0 inside the limits.
Eigen::VectorXd zeroPose(const Model& m) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.dof());
  return q.cwiseMax(m.lowerLimits()).cwiseMin(m.upperLimits());
}

}  // namespace

WorldShape robotWorldShape(const RiskSpace& space, const KinematicsWorkspace& kin, int body) {
  const RobotBody& b = space.robotBodies()[static_cast<size_t>(body)];
  return transformed(b.local, kin.links[static_cast<size_t>(b.link)].pose, space.robotHull(body));
}

WorldShape environmentWorldShape(const RiskSpace& space, const SceneState& scene, int body) {
  const EnvironmentBody& eb = space.scene().bodies[static_cast<size_t>(body)];
  const BodyMotion& m = scene.bodies[static_cast<size_t>(body)];
  if (m.free_ends) {
    if (std::holds_alternative<Capsule>(eb.shape))
      return WorldShape::capsule(m.p0, m.p1, std::get<Capsule>(eb.shape).radius + m.radius_offset);
    if (std::holds_alternative<Sphere>(eb.shape)) return WorldShape::sphere(m.p0, std::get<Sphere>(eb.shape).radius + m.radius_offset);
    if (std::holds_alternative<Point>(eb.shape)) return WorldShape::point(m.p0);
  }
  return transformed(localShape(eb.shape), m.pose, space.environmentHull(body));
}

// ---- construction ---------------------------------------------------------------------------------------

RiskSpace::RiskSpace(const Model& model, const Scene& scene, const RiskOptions& options)
    : model_(model), scene_(scene), layout_(scene.layout()), options_(options) {
  const std::string src = "risk options";
  if (!(options_.cartesian_buffer > 0) || !std::isfinite(options_.cartesian_buffer))
    throw InputError(src, 0, "cartesian_buffer", formatNumber(options_.cartesian_buffer), "must be positive");
  if (!(options_.self_buffer > 0) || !std::isfinite(options_.self_buffer))
    throw InputError(src, 0, "self_buffer", formatNumber(options_.self_buffer), "must be positive");
  if (!(options_.joint_buffer > 0) || !std::isfinite(options_.joint_buffer))
    throw InputError(src, 0, "joint_buffer", formatNumber(options_.joint_buffer), "must be positive");
  if (!(options_.min_core_distance > 0))
    throw InputError(src, 0, "min_core_distance", formatNumber(options_.min_core_distance), "must be positive");
  for (const auto& [a, b] : options_.excluded) {
    for (const std::string& name : {a, b})
      if (model_.linkIndex(name) < 0 && scene_.bodyIndex(name) < 0)
        throw InputError(src, 0, "excluded", name, "neither a link of the robot nor an environment body");
  }
  for (size_t i = 0; i < scene_.bodies.size(); ++i) {
    const auto& eb = scene_.bodies[i];
    if (!(eb.buffer >= 0) || !std::isfinite(eb.buffer))
      throw InputError("scene", 0, "body '" + eb.name + "' buffer", formatNumber(eb.buffer), "must be positive (0: the risk options' cartesian_buffer)");
    if (eb.name.empty()) throw InputError("scene", 0, "body " + std::to_string(i), "", "an environment body needs a name");
    if (scene_.bodyIndex(eb.name) != static_cast<int>(i))
      throw InputError("scene", 0, "body '" + eb.name + "'", eb.name, "two environment bodies have this name");
  }

  // Robot bodies, flattened.
  for (int l = 0; l < model_.numLinks(); ++l)
    for (const CollisionBody& cb : model_.link(l).bodies) {
      RobotBody rb;
      rb.link = l;
      const std::string prefix = model_.link(l).name + "/";
      rb.name = cb.name.rfind(prefix, 0) == 0 ? cb.name : prefix + cb.name;
      rb.local = localShape(cb.shape);
      robot_bodies_.push_back(rb);
      robot_hulls_.push_back(hullOf(cb.shape));
    }
  for (const auto& eb : scene_.bodies) env_hulls_.push_back(hullOf(eb.shape));
  for (size_t i = 0; i < robot_bodies_.size(); ++i) robot_bodies_[i].local.hull = robot_hulls_[i];

  // Rigid groups: links joined by fixed joints move together.
  std::vector<int> group(static_cast<size_t>(model_.numLinks()));
  std::iota(group.begin(), group.end(), 0);
  for (int l = 1; l < model_.numLinks(); ++l)
    if (model_.link(l).parent >= 0 && model_.link(l).joint.dof < 0) group[static_cast<size_t>(l)] = group[static_cast<size_t>(model_.link(l).parent)];
  auto adjacent = [&](int la, int lb) {
    const int ga = group[static_cast<size_t>(la)], gb = group[static_cast<size_t>(lb)];
    if (ga == gb) return true;
    for (int l = 0; l < model_.numLinks(); ++l) {
      const int p = model_.link(l).parent;
      if (p < 0 || model_.link(l).joint.dof < 0) continue;
      const int gl = group[static_cast<size_t>(l)], gp = group[static_cast<size_t>(p)];
      if ((gl == ga && gp == gb) || (gl == gb && gp == ga)) return true;
    }
    return false;
  };
  auto excludedByOption = [&](const std::string& a, const std::string& b) {
    for (const auto& [x, y] : options_.excluded)
      if ((x == a && y == b) || (x == b && y == a)) return true;
    return false;
  };

  // Distances at the zero and home configurations, for the overlap exclusions.
  KinematicsWorkspace k0(model_), kh(model_);
  forwardKinematics(model_, k0, zeroPose(model_));
  forwardKinematics(model_, kh, model_.home());
  auto overlapAtRest = [&](const WorldShape& a0, const WorldShape& ah, const WorldShape& b0, const WorldShape& bh,
                           std::string* why) {
    const double d0 = distance(a0, b0).distance, dh = distance(ah, bh).distance;
    if (d0 < 0 || dh < 0) {
      *why = "overlap at rest (distance " + formatSignificant(d0) + " m at zero, " + formatSignificant(dh) + " m at home)";
      return true;
    }
    return false;
  };
  const int nb = static_cast<int>(robot_bodies_.size());
  std::vector<WorldShape> at_zero, at_home;
  for (int i = 0; i < nb; ++i) {
    at_zero.push_back(robotWorldShape(*this, k0, i));
    at_home.push_back(robotWorldShape(*this, kh, i));
  }

  // Environment pairs.
  for (int i = 0; i < nb; ++i) {
    const RobotBody& rb = robot_bodies_[static_cast<size_t>(i)];
    const std::string& link = model_.link(rb.link).name;
    const bool link_fixed_to_world = model_.support(rb.link).empty();
    for (int e = 0; e < static_cast<int>(scene_.bodies.size()); ++e) {
      const EnvironmentBody& eb = scene_.bodies[static_cast<size_t>(e)];
      if (excludedByOption(link, eb.name)) {
        excluded_.push_back({rb.name, eb.name, "excluded by the options"});
        continue;
      }
      if (link_fixed_to_world) {
        // No joint moves this body: its risk row would be zero, and the pair would only hold the
        // controller in the boundary layer. (Simulations still measure its distance.)
        excluded_.push_back({rb.name, eb.name, "the robot body is fixed to the world: no joint can act on this risk"});
        continue;
      }
      if (eb.fixed) {
        const WorldShape es = transformed(localShape(eb.shape), eb.pose, env_hulls_[static_cast<size_t>(e)]);
        std::string why;
        if (options_.exclude_overlapping && overlapAtRest(at_zero[static_cast<size_t>(i)], at_home[static_cast<size_t>(i)], es, es, &why)) {
          excluded_.push_back({rb.name, eb.name, why});
          continue;
        }
      }
      RiskPair p;
      p.kind = PairKind::Environment;
      p.body_a = i;
      p.body_b = e;
      p.buffer = eb.buffer > 0 ? eb.buffer : options_.cartesian_buffer;
      p.name = rb.name + " | " + eb.name;
      pairs_.push_back(p);
    }
  }
  // Self pairs.
  if (options_.self_collision) {
    for (int i = 0; i < nb; ++i)
      for (int j = i + 1; j < nb; ++j) {
        const RobotBody &a = robot_bodies_[static_cast<size_t>(i)], &b = robot_bodies_[static_cast<size_t>(j)];
        const std::string &la = model_.link(a.link).name, &lb = model_.link(b.link).name;
        if (adjacent(a.link, b.link)) continue;  // not reported: by construction (the paper's Eq. 1)
        if (model_.collisionDisabled(la, lb)) {
          std::string why;
          for (const auto& d : model_.disabledCollisions())
            if ((d.link_a == la && d.link_b == lb) || (d.link_a == lb && d.link_b == la)) why = d.reason;
          excluded_.push_back({a.name, b.name, "disabled by the robot description" + (why.empty() ? "" : ": " + why)});
          continue;
        }
        if (excludedByOption(la, lb)) {
          excluded_.push_back({a.name, b.name, "excluded by the options"});
          continue;
        }
        std::string why;
        if (options_.exclude_overlapping &&
            overlapAtRest(at_zero[static_cast<size_t>(i)], at_home[static_cast<size_t>(i)], at_zero[static_cast<size_t>(j)],
                          at_home[static_cast<size_t>(j)], &why)) {
          excluded_.push_back({a.name, b.name, why});
          continue;
        }
        RiskPair p;
        p.kind = PairKind::Self;
        p.body_a = i;
        p.body_b = j;
        p.buffer = options_.self_buffer;
        p.name = a.name + " | " + b.name;
        pairs_.push_back(p);
      }
  }
  // Joint limits: two entries per dof with position limits.
  if (options_.joint_limits) {
    for (int d = 0; d < model_.dof(); ++d) {
      if (!model_.hasPositionLimits(d)) continue;
      for (PairKind k : {PairKind::JointUpper, PairKind::JointLower}) {
        RiskPair p;
        p.kind = k;
        p.dof = d;
        p.buffer = options_.joint_buffer;
        p.name = model_.dofNames()[static_cast<size_t>(d)] + (k == PairKind::JointUpper ? " upper limit" : " lower limit");
        pairs_.push_back(p);
      }
    }
  }
}

// ---- evaluation ------------------------------------------------------------------------------------------

RiskWorkspace::RiskWorkspace(const RiskSpace& space)
    : kinematics(space.model()),
      robot_shapes(space.robotBodies().size()),
      env_shapes(space.scene().bodies.size()),
      pairs(space.pairs().size()),
      active(space.pairs().size()),
      r(space.pairs().size()),
      r_plus(space.pairs().size()),
      rdot_plus(space.pairs().size()),
      rdot_env(space.pairs().size()),
      h(space.pairs().size()),
      h_fixed(space.pairs().size()),
      J(space.pairs().size(), space.model().dof()),
      J_r(space.pairs().size(), space.model().dof()),
      jac_a(3, space.model().dof()),
      jac_b(3, space.model().dof()) {
  robot_centers.resize(robot_shapes.size());
  robot_radii.resize(robot_shapes.size());
  env_centers.resize(env_shapes.size());
  env_radii.resize(env_shapes.size());
}

namespace {

// Velocity and acceleration (at q̈ = 0 for the robot) of the point of body B at `x` (segment fraction s).
struct PointMotion {
  Vector3d v, a;
};

PointMotion environmentPointMotion(const BodyMotion& m, const Vector3d& x, double s) {
  if (m.free_ends) return {(1 - s) * m.v0 + s * m.v1, (1 - s) * m.a0 + s * m.a1};
  const Vector3d r = x - m.pose.translation();
  return {m.v + m.w.cross(r), m.a + m.dw.cross(r) + m.w.cross(m.w.cross(r))};
}

// Time derivative of a body's segment vector (b - a).
Vector3d environmentSegmentRate(const BodyMotion& m, const Vector3d& seg) {
  return m.free_ends ? Vector3d(m.v1 - m.v0) : Vector3d(m.w.cross(seg));
}

bool pointOrSegment(ShapeKind k) {
  return k == ShapeKind::Point || k == ShapeKind::Sphere || k == ShapeKind::Capsule;
}

void clearActive(RiskWorkspace& ws) {
  ws.m = 0;
  for (auto& p : ws.pairs) {
    p.active = false;
    p.evaluated = false;
    p.hidden = false;
    p.r = 0;
  }
}

}  // namespace

RiskStatus evaluateRisk(const RiskSpace& space, RiskWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd, const SceneState& scene) {
  const Model& model = space.model();
  const RiskOptions& opt = space.options();
  const int n = model.dof();
  constexpr double inf = std::numeric_limits<double>::infinity();
  ws.min_evaluated_distance = ws.min_evaluated_self_distance = ws.min_joint_margin = inf;
  ws.evaluated_pairs = 0;
  if (scene.layout != space.sceneLayout() || scene.bodies.size() != ws.env_shapes.size()) {
    clearActive(ws);
    return ws.status = RiskStatus::SceneMismatch;
  }
  if (!q.allFinite() || !qd.allFinite()) {
    clearActive(ws);
    return ws.status = RiskStatus::NonFiniteState;
  }
  if (!scene.allFinite()) {
    clearActive(ws);
    return ws.status = RiskStatus::NonFiniteScene;
  }
  forwardKinematics(model, ws.kinematics, q, qd);
  const KinematicsWorkspace& kin = ws.kinematics;

  // World placements and bounding spheres.
  for (size_t i = 0; i < ws.robot_shapes.size(); ++i) {
    ws.robot_shapes[i] = robotWorldShape(space, kin, static_cast<int>(i));
    ws.robot_radii[i] = boundingSphere(ws.robot_shapes[i], &ws.robot_centers[i]);
  }
  for (size_t e = 0; e < ws.env_shapes.size(); ++e) {
    ws.env_shapes[e] = environmentWorldShape(space, scene, static_cast<int>(e));
    ws.env_radii[e] = boundingSphere(ws.env_shapes[e], &ws.env_centers[e]);
  }
  for (int d = 0; d < n; ++d)
    if (model.hasPositionLimits(d))
      ws.min_joint_margin = std::min({ws.min_joint_margin, model.upperLimits()[d] - q[d], q[d] - model.lowerLimits()[d]});

  int m = 0;
  const auto& pairs = space.pairs();
  for (size_t k = 0; k < pairs.size(); ++k) {
    const RiskPair& p = pairs[k];
    PairState& ps = ws.pairs[k];
    ps.active = false;
    ps.hidden = false;
    ps.r = 0.0;
    const double db = p.buffer, inv_db = 1.0 / db;
    Eigen::Ref<Eigen::RowVectorXd> Jr_row = ws.J_r.row(m);
    double rdot = 0.0, rdot_env = 0.0, h_fixed_r = 0.0, h_exact_r = 0.0;

    if (p.kind == PairKind::JointUpper || p.kind == PairKind::JointLower) {
      const bool upper = p.kind == PairKind::JointUpper;
      ps.evaluated = true;
      ps.distance = upper ? model.upperLimits()[p.dof] - q[p.dof] : q[p.dof] - model.lowerLimits()[p.dof];
      if (ps.distance >= db) continue;
      // d = q_max - q (upper) or q - q_min (lower): ∂r/∂q = ±e_j / d̄, and h_r = 0 (Eq. 9; erratum to Eq. 11).
      const double sign = upper ? 1.0 : -1.0;
      Jr_row.setZero();
      Jr_row[p.dof] = sign / db;
      rdot = sign * qd[p.dof] / db;
    } else {
      const bool self = p.kind == PairKind::Self;
      if (!self && !scene.bodies[static_cast<size_t>(p.body_b)].visible) {
        ps.evaluated = false;
        ps.hidden = true;
        ps.distance = inf;
        continue;
      }
      const WorldShape& A = ws.robot_shapes[static_cast<size_t>(p.body_a)];
      const WorldShape& B = self ? ws.robot_shapes[static_cast<size_t>(p.body_b)] : ws.env_shapes[static_cast<size_t>(p.body_b)];
      const Vector3d& cb_center = self ? ws.robot_centers[static_cast<size_t>(p.body_b)] : ws.env_centers[static_cast<size_t>(p.body_b)];
      const double cb_radius = self ? ws.robot_radii[static_cast<size_t>(p.body_b)] : ws.env_radii[static_cast<size_t>(p.body_b)];
      // Broad phase: bounding spheres farther apart than the buffer cannot be active (compared squared).
      const double reach = db + ws.robot_radii[static_cast<size_t>(p.body_a)] + cb_radius;
      const double center2 = (ws.robot_centers[static_cast<size_t>(p.body_a)] - cb_center).squaredNorm();
      if (center2 >= reach * reach) {
        ps.evaluated = false;
        ps.distance = db;  // proven: d >= d̄
        continue;
      }
      ps.evaluated = true;
      ++ws.evaluated_pairs;
      distance(A, B, &ps.geometry);
      const DistanceResult& g = ps.geometry;
      ps.distance = g.distance;
      if (self) ws.min_evaluated_self_distance = std::min(ws.min_evaluated_self_distance, g.distance);
      else ws.min_evaluated_distance = std::min(ws.min_evaluated_distance, g.distance);
      if (g.distance >= db) continue;

      const Vector3d& nrm = g.normal;
      const int la = space.robotBodies()[static_cast<size_t>(p.body_a)].link;
      // J_r row = −(1/d̄) nᵀ (j_B − j_A)  (Eq. 8), one projected point Jacobian per robot side.
      Jr_row.setZero();
      addProjectedPointJacobian(model, kin, la, g.core_a, nrm, inv_db, Jr_row);
      const Vector3d va = pointVelocity(kin, la, g.core_a);
      const Vector3d aa = pointBiasAcceleration(kin, la, g.core_a);
      Vector3d vb, ab;
      int lb = -1;
      if (self) {
        lb = space.robotBodies()[static_cast<size_t>(p.body_b)].link;
        addProjectedPointJacobian(model, kin, lb, g.core_b, nrm, -inv_db, Jr_row);
        vb = pointVelocity(kin, lb, g.core_b);
        ab = pointBiasAcceleration(kin, lb, g.core_b);
      } else {
        const PointMotion pm = environmentPointMotion(scene.bodies[static_cast<size_t>(p.body_b)], g.core_b, g.param_b);
        vb = pm.v;
        ab = pm.a;
        rdot_env = -nrm.dot(vb) * inv_db;
      }
      // Eq. 8 and Eq. 11 (as corrected): ρ is the core distance; the curvature term is the normal's
      // rotation about the cores, dropped when the cores overlap (the normal is then a separating axis).
      const Vector3d dv = vb - va;
      rdot = -nrm.dot(dv) * inv_db;
      const double rho = g.core_distance;
      const Vector3d dv_t = dv - nrm * nrm.dot(dv);
      const double curvature = rho > 0 ? dv_t.squaredNorm() / std::max(rho, opt.min_core_distance) : 0.0;
      h_fixed_r = -(nrm.dot(ab - aa) + curvature) * inv_db;
      h_exact_r = h_fixed_r;
      // Exact bias: the closest points slide along segment cores (docs/math.md §3).
      if (opt.bias == RiskBias::Exact && pointOrSegment(A.kind) && pointOrSegment(B.kind) && rho > opt.min_core_distance) {
        const Vector3d U = A.kind == ShapeKind::Capsule ? Vector3d(A.b - A.a) : Vector3d::Zero();
        const Vector3d V = B.kind == ShapeKind::Capsule ? Vector3d(B.b - B.a) : Vector3d::Zero();
        const Vector3d Udot = kin.links[static_cast<size_t>(la)].omega.cross(U);
        const Vector3d Vdot = self ? Vector3d(kin.links[static_cast<size_t>(lb)].omega.cross(V))
                                   : environmentSegmentRate(scene.bodies[static_cast<size_t>(p.body_b)], V);
        const double uu = U.squaredNorm(), vv = V.squaredNorm(), uv = U.dot(V);
        const bool s_free = uu > 0 && g.param_a > 0 && g.param_a < 1;
        const bool t_free = vv > 0 && g.param_b > 0 && g.param_b < 1;
        const Vector3d w = g.core_b - g.core_a;
        const double gs = dv.dot(U) + w.dot(Udot), gt = dv.dot(V) + w.dot(Vdot);
        double sdot = 0, tdot = 0;
        bool ok = true;
        if (s_free && t_free) {
          // [-uu, uv; -uv, vv] [ṡ; ṫ] = [-gs; -gt]
          const double det = -uu * vv + uv * uv;
          if (std::abs(det) > 1e-10 * uu * vv) {
            sdot = (-gs * vv - uv * (-gt)) / det;
            tdot = (-uu * (-gt) + uv * (-gs)) / det;
          } else {
            ok = false;  // parallel: the closest points are not unique
          }
        } else if (s_free) {
          sdot = gs / uu;
        } else if (t_free) {
          tdot = -gt / vv;
        }
        if (ok) {
          const Vector3d sigma = -U * sdot + V * tdot;
          const double extra = sigma.dot(dv) / rho + nrm.dot(-Udot * sdot + Vdot * tdot);
          h_exact_r = h_fixed_r - extra * inv_db;
        }
      }
    }
    // Active: through φ (Eq. 3, 6, 7, 10).
    ps.active = true;
    ps.r = (db - ps.distance) / db;
    const Shaped sh = shapeRisk(opt.shaping, ps.r);
    ws.active[static_cast<size_t>(m)] = static_cast<int>(k);
    ws.r[m] = ps.r;
    ws.r_plus[m] = sh.phi;
    ws.J.row(m).noalias() = sh.dphi * Jr_row;
    ws.rdot_plus[m] = sh.dphi * rdot;
    ws.rdot_env[m] = sh.dphi * rdot_env;
    ws.h_fixed[m] = sh.ddphi * rdot * rdot + sh.dphi * h_fixed_r;
    ws.h[m] = sh.ddphi * rdot * rdot + sh.dphi * (opt.bias == RiskBias::Exact ? h_exact_r : h_fixed_r);
    ++m;
  }
  ws.m = m;
  return ws.status = RiskStatus::Ok;
}

}  // namespace riskspace
