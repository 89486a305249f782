#include "riskspace/avoidance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/geometry.hpp"
#include "riskspace/kinematics.hpp"

namespace riskspace {

const char* avoidanceKindName(AvoidanceKind kind) { return enumName(kind); }

const char* commandKindName(CommandKind kind) { return enumName(kind); }

RobotState::RobotState(int dof) : q(Eigen::VectorXd::Zero(dof)), qd(Eigen::VectorXd::Zero(dof)) {}

References::References(int dof)
    : q(Eigen::VectorXd::Zero(dof)), qd(Eigen::VectorXd::Zero(dof)), qdd(Eigen::VectorXd::Zero(dof)) {}

Command::Command(int dof)
    : qdd(Eigen::VectorXd::Zero(dof)),
      qd(Eigen::VectorXd::Zero(dof)),
      qdd_lo(Eigen::VectorXd::Constant(dof, -std::numeric_limits<double>::infinity())),
      qdd_hi(Eigen::VectorXd::Constant(dof, std::numeric_limits<double>::infinity())),
      qd_lo(Eigen::VectorXd::Constant(dof, -std::numeric_limits<double>::infinity())),
      qd_hi(Eigen::VectorXd::Constant(dof, std::numeric_limits<double>::infinity())) {}

const char* saturationName(Saturation saturation) { return enumName(saturation); }

namespace {

const AvoidanceConfig& checkedConfig(const Model& model, const AvoidanceConfig& c) {
  const std::string src = "controller parameters";
  if (!(c.control_rate > 0) || !std::isfinite(c.control_rate))
    throw InputError(src, 0, "control_rate", formatNumber(c.control_rate), "must be positive and finite [Hz]");
  if (!(c.velocity_gain >= 0) || !std::isfinite(c.velocity_gain))
    throw InputError(src, 0, "velocity_gain", formatNumber(c.velocity_gain), "must be non-negative and finite [1/s]");
  if (c.nominal.kind == NominalTaskParams::Kind::JointImpedance) {
    const JointImpedance& j = c.nominal.joint;
    if (j.stiffness.size() != model.dof() || j.damping.size() != model.dof())
      throw InputError(src, 0, "nominal.joint",
                       std::to_string(j.stiffness.size()) + " stiffnesses, " + std::to_string(j.damping.size()) + " dampings",
                       "the joint impedance needs one stiffness and one damping per dof (" + std::to_string(model.dof()) + ")");
    for (int i = 0; i < model.dof(); ++i)
      if (!(j.stiffness[i] >= 0) || !(j.damping[i] >= 0) || !std::isfinite(j.stiffness[i]) || !std::isfinite(j.damping[i]))
        throw InputError(src, 0, "nominal.joint[" + std::to_string(i) + "]",
                         formatNumber(j.stiffness[i]) + ", " + formatNumber(j.damping[i]),
                         "stiffness and damping must be non-negative and finite");
  }
  if (c.law == AvoidanceKind::Ssm) checkSsmParams(c.ssm, model, src);
  for (int b : c.ssm.bodies)
    if (b < 0) throw InputError(src, 0, "ssm.bodies", std::to_string(b), "not a body of the scene");
  return c;
}

}  // namespace

AvoidanceController::AvoidanceController(const Model& model, const Scene& scene, const RiskOptions& risk,
                                         const AvoidanceConfig& config)
    : config_(checkedConfig(model, config)),
      vic_(std::make_shared<const RiskSpace>(model, scene, risk), config.vic),
      tj_(vic_.sharedSpace(), config.transpose_jacobian),
      vl_(vic_.sharedSpace(), config.velocity_level),
      cartesian_(vic_.model(), config.nominal.cartesian) {
  for (int b : config_.ssm.bodies)
    if (b >= static_cast<int>(scene.bodies.size()))
      throw InputError("controller parameters", 0, "ssm.bodies", std::to_string(b), "not a body of the scene");
}

CommandKind AvoidanceController::commandKind() const noexcept {
  return config_.law == AvoidanceKind::VelocityLevel ? CommandKind::Velocity : CommandKind::Acceleration;
}

double AvoidanceController::velocityGain() const noexcept {
  return config_.velocity_gain > 0 ? config_.velocity_gain : config_.control_rate;
}

AvoidanceWorkspace::AvoidanceWorkspace(const AvoidanceController& c)
    : vic(c.virtualImpedance()),
      tj(c.transposeJacobian()),
      vl(c.velocityLevel()),
      cartesian(c.cartesianTask()),
      regions(static_cast<int>(c.space().pairs().size()), c.dof()),
      qdd_nominal(Eigen::VectorXd::Zero(c.dof())),
      Jx(3, c.dof()),
      sns_svd(static_cast<int>(c.space().pairs().size()), c.dof()),
      Jw(static_cast<Eigen::Index>(c.space().pairs().size()), c.dof()),
      y(static_cast<Eigen::Index>(c.space().pairs().size())),
      yw(static_cast<Eigen::Index>(c.space().pairs().size())),
      uty(c.dof()),
      qdd_o_w(c.dof()),
      avoid(c.dof()),
      task(c.dof()),
      held(c.dof()),
      best(c.dof()),
      ra(static_cast<Eigen::Index>(c.space().pairs().size())),
      ra_ref(static_cast<Eigen::Index>(c.space().pairs().size())),
      free(static_cast<size_t>(c.dof()), 1),
      ssm_refs(c.dof()),
      qdd_prev(Eigen::VectorXd::Zero(c.dof())) {}

bool saturateUniformly(Eigen::Ref<Eigen::VectorXd> v, const Eigen::VectorXd& limit) noexcept {
  double scale = 1.0;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (std::isfinite(limit[i]) && limit[i] > 0) scale = std::max(scale, std::abs(v[i]) / limit[i]);
  if (scale > 1.0) {
    v /= scale;
    return true;
  }
  return false;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double limitOrInf(double v) { return std::isfinite(v) && v > 0 ? v : kInf; }

// The bounds of one cycle of `dt` (Flacco, De Luca & Khatib 2012, the joint-space bounds of SNS), with the
// position limits made hard by the braking distance: the next cycle's velocity stays within
//   v_max = min(V, (q_max − q)/dt, √(2 A (q_max − q))),  v_min likewise,
// (the next position then stays inside the limit, and a joint moving at v_max can still stop at the limit
// decelerating at A), and the acceleration within
//   q̈_max = min(A, (v_max − q̇)/dt),  q̈_min = max(−A, (v_min − q̇)/dt).
// Where the state is already beyond (a joint past its limit, or faster than the window), the bound is the
// fastest way back within the acceleration limit. With a jerk limit J the braking distance includes the
// ramp to full deceleration (v²/2A + v A/2J); the jerk itself is limited after the priorities
// (limitJerk).
double brakingSpeed(double A, double J, double distance) {
  const double d = std::max(0.0, distance);
  if (!std::isfinite(J)) return std::sqrt(2.0 * A * d);
  const double c = A * A / (2.0 * J);
  return -c + std::sqrt(c * c + 2.0 * A * d);
}

void jointBounds(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, double dt, Command& out) noexcept {
  for (int j = 0; j < model.dof(); ++j) {
    const double V = limitOrInf(model.velocityLimits()[j]), A = limitOrInf(model.accelerationLimits()[j]);
    const double J = limitOrInf(model.jerkLimits()[j]);
    double vhi = V, vlo = -V;
    if (model.hasPositionLimits(j)) {
      const double up = model.upperLimits()[j] - q[j], down = q[j] - model.lowerLimits()[j];
      vhi = std::min(vhi, up / dt);
      vlo = std::max(vlo, -down / dt);
      if (std::isfinite(A)) {
        vhi = std::min(vhi, brakingSpeed(A, J, up));
        vlo = std::max(vlo, -brakingSpeed(A, J, down));
      }
      if (vlo > vhi) {  // beyond a limit and the way back is longer than one cycle: back as fast as allowed
        const double v = up < 0 ? vlo : vhi;
        vlo = vhi = v;
      }
    }
    double ahi = std::min(A, (vhi - qd[j]) / dt), alo = std::max(-A, (vlo - qd[j]) / dt);
    if (alo > ahi) {  // faster than the window allows: decelerate as hard as the limit allows
      const double a = qd[j] > vhi ? alo : ahi;
      alo = ahi = a;
    }
    out.qd_lo[j] = vlo;
    out.qd_hi[j] = vhi;
    out.qdd_lo[j] = alo;
    out.qdd_hi[j] = ahi;
  }
}

// The jerk limits, a rate limit on the command: each joint's q̈ within J·dt of the last command, inside the
// bounds of the cycle (where the two do not overlap the bounds win: a joint never passes its limit). True
// when it changed the command.
bool limitJerk(const Model& model, double dt, const Eigen::VectorXd& prev, Command& out) noexcept {
  bool changed = false;
  for (int j = 0; j < model.dof(); ++j) {
    const double J = limitOrInf(model.jerkLimits()[j]);
    if (!std::isfinite(J)) continue;
    const double lo = std::max(out.qdd_lo[j], prev[j] - J * dt), hi = std::min(out.qdd_hi[j], prev[j] + J * dt);
    if (!(lo <= hi)) continue;
    const double c = std::clamp(out.qdd[j], lo, hi);
    changed |= c != out.qdd[j];
    out.qdd[j] = c;
  }
  return changed;
}

double tolerance(double bound) { return 1e-12 * (1.0 + std::abs(bound)); }

// Clamps x into [lo, hi]; true when it changed anything.
bool clampInto(Eigen::Ref<Eigen::VectorXd> x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) noexcept {
  bool changed = false;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double c = std::clamp(x[j], lo[j], hi[j]);
    changed |= c != x[j];
    x[j] = c;
  }
  return changed;
}

// The free joint that violates the bounds most, and the bound it violates (-1: none).
int worstViolation(const Eigen::VectorXd& x, const Command& c, const std::vector<char>& free, double* bound) {
  int worst = -1;
  double amount = 0;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    if (!free[static_cast<size_t>(j)]) continue;
    const double over = x[j] - c.qdd_hi[j], under = c.qdd_lo[j] - x[j];
    if (over > tolerance(c.qdd_hi[j]) && over > amount) {
      amount = over;
      worst = static_cast<int>(j);
      *bound = c.qdd_hi[j];
    }
    if (under > tolerance(c.qdd_lo[j]) && under > amount) {
      amount = under;
      worst = static_cast<int>(j);
      *bound = c.qdd_lo[j];
    }
  }
  return worst;
}

// The largest s in [0, 1] with lo <= a + s b <= hi on the free joints (a within them), and the joint that
// limits it (-1: none), with the bound it reaches.
double largestShare(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Command& c, const std::vector<char>& free,
                    int* critical, double* bound) {
  double s = 1.0;
  *critical = -1;
  for (Eigen::Index j = 0; j < a.size(); ++j) {
    if (!free[static_cast<size_t>(j)] || b[j] == 0.0) continue;
    const double limit = b[j] > 0 ? c.qdd_hi[j] : c.qdd_lo[j];
    const double sj = std::max(0.0, (limit - a[j]) / b[j]);
    if (sj < s) {
      s = sj;
      *critical = static_cast<int>(j);
      *bound = limit;
    }
  }
  return s;
}

int protectedDirections(const ThinSvd& svd, double sigma_threshold) {
  int r = 0;
  const auto s = svd.singularValues();
  for (Eigen::Index i = 0; i < s.size(); ++i) r += s[i] >= sigma_threshold;
  return r;
}

// The virtual impedance law with the held joints fixed at ws.held and the rest free: the avoidance part a
// (ws.avoid: held joints at their values, the free ones solving the risk rows for what is left of y) and the
// nominal part b (ws.task: q̈_o of the free joints, less its component along the risk rows' directions, with
// the boundary layer: (I − V Ψ Vᵀ) q̈_o). Returns the number of singular values at or above σ_thre.
int vicParts(const AvoidanceController& ctrl, AvoidanceWorkspace& ws, int m, bool robot_rows_only = false,
             bool with_nominal = true) {
  const RiskWorkspace& risk = ws.risk();
  const VicParams& p = ctrl.config().vic;
  const int n = ctrl.dof();
  // The rows: every active pair's, or only the robot's own (self pairs and joint limits).
  int rows = 0;
  for (int i = 0; i < m; ++i) {
    if (robot_rows_only &&
        ctrl.space().pairs()[static_cast<size_t>(risk.active[static_cast<size_t>(i)])].kind == PairKind::Environment)
      continue;
    ws.Jw.row(rows) = risk.J.row(i);
    ws.yw[rows] = ws.y[i] - risk.J.row(i).dot(ws.held);
    ++rows;
  }
  for (int j = 0; j < n; ++j) {
    if (ws.free[static_cast<size_t>(j)]) {
      ws.qdd_o_w[j] = with_nominal ? ws.qdd_nominal[j] : 0.0;
    } else {
      ws.Jw.col(j).head(rows).setZero();
      ws.qdd_o_w[j] = 0.0;
    }
  }
  ws.sns_svd.compute(ws.Jw, rows);
  ws.sns_svd.applyUt(ws.yw, ws.uty);
  const auto V = ws.sns_svd.V();
  const auto sigma = ws.sns_svd.singularValues();
  ws.avoid.setZero();
  ws.task = ws.qdd_o_w;
  for (int i = 0; i < ws.sns_svd.rank(); ++i) {
    const LayerValue lv = boundaryLayer(p.layer, sigma[i], p.sigma_threshold);
    ws.avoid += V.col(i) * (lv.psi_over_sigma * ws.uty[i]);
    ws.task -= V.col(i) * (lv.psi * V.col(i).dot(ws.qdd_o_w));
  }
  for (int j = 0; j < n; ++j)
    if (!ws.free[static_cast<size_t>(j)]) {
      ws.avoid[j] = ws.held[j];
      ws.task[j] = 0.0;
    }
  return protectedDirections(ws.sns_svd, p.sigma_threshold);
}

// Holds joints at the bounds, one at a time (the worst first), until the avoidance of the chosen rows fits,
// re-solving it on the free joints each time, as long as no protected direction is lost. True when it fits
// (ws.avoid then holds it, held joints included).
bool fitAvoidance(const AvoidanceController& ctrl, AvoidanceWorkspace& ws, int m, bool robot_rows_only, Command& out, int* held) {
  std::fill(ws.free.begin(), ws.free.end(), 1);
  ws.held.setZero();
  *held = 0;
  int directions = -1;
  for (int iter = 0; iter <= ctrl.dof(); ++iter) {
    const int r = vicParts(ctrl, ws, m, robot_rows_only, false);
    if (directions < 0) directions = r;
    if (r < directions) return false;
    double bound = 0;
    const int worst = worstViolation(ws.avoid, out, ws.free, &bound);
    if (worst < 0) return true;
    if (*held == ctrl.dof()) return false;
    ws.free[static_cast<size_t>(worst)] = 0;
    ws.held[worst] = bound;
    ++*held;
  }
  return false;
}

// out.qdd = base + s dir with the largest s in [0, 1] that fits, where each joint that would pass a bound
// first is held at that bound and s is found again for the others (so that one joint at its limit does not
// stop all of dir). `base` is within the bounds. Returns s; *held counts the joints held.
double shareWithHolds(const Eigen::VectorXd& base, const Eigen::VectorXd& dir, AvoidanceWorkspace& ws, Command& out, int* held) {
  std::fill(ws.free.begin(), ws.free.end(), 1);
  double s = 1.0, bound = 0;
  *held = 0;
  for (Eigen::Index iter = 0; iter < base.size(); ++iter) {
    int critical = -1;
    s = largestShare(base, dir, out, ws.free, &critical, &bound);
    if (s >= 1.0 || critical < 0) break;
    ws.free[static_cast<size_t>(critical)] = 0;
    out.qdd[critical] = bound;
    ++*held;
  }
  for (Eigen::Index j = 0; j < base.size(); ++j)
    if (ws.free[static_cast<size_t>(j)]) out.qdd[j] = base[j] + s * dir[j];
  return s;
}

// Priority-preserving saturation of the virtual impedance law's command (out.qdd within the bounds already
// is left as it is). Saturation in the null space (Flacco, De Luca & Khatib, ICRA 2012): joints that the
// avoidance or the nominal task would drive past a bound are held at it, one at a time, and the avoidance is
// solved again on the joints left free, as long as that keeps every protected risk direction (σ >= σ_thre);
// the nominal task gets the largest share s of itself that fits. Whenever some set of held joints admits the
// avoidance within the bounds, the avoidance is met exactly as the law asks; otherwise it is scaled (never
// dropped) and the nominal task is left out.
// `m`: the risk rows the law keeps (0 for no avoidance: then this is the nominal task alone, each joint that
// would pass a bound held at it and the rest scaled as little as needed).
void priorityVic(const AvoidanceController& ctrl, AvoidanceWorkspace& ws, int m, Command& out) {
  const int n = ctrl.dof();
  CycleTelemetry& t = out.telemetry;
  std::fill(ws.free.begin(), ws.free.end(), 1);
  ws.held.setZero();
  int held = 0, best_held = 0, directions = -1;
  double best_s = -1.0;
  bool fitted = false, for_task = false;
  const auto J = ws.risk().J.topRows(m);
  for (int iter = 0; iter <= n; ++iter) {
    const int r = vicParts(ctrl, ws, m);
    if (directions < 0) directions = r;
    if (r < directions) break;  // holding that joint cost the avoidance a direction: keep the best so far
    if (for_task) {
      // A joint held for the task's sake must not change what the avoidance does to the risk (in the
      // boundary layer, too, where the faded directions are not counted as protected).
      ws.ra.head(m).noalias() = J * ws.avoid;
      if ((ws.ra.head(m) - ws.ra_ref.head(m)).norm() > 1e-9 * (1.0 + ws.ra_ref.head(m).norm())) break;
    }
    double bound = 0;
    const int worst = worstViolation(ws.avoid, out, ws.free, &bound);
    if (worst >= 0 && for_task) break;  // the task's hold pushed the avoidance past another bound
    if (worst < 0) {
      if (!fitted) {
        fitted = true;
        ws.ra_ref.head(m).noalias() = J * ws.avoid;
      }
      for_task = true;
      int critical = -1;
      const double s = largestShare(ws.avoid, ws.task, out, ws.free, &critical, &bound);
      if (s > best_s) {
        best_s = s;
        best_held = held;
        ws.best = ws.avoid + s * ws.task;
      }
      if (s >= 1.0 || critical < 0) break;
      ws.free[static_cast<size_t>(critical)] = 0;
      ws.held[critical] = bound;
    } else {
      ws.free[static_cast<size_t>(worst)] = 0;
      ws.held[worst] = bound;
    }
    if (++held == n) break;
  }
  if (best_s >= 0) {
    out.qdd = ws.best;
    t.task_scale = best_s;
    t.saturated_joints = best_held;
    return;
  }
  // The avoidance does not fit with the task left out either. Then the robot's own rows (self pairs and
  // joint limits) come first, so that escaping a person never drives the arm into itself or a limit: they
  // are met (holding joints as needed) or, if even they do not fit, scaled; the environment rows get the
  // largest share of the whole avoidance a(∅) that fits beside them, along a(∅) − a_R, which leaves the
  // robot's rows as they are (both meet them).
  t.task_scale = 0.0;
  int held_r = 0;
  if (!fitAvoidance(ctrl, ws, m, /*robot_rows_only=*/true, out, &held_r)) {
    std::fill(ws.free.begin(), ws.free.end(), 1);
    ws.held.setZero();
    vicParts(ctrl, ws, m, true, false);
    ws.task = ws.avoid;
    ws.best.setZero();
    shareWithHolds(ws.best, ws.task, ws, out, &held_r);  // the robot's rows as far as they fit
    ws.avoid = out.qdd;
    clampInto(ws.avoid, out.qdd_lo, out.qdd_hi);
  }
  ws.best = ws.avoid;  // a_R, within the bounds
  std::fill(ws.free.begin(), ws.free.end(), 1);
  ws.held.setZero();
  vicParts(ctrl, ws, m, false, false);  // a(∅): every row, nothing held
  ws.task = ws.avoid - ws.best;
  int held_e = 0;
  t.avoidance_scale = shareWithHolds(ws.best, ws.task, ws, out, &held_e);
  t.saturated_joints = held_r + held_e;
}

// The same order for a law given as avoidance a + nominal b without a way to solve it again (the transpose
// Jacobian): b gets what fits beside a, the joints it would drive past a bound held at it and the rest of b
// scaled as little as needed; an a that does not fit alone is scaled, b left out.
void priorityParts(const Eigen::VectorXd& a, AvoidanceWorkspace& ws, Command& out) {
  CycleTelemetry& t = out.telemetry;
  std::fill(ws.free.begin(), ws.free.end(), 1);
  ws.task = out.qdd - a;
  double bound = 0;
  if (worstViolation(a, out, ws.free, &bound) < 0) {
    int held = 0;
    t.task_scale = shareWithHolds(a, ws.task, ws, out, &held);
    t.saturated_joints = held;
    return;
  }
  ws.best.setZero();
  int held = 0;
  t.task_scale = 0.0;
  t.avoidance_scale = shareWithHolds(ws.best, a, ws, out, &held);
  t.saturated_joints = held;
}

// The ssm law's speed override for this cycle (ISO/TS 15066 speed and separation monitoring, as the open
// speed-scaling layers do it): every robot body against every visible person body, the allowed speed
// toward the person v_max (ssmAllowedSpeed) against the robot point's speed toward it now, v_r. A pair with
// no room even at rest (v_max < 0) stops the robot (α = 0); a pair with v_r > v_max scales the override
// by v_max / v_r (the robot moves at about α times the task's speed, so this brings v_r to v_max); the
// override grows back at most at resume_rate once every pair allows it. Allocation-free.
double ssmOverride(const AvoidanceController& ctrl, const AvoidanceWorkspace& ws, const RobotState& state,
                   const SceneState& scene) noexcept {
  const SsmParams& p = ctrl.config().ssm;
  const RiskSpace& space = ctrl.space();
  const RiskWorkspace& risk = ws.risk();
  const Model& model = ctrl.model();
  const double t_s_limits = p.decelerationFromLimits() ? ssmStopTime(p, model, state.qd, 0.0) : 0.0;
  double target = 1.0;
  const int bodies = static_cast<int>(scene.bodies.size());
  const int count = p.bodies.empty() ? bodies : static_cast<int>(p.bodies.size());
  for (int i = 0; i < count && target > 0; ++i) {
    const int e = p.bodies.empty() ? i : p.bodies[static_cast<size_t>(i)];
    const BodyMotion& bm = scene.bodies[static_cast<size_t>(e)];
    if (!bm.visible) continue;
    if (p.bodies.empty() && !bm.free_ends && bm.v.isZero(0) && bm.w.isZero(0)) continue;  // a still fixture
    for (int rb = 0; rb < static_cast<int>(space.robotBodies().size()); ++rb) {
      const DistanceResult g = distance(risk.robot_shapes[static_cast<size_t>(rb)], risk.env_shapes[static_cast<size_t>(e)]);
      const Eigen::Vector3d n = g.normal;  // robot → person
      const int link = space.robotBodies()[static_cast<size_t>(rb)].link;
      const double v_r = pointVelocity(risk.kinematics, link, g.point_a).dot(n);
      double v_h = p.human_speed;
      if (p.measuredHumanSpeed()) {
        const Eigen::Vector3d vp = bm.free_ends ? Eigen::Vector3d((1 - g.param_b) * bm.v0 + g.param_b * bm.v1)
                                                : Eigen::Vector3d(bm.v + bm.w.cross(g.core_b - bm.pose.translation()));
        v_h = std::max(0.0, -vp.dot(n));
      }
      const double at_rest = g.distance - p.fixedTerms() - v_h * p.reaction_time;
      if (!(at_rest > 0)) {  // not even a robot at rest keeps the margin: stop (NaN too)
        target = 0.0;
        break;
      }
      if (!(v_r > 0)) continue;
      const double a = p.decelerationFromLimits() ? (t_s_limits > 0 ? v_r / t_s_limits : kInf) : p.deceleration;
      if (!std::isfinite(a)) continue;
      const double v_max = ssmAllowedSpeed(p, g.distance, v_h, a);
      if (v_r > v_max) target = std::min(target, ws.ssm_alpha * std::max(0.0, v_max) / v_r);
    }
  }
  return std::clamp(std::min(target, ws.ssm_alpha + p.resume_rate / ctrl.config().control_rate), 0.0, 1.0);
}

}  // namespace

ControlStatus cycle(const AvoidanceController& ctrl, AvoidanceWorkspace& ws, const RobotState& state,
                    const SceneState& scene, const References& refs, Command& out) noexcept {
  const AvoidanceConfig& c = ctrl.config();
  const Model& model = ctrl.model();
  const CartesianImpedance& task = ctrl.cartesianTask();
  CycleTelemetry& t = out.telemetry;
  t = CycleTelemetry{};

  // 1. The risk space for the measured state and the sensed scene.
  ControlStatus status = evaluate(ctrl.virtualImpedance(), ws.vic, state.q, state.qd, scene);
  const RiskWorkspace& risk = ws.vic.risk;
  t.avoiding = risk.m > 0;

  // 2. The nominal task, on the kinematics the risk evaluation computed. The ssm law first sets its speed
  // override α and runs the task's references at α times their rate (velocities × α, accelerations × α²).
  const References* task_refs = &refs;
  if (c.law == AvoidanceKind::Ssm) {
    ws.ssm_alpha = status == ControlStatus::Ok && !scene.stale ? ssmOverride(ctrl, ws, state, scene) : 0.0;
    const double a = ws.ssm_alpha;
    References& r = ws.ssm_refs;
    r.q = refs.q;
    r.qd = a * refs.qd;
    r.qdd = (a * a) * refs.qdd;
    r.cartesian = refs.cartesian;
    r.cartesian.velocity *= a;
    r.cartesian.acceleration *= a * a;
    r.cartesian.angular_velocity *= a;
    r.cartesian.angular_acceleration *= a * a;
    t.speed_scale = a;
    task_refs = &r;
  }
  switch (c.nominal.kind) {
    case NominalTaskParams::Kind::None: ws.qdd_nominal.setZero(); break;
    case NominalTaskParams::Kind::JointImpedance:
      c.nominal.joint.compute(state.q, state.qd, task_refs->q, task_refs->qd, task_refs->qdd, ws.qdd_nominal);
      break;
    case NominalTaskParams::Kind::CartesianImpedance:
      ws.cartesian.setOrientationMode(c.nominal.orientation_off_while_avoiding && t.avoiding ? OrientationMode::Free
                                                                                              : c.nominal.cartesian.orientation);
      ws.cartesian.compute(model, risk.kinematics, state.qd, task_refs->cartesian, ws.qdd_nominal);
      break;
  }

  // 3. The law. The transpose Jacobian's task term is the nominal's: Eq. 34's on the tool point for a
  // Cartesian task, the nominal q̈_o for a joint impedance, tool damping alone without a nominal task. The
  // velocity level's is on the tool point: towards the Cartesian target, or nowhere (zero error) when the
  // nominal task is not Cartesian.
  out.kind = CommandKind::Acceleration;
  const bool cartesian_task = c.nominal.kind == NominalTaskParams::Kind::CartesianImpedance;
  switch (c.law) {
    case AvoidanceKind::Ssm:
      // The slowed task; a stop (α = 0) brakes at the limits, as the separation's S_s assumes.
      if (ws.ssm_alpha > 0) out.qdd = ws.qdd_nominal;
      else limitBrakingCommand(model, 1.0 / c.control_rate, state.qd, out.qdd);
      if (status == ControlStatus::Ok && !out.qdd.allFinite()) status = ControlStatus::NonFiniteNominal;
      break;
    case AvoidanceKind::None:
      out.qdd = ws.qdd_nominal;
      if (status == ControlStatus::Ok && !out.qdd.allFinite()) status = ControlStatus::NonFiniteNominal;
      break;
    case AvoidanceKind::VirtualImpedance:
      status = command(ctrl.virtualImpedance(), ws.vic, state.qd, ws.qdd_nominal, out.qdd);
      break;
    case AvoidanceKind::TransposeJacobian: {
      // The Cartesian task as Eq. 34 has it; any other nominal task (a joint impedance) as its q̈_o, so that
      // the nominal is the same for every law.
      if (!cartesian_task && c.nominal.kind != NominalTaskParams::Kind::None) {
        if (status == ControlStatus::Ok && !ws.qdd_nominal.allFinite()) status = ControlStatus::NonFiniteNominal;
        commandJointTask(ctrl.transposeJacobian(), ws.tj, risk, ws.qdd_nominal, out.qdd);
        break;
      }
      const Eigen::Vector3d x = task.toolPosition(risk.kinematics);
      const Eigen::Vector3d x_ref = cartesian_task ? refs.cartesian.position : x;
      pointJacobian(model, risk.kinematics, task.link(), x, ws.Jx);
      const Eigen::Vector3d xd = task.toolVelocity(risk.kinematics);
      command(ctrl.transposeJacobian(), ws.tj, risk, ws.Jx, x - x_ref, xd - refs.cartesian.velocity, out.qdd);
      break;
    }
    case AvoidanceKind::VelocityLevel: {
      const Eigen::Vector3d x = task.toolPosition(risk.kinematics);
      const Eigen::Vector3d x_ref = cartesian_task ? refs.cartesian.position : x;
      pointJacobian(model, risk.kinematics, task.link(), x, ws.Jx);
      command(ctrl.velocityLevel(), ws.vl, risk, ws.Jx, x - x_ref, out.qd);
      out.kind = CommandKind::Velocity;
      out.qdd = ctrl.velocityGain() * (out.qd - state.qd);
      break;
    }
  }
  // The virtual impedance law brakes on a bad status itself; the others do it here.
  if (status != ControlStatus::Ok && c.law != AvoidanceKind::VirtualImpedance) {
    brakingCommand(model, c.vic.brake_gain, state.qd, out.qdd);
    out.kind = CommandKind::Acceleration;
  }

  // 4. Stale data of a sensed body: slow the robot to a stop instead, until data comes again.
  if (scene.stale) {
    brakingCommand(model, c.vic.brake_gain, state.qd, out.qdd);
    out.kind = CommandKind::Acceleration;
    t.stale = true;
  }

  // 5. Never a non-finite command.
  if (!out.qdd.allFinite() || (out.kind == CommandKind::Velocity && !out.qd.allFinite())) {
    brakingCommand(model, c.vic.brake_gain, state.qd, out.qdd);
    out.kind = CommandKind::Acceleration;
    status = ControlStatus::NumericalFailure;
  }

  // 6. Limits.
  if (c.limits.saturate && c.limits.saturation == Saturation::Uniform) {
    if (out.kind == CommandKind::Acceleration) t.saturated = saturateUniformly(out.qdd, model.accelerationLimits());
  } else if (c.limits.saturate) {
    jointBounds(model, state.q, state.qd, 1.0 / c.control_rate, out);
    if (out.kind == CommandKind::Velocity) {
      t.saturated = clampInto(out.qd, out.qd_lo, out.qd_hi);
      if (t.saturated) out.qdd = ctrl.velocityGain() * (out.qd - state.qd);
    } else {
      double bound = 0;
      std::fill(ws.free.begin(), ws.free.end(), 1);
      if (worstViolation(out.qdd, out, ws.free, &bound) >= 0) {
        t.saturated = true;
        const bool law_command = status == ControlStatus::Ok && !t.stale;
        if (law_command && c.law == AvoidanceKind::VirtualImpedance) {
          ws.y.head(ws.risk().m) = ws.vic.y.head(ws.risk().m);
          priorityVic(ctrl, ws, ws.risk().m, out);
        } else if (law_command && c.law == AvoidanceKind::TransposeJacobian) {
          priorityParts(ws.tj.avoidance, ws, out);
        } else if (law_command && !(c.law == AvoidanceKind::Ssm && ws.ssm_alpha == 0)) {
          priorityVic(ctrl, ws, 0, out);  // no avoidance: the nominal task alone (the ssm law's slowed task)
        }
        clampInto(out.qdd, out.qdd_lo, out.qdd_hi);  // the braking command, and the last rounding
      }
      if (ws.has_prev) t.saturated |= limitJerk(model, 1.0 / c.control_rate, ws.qdd_prev, out);
    }
  }

  if (out.qdd.allFinite()) {
    ws.qdd_prev = out.qdd;
    ws.has_prev = true;
  }

  // 7. Telemetry. Regions (Eq. 25): the baselines have no boundary layer of their own; their cycles are
  // classified by the same singular values and σ_thre, for comparable plots.
  t.status = status;
  t.r_plus_norm = risk.r_plus.head(risk.m).norm();
  if (c.law == AvoidanceKind::VirtualImpedance) {
    const Telemetry& v = ws.vic.telemetry;
    t.m = v.m;
    t.in_layer = v.in_layer;
    t.sigma_min = v.sigma_min;
    t.b_f = v.b_f;
    t.region = v.m > 0 ? v.region : Region::Outside;
  } else if (risk.m > 0) {
    const ThinSvd* svd = &ws.tj.svd;  // the transpose Jacobian law decomposed this cycle's J already
    if (c.law != AvoidanceKind::TransposeJacobian) {
      ws.regions.compute(risk.J, risk.m);
      svd = &ws.regions;
    }
    const auto s = svd->singularValues();
    t.m = risk.m;
    t.sigma_min = s[s.size() - 1];
    t.region = t.sigma_min >= c.vic.sigma_threshold ? Region::Protected : Region::Boundary;
  }
  return status;
}

bool integrateVelocity(const AvoidanceController& ctrl, const Command& cmd, double dt, Eigen::Ref<Eigen::VectorXd> qd_c,
                       bool take_velocity) noexcept {
  if (take_velocity && cmd.kind == CommandKind::Velocity) qd_c = cmd.qd;
  else qd_c += dt * cmd.qdd;
  const LimitOptions& l = ctrl.config().limits;
  if (!l.saturate) return false;
  if (l.saturation == Saturation::Uniform) return saturateUniformly(qd_c, ctrl.model().velocityLimits());
  return clampInto(qd_c, cmd.qd_lo, cmd.qd_hi);
}

}  // namespace riskspace
