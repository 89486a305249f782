#include "riskspace/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/mujoco_plant.hpp"
#include "riskspace/timing.hpp"

namespace riskspace {

const char* plantKindName(PlantKind kind) { return enumName(kind); }

namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// One metric sample of a kind of safety violation.
void trackSafety(SafetyCount& s, bool& in_violation, bool violating, double t, double dt, double depth) {
  if (violating) {
    if (!in_violation) {
      ++s.events;
      if (s.first_s < 0) s.first_s = t;
    }
    ++s.samples;
    s.time_s += dt;
    s.worst = std::max(s.worst, depth);
  }
  in_violation = violating;
}

}  // namespace

// The scene at time t from the scripts: a body outside its appear/disappear window is hidden.
void scriptScene(const SimulationConfig& c, double t, SceneState& st) {
  st.time = t;
  for (size_t b = 0; b < c.scene.bodies.size(); ++b) {
    const BodyScript& s = c.scripts[b];
    if (s.human >= 0) continue;  // moved by its track (placePerson)
    const EnvironmentBody& eb = c.scene.bodies[b];
    Eigen::Isometry3d pose = eb.pose;
    Vector3d v = Vector3d::Zero(), a = Vector3d::Zero();
    if (s.path) {
      Vector3d p, pv, pa;
      s.path->sample(t, p, pv, pa);
      pose.translation() = p;
      v = pv;
      a = pa;
    }
    st.setRigid(static_cast<int>(b), pose, v, Vector3d::Zero(), a, Vector3d::Zero());
    st.setVisible(static_cast<int>(b), t >= s.appear_at && t < s.disappear_at);
  }
}

void sampleReferences(const SimulationConfig& c, double t, const Eigen::VectorXd& joint_setpoint, References& refs) {
  if (c.nominal.joint_path) {
    c.nominal.joint_path->sample(t, refs.q, refs.qd, refs.qdd);
  } else {
    refs.q = joint_setpoint;
    refs.qd.setZero();
    refs.qdd.setZero();
  }
  if (c.nominal.cartesian_path) {
    Vector3d p, v, a;
    c.nominal.cartesian_path->sample(t, p, v, a);
    refs.cartesian.position = p;
    refs.cartesian.velocity = v;
    refs.cartesian.acceleration = a;
  }
}

AvoidanceConfig controllerConfig(const SimulationConfig& c) {
  AvoidanceConfig a;
  a.law = c.avoidance;
  a.vic = c.vic;
  a.transpose_jacobian = c.transpose_jacobian;
  a.velocity_level = c.velocity_level;
  a.ssm = c.ssm;
  if (a.ssm.bodies.empty())  // every moving body: the scripted ones and the tracked people's
    for (size_t b = 0; b < c.scene.bodies.size(); ++b)
      if (c.scripts.size() == c.scene.bodies.size() && (c.scripts[b].path || c.scripts[b].human >= 0)) a.ssm.bodies.push_back(static_cast<int>(b));
  a.nominal = c.nominal;
  a.limits.saturate = c.saturate;
  a.limits.saturation = c.saturation;
  a.control_rate = c.rates.control;
  // A velocity command: the kinematic plant takes it as it is (its implied acceleration reaches it in one
  // cycle); the MuJoCo plant tracks it with q̈ = K (q̇_c − q̇).
  a.velocity_gain = c.plant == PlantKind::MuJoCo ? c.velocity_gain : 0.0;
  return a;
}


void measureRobot(const SimulationConfig& c, const RiskSpace& space, const CartesianImpedance& task, KinematicsWorkspace& kin_robot, KinematicsWorkspace& kin_ref,
                  const std::vector<bool>& moving, const Eigen::VectorXd& q_robot, const Eigen::VectorXd& qd_robot,
                  const SceneState& truth, const References& refs, RobotMeasurement& out) {
  const Model& model = c.model;
  const int n = model.dof();
  double min_env = std::numeric_limits<double>::infinity(), min_self = min_env, margin = min_env, excess = 0;
  bool in_buffer = false;
  forwardKinematics(model, kin_robot, q_robot);
  // Every robot body against every visible environment body (excluded pairs too: safety is measured,
  // not assumed), and the self pairs of the risk space.
  // Two exceptions: a body whose pose is not finite (it is nowhere: the controller brakes on it, and
  // a distance to it means nothing), and a static environment body against a robot body no joint
  // moves (a table under the base: their distance is a constant of the set-up, not of the run).
  for (int rb = 0; rb < static_cast<int>(space.robotBodies().size()); ++rb) {
    const WorldShape a = robotWorldShape(space, kin_robot, rb);
    const bool base_body = model.support(space.robotBodies()[static_cast<size_t>(rb)].link).empty();
    for (int e = 0; e < static_cast<int>(c.scene.bodies.size()); ++e) {
      const BodyMotion& bm = truth.bodies[static_cast<size_t>(e)];
      if (!bm.visible) continue;
      if (!bm.pose.matrix().allFinite() || !bm.p0.allFinite() || !bm.p1.allFinite()) continue;
      if (base_body && !moving[static_cast<size_t>(e)]) continue;
      const double d = distance(a, environmentWorldShape(space, truth, e)).distance;
      min_env = std::min(min_env, d);
      in_buffer |= d < (c.scene.bodies[static_cast<size_t>(e)].buffer > 0 ? c.scene.bodies[static_cast<size_t>(e)].buffer
                                                                         : c.risk.cartesian_buffer);
    }
  }
  for (const RiskPair& p : space.pairs())
    if (p.kind == PairKind::Self)
      min_self = std::min(min_self, distance(robotWorldShape(space, kin_robot, p.body_a), robotWorldShape(space, kin_robot, p.body_b)).distance);
  for (int d = 0; d < n; ++d)
    if (model.hasPositionLimits(d)) {
      margin = std::min({margin, model.upperLimits()[d] - q_robot[d], q_robot[d] - model.lowerLimits()[d]});
      excess = std::max({excess, q_robot[d] - model.upperLimits()[d], model.lowerLimits()[d] - q_robot[d]});
    }
  const Vector3d tool = task.toolPosition(kin_robot);
  Vector3d tool_ref = refs.cartesian.position;
  if (c.nominal.kind != NominalTask::Kind::CartesianImpedance) {
    forwardKinematics(model, kin_ref, refs.q);
    tool_ref = task.toolPosition(kin_ref);
  }
  out.min_env = min_env;
  out.min_self = min_self;
  out.margin = margin;
  out.excess = excess;
  out.in_buffer = in_buffer;
  out.tool = tool;
  out.tool_ref = tool_ref;
  out.tracking = (tool - tool_ref).norm();

  // Speed and separation monitoring (ssm.hpp): every robot body against every visible person body, the
  // robot's point velocities from its link twists (kin_ref is scratch now), the person's from the scene.
  const SsmParams& p = c.ssm;
  out.ssm_margin = std::numeric_limits<double>::infinity();
  out.ssm_separation = out.ssm_distance = std::numeric_limits<double>::quiet_NaN();
  forwardKinematics(model, kin_ref, q_robot, qd_robot);
  const double t_s_limits = p.decelerationFromLimits() ? ssmStopTime(p, model, qd_robot, 0.0) : 0.0;
  out.robot_standstill = qd_robot.allFinite() && (n == 0 || qd_robot.cwiseAbs().maxCoeff() < p.standstill_speed);
  bool stoppable = !p.decelerationFromLimits();  // a stopping time needs a deceleration or some joint's limit
  for (int j = 0; j < n; ++j) stoppable |= std::isfinite(model.accelerationLimits()[j]) && model.accelerationLimits()[j] > 0;
  for (int e = 0; stoppable && e < static_cast<int>(c.scene.bodies.size()); ++e) {
    const bool person = p.bodies.empty() ? moving[static_cast<size_t>(e)] : std::find(p.bodies.begin(), p.bodies.end(), e) != p.bodies.end();
    if (!person) continue;
    const BodyMotion& bm = truth.bodies[static_cast<size_t>(e)];
    if (!bm.visible || !bm.pose.matrix().allFinite() || !bm.p0.allFinite() || !bm.p1.allFinite()) continue;
    const WorldShape b = environmentWorldShape(space, truth, e);
    for (int rb = 0; rb < static_cast<int>(space.robotBodies().size()); ++rb) {
      const DistanceResult g = distance(robotWorldShape(space, kin_ref, rb), b);
      const Vector3d& n = g.normal;  // robot → person
      const int link = space.robotBodies()[static_cast<size_t>(rb)].link;
      const double v_r = std::max(0.0, pointVelocity(kin_ref, link, g.point_a).dot(n));
      double v_h = p.human_speed;
      if (p.measuredHumanSpeed()) {
        const Vector3d vp = bm.free_ends ? Vector3d((1 - g.param_b) * bm.v0 + g.param_b * bm.v1)
                                         : Vector3d(bm.v + bm.w.cross(g.core_b - bm.pose.translation()));
        v_h = std::max(0.0, -vp.dot(n));
      }
      const double t_s = p.decelerationFromLimits() ? t_s_limits : ssmStopTime(p, model, qd_robot, v_r);
      const SsmTerms terms = ssmSeparation(p, v_h, v_r, t_s);
      const double margin = g.distance - terms.separation;
      if (margin < out.ssm_margin) {
        out.ssm_margin = margin;
        out.ssm_separation = terms.separation;
        out.ssm_distance = g.distance;
      }
    }
  }
}

void prepareSample(const SimulationConfig& c, Sample& s) {
  const int n = c.model.dof();
  s.q.resize(n);
  s.qd.resize(n);
  s.qdd.resize(n);
  s.body_points.resize(2 * c.scene.bodies.size());
  s.body_visible.resize(c.scene.bodies.size());
}

void fillSample(const SimulationConfig& c, const RiskSpace& space, const SceneState& scene, double t,
                const CycleTelemetry& tel, const RobotMeasurement& meas, bool saturated, int contacts,
                const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, Sample& s) {
  s.t = t;
  s.status = tel.status;
  s.region = tel.region;
  s.m = tel.m;
  s.in_layer = tel.in_layer;
  s.r_plus_norm = tel.r_plus_norm;
  s.min_distance = meas.min_env;
  s.min_self_distance = meas.min_self;
  s.min_joint_margin = meas.margin;
  s.sigma_min = tel.sigma_min;
  s.b_f = tel.b_f;
  s.tracking_error = meas.tracking;
  s.saturated = saturated;
  s.contacts = contacts;
  s.stale = tel.stale;
  s.ssm_margin = meas.ssm_margin;
  s.ssm_separation = meas.ssm_separation;
  s.ssm_distance = meas.ssm_distance;
  s.speed_scale = tel.speed_scale;
  s.q = q;
  s.qd = qd;
  s.qdd = qdd;
  s.tool = meas.tool;
  s.tool_ref = meas.tool_ref;
  for (size_t b = 0; b < c.scene.bodies.size(); ++b) {
    const WorldShape w = environmentWorldShape(space, scene, static_cast<int>(b));
    s.body_points[2 * b] = w.a;
    s.body_points[2 * b + 1] = w.kind == ShapeKind::Capsule ? w.b : w.a;
    s.body_visible[b] = scene.bodies[b].visible;
  }
}

SummaryAccumulator::SummaryAccumulator(SimulationSummary& summary) : sum_(summary) {
  sum_.min_distance_m = sum_.min_self_distance_m = sum_.min_joint_limit_margin_rad = std::numeric_limits<double>::infinity();
}

void SummaryAccumulator::addTick(const RobotMeasurement& m, double t, double tick, bool mujoco_contact, bool counts_time) {
  if (m.min_env < sum_.min_distance_m) {
    sum_.min_distance_m = m.min_env;
    sum_.min_distance_time_s = t;
  }
  sum_.min_self_distance_m = std::min(sum_.min_self_distance_m, m.min_self);
  sum_.min_joint_limit_margin_rad = std::min(sum_.min_joint_limit_margin_rad, m.margin);
  trackSafety(sum_.environment_contact, in_contact_, m.min_env < 0 || mujoco_contact, t, tick, std::max(0.0, -m.min_env));
  trackSafety(sum_.self_contact, in_self_contact_, m.min_self < 0, t, tick, std::max(0.0, -m.min_self));
  trackSafety(sum_.joint_limit, beyond_limit_, m.excess > 0, t, tick, m.excess);
  if (m.in_buffer && counts_time) sum_.time_in_buffer_s += tick;
  if (m.ssm_margin < sum_.ssm_least_margin_m) {
    sum_.ssm_least_margin_m = m.ssm_margin;
    sum_.ssm_least_margin_time_s = t;
  }
  // A person inside the separation of a robot at standstill is allowed (ISO/TS 15066 5.5.4): no violation.
  const bool ssm_violation = m.ssm_margin < 0 && !m.robot_standstill;
  trackSafety(sum_.ssm_violation, ssm_violating_, ssm_violation, t, tick, ssm_violation ? -m.ssm_margin : 0.0);
  track_sq_ += m.tracking * m.tracking;
  ++track_n_;
  sum_.tracking_error_max_m = std::max(sum_.tracking_error_max_m, m.tracking);
}

void SummaryAccumulator::finish() {
  sum_.safety_violations = sum_.environment_contact.events + sum_.self_contact.events + sum_.joint_limit.events;
  sum_.tracking_error_rms_m = track_n_ ? std::sqrt(track_sq_ / static_cast<double>(track_n_)) : 0.0;
}

SimulationSummary simulate(const SimulationConfig& c, SimulationObserver* obs) {
  const Model& model = c.model;
  const int n = model.dof();
  const std::string src = c.source.empty() ? c.name : c.source;
  if (c.q0.size() != n || c.qd0.size() != n)
    throw InputError(src, 0, "initial", std::to_string(c.q0.size()) + " values", "expected " + std::to_string(n) + " per state");
  if (c.scripts.size() != c.scene.bodies.size()) throw InputError(src, 0, "environment", "", "one script per body is needed");
  for (const HumanBodies& h : c.humans) {
    if (!h.track && h.live)
      throw InputError(src, 0, "environment", h.name,
                       "is a live person (source " + h.endpoint + "): a simulation replays recordings; run this scenario with `riskspace live`");
    if (!h.track) throw InputError(src, 0, "environment", h.name, "a tracked person without a track");
    if (h.bodies.size() != h.track->segments().size())
      throw InputError(src, 0, "environment", h.name, "one scene body per segment of the track is needed");
    for (int b : h.bodies)
      if (b < 0 || b >= static_cast<int>(c.scene.bodies.size()) || !std::holds_alternative<Capsule>(c.scene.bodies[static_cast<size_t>(b)].shape))
        throw InputError(src, 0, "environment", h.name, "a segment's scene body must be a capsule of the scene");
  }
  if (!(c.duration > 0) || !std::isfinite(c.duration)) throw InputError(src, 0, "duration", formatNumber(c.duration), "must be positive");
  if (!(c.rates.control > 0 && c.rates.command > 0 && c.rates.sensing > 0 && c.rates.log > 0))
    throw InputError(src, 0, "rates", "", "all rates must be positive");
  // Bounded work (docs/reliability.md; the scenario loader says the same with lines).
  if (c.duration > kMaxDuration) throw InputError(src, 0, "duration", formatNumber(c.duration), "longer than the longest run, one day");
  if (!(c.rates.control >= kMinControlRate && c.rates.control <= kMaxControlRate))
    throw InputError(src, 0, "rates.control", formatNumber(c.rates.control), "outside 10 Hz to 1 MHz");
  if (c.duration * c.rates.control > kMaxControlCycles || c.duration * c.rates.log > kMaxLogRows)
    throw InputError(src, 0, "duration", formatNumber(c.duration),
                     "more than the " + formatNumber(kMaxControlCycles) + " control cycles or " + formatNumber(kMaxLogRows) +
                         " log rows a run may take");
  if (c.duration * c.rates.control < 1)
    throw InputError(src, 0, "duration", formatNumber(c.duration), "shorter than one control cycle");
  if (c.rates.command > c.rates.control || c.rates.sensing > c.rates.control || c.rates.log > c.rates.control)
    throw InputError(src, 0, "rates", "", "the command, sensing and log rates cannot exceed the control rate");
  if (!(c.metrics.from >= 0) || !(c.metrics.to >= c.metrics.from) || std::isnan(c.metrics.to))
    throw InputError(src, 0, "metrics", formatNumber(c.metrics.from) + " to " + formatNumber(c.metrics.to),
                     "the window must start at 0 s or later and not end before it starts");
  if (c.metrics.from > c.duration)
    throw InputError(src, 0, "metrics.from", formatNumber(c.metrics.from),
                     "the window starts after the run ends (duration " + formatNumber(c.duration) + " s)");

  // The controller: everything a robot driver would run, built once.
  const AvoidanceController ctrl(model, c.scene, c.risk, controllerConfig(c));
  const RiskSpace& space = ctrl.space();
  const Scene& scene = space.scene();
  const CartesianImpedance& task = ctrl.cartesianTask();
  AvoidanceWorkspace ws(ctrl);
  RobotState state(n);    // what the controller measures
  References refs(n);
  Command cmd(n);
  KinematicsWorkspace kin_robot(model), kin_ref(model);
  SceneState truth(scene), sensed(scene);
  std::vector<HumanSnapshot> human_truth(c.humans.size()), human_sensed(c.humans.size());
  // Bodies that move (a path or a track): measured against every robot body, the base included.
  std::vector<bool> moving(c.scene.bodies.size(), false);
  for (size_t b = 0; b < c.scene.bodies.size(); ++b) moving[b] = c.scripts[b].path.has_value() || c.scripts[b].human >= 0;

  std::unique_ptr<MujocoPlant> mj;
  const double dt = 1.0 / c.rates.control;
  if (c.plant == PlantKind::MuJoCo) {
    if (c.urdf_text.empty())
      throw InputError(src, 0, "plant", "mujoco", "the MuJoCo plant needs a robot described by a URDF");
    mj = std::make_unique<MujocoPlant>(model, c.urdf_text, c.urdf_source, c.scene, dt);
    mj->setState(c.q0, c.qd0);
  }
  if (obs) obs->onStart(c, space);

  const long steps = static_cast<long>(std::llround(c.duration / dt));
  const long command_every = std::max(1L, std::lround(c.rates.control / c.rates.command));
  const long sensing_every = std::max(1L, std::lround(c.rates.control / c.rates.sensing));
  const long log_every = std::max(1L, std::lround(c.rates.control / c.rates.log));

  // Kinematic plant: the controller's state is the integrated command; MuJoCo: the plant's measured state.
  state.q = c.q0;
  state.qd = c.qd0;
  VectorXd q_robot = c.q0, qd_robot = c.qd0, q_prev = c.q0;
  VectorXd qd_des = c.qd0;  // MuJoCo: the integral of q̈_d
  VectorXd tau(n), F(n);
  Eigen::MatrixXd M(n, n);

  // References: the joint setpoint, the initial tool position and flange orientation.
  const VectorXd joint_setpoint = c.nominal.joint_setpoint.size() == n ? c.nominal.joint_setpoint : c.q0;
  forwardKinematics(model, kin_robot, c.q0);
  refs.cartesian.position = task.toolPosition(kin_robot);
  refs.cartesian.orientation = Eigen::Quaterniond(kin_robot.links[static_cast<size_t>(task.link())].pose.linear());

  SimulationSummary sum;
  sum.scenario = c.name;
  sum.robot = model.name();
  sum.controller = avoidanceKindName(c.avoidance);
  sum.plant = plantKindName(c.plant);
  sum.duration_s = c.duration;
  sum.metrics = c.metrics;
  bool contact_since_tick = false;
  SummaryAccumulator acc(sum);
  // The references' time: the run's, or (the ssm law) advanced by its speed override α each cycle.
  const bool scaled_time = c.avoidance == AvoidanceKind::Ssm;
  double t_task = 0.0;
  LatencyHistogram cycle_us;
  Region last_region = Region::Outside;
  bool first = true;
  Sample sample;
  prepareSample(c, sample);
  std::vector<PairSample> pairs_out;
  pairs_out.reserve(space.pairs().size());
  const auto wall0 = std::chrono::steady_clock::now();
  int last_contacts = 0;
  long progress_every = std::max(1L, steps / 200);

  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    // Kinematic plant: the robot takes the command q_cmd(t) at each command instant and holds it until the
    // next (at the start of the cycle, so that everything this cycle logs or measures sees the robot at t).
    if (!mj && k > 0 && k % command_every == 0) {
      q_prev = q_robot;
      q_robot = state.q;
      qd_robot = (q_robot - q_prev) * (c.rates.command);
    }
    scriptScene(c, t, truth);
    for (size_t h = 0; h < c.humans.size(); ++h) {
      c.humans[h].track->truth(t, human_truth[h]);
      placePerson(c.humans[h], scene, human_truth[h], truth);
    }
    if (k % sensing_every == 0) {
      sensed.bodies = truth.bodies;
      sensed.time = t;
    }
    // Tracked people: the controller sees each track's sensed state, every cycle.
    bool stale = false, human_hidden = false;
    for (size_t h = 0; h < c.humans.size(); ++h) {
      c.humans[h].track->sensed(t, human_sensed[h]);
      human_hidden |= placePerson(c.humans[h], scene, human_sensed[h], sensed);
      stale |= human_sensed[h].status == HumanStatus::Stale;
    }
    sensed.stale = stale;
    if (mj) mj->getState(state.q, state.qd);

    sampleReferences(c, scaled_time ? t_task : t, joint_setpoint, refs);

    // The control cycle (timed).
    const auto t0 = std::chrono::steady_clock::now();
    cycle(ctrl, ws, state, sensed, refs, cmd);
    const auto t1 = std::chrono::steady_clock::now();
    cycle_us.add(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const CycleTelemetry& tel = cmd.telemetry;
    if (tel.stale) ++sum.stale_cycles;
    if (scaled_time) {
      if (k < steps && c.metrics.contains(t)) {
        if (tel.speed_scale < 1.0) sum.task_slowed_s += dt;
        if (tel.speed_scale <= 0.0) sum.task_stopped_s += dt;
      }
      t_task += tel.speed_scale * dt;
    }
    if (human_hidden) ++sum.human_hidden_cycles;
    if (tel.status != ControlStatus::Ok) ++sum.nonfinite_commands;
    bool saturated = tel.saturated;

    // The plant.
    if (!mj) {
      saturated |= integrateVelocity(ctrl, cmd, dt, state.qd);
      state.q += dt * state.qd;
    } else {
      saturated |= integrateVelocity(ctrl, cmd, dt, qd_des, /*take_velocity=*/false);
      mj->setEnvironment(truth);
      mj->dynamics(M, F);
      computedTorque(M, F, cmd.qdd, qd_des, state.qd, c.torque_gain, tau);
      // The motors deliver at most their effort limits.
      bool clipped = false;
      double ratio = 0;
      for (int j = 0; j < n; ++j) {
        const double lim = model.effortLimits()[j];
        if (!(std::isfinite(lim) && lim > 0)) continue;
        ratio = std::max(ratio, std::abs(tau[j]) / lim);
        if (std::abs(tau[j]) > lim) {
          tau[j] = std::copysign(lim, tau[j]);
          clipped = true;
        }
      }
      if (c.metrics.contains(t)) {
        sum.torque_saturated_cycles += clipped;
        sum.max_torque_ratio = std::isnan(sum.max_torque_ratio) ? ratio : std::max(sum.max_torque_ratio, ratio);
        const double peak = tau.cwiseAbs().maxCoeff();
        sum.max_joint_torque_nm = std::isnan(sum.max_joint_torque_nm) ? peak : std::max(sum.max_joint_torque_nm, peak);
      }
      mj->step(tau);
      mj->getState(q_robot, qd_robot);
      last_contacts = mj->robotEnvironmentContacts();
    }
    const bool measuring = c.metrics.contains(t);
    if (last_contacts > 0 && measuring) {
      ++sum.mujoco_contact_cycles;
      contact_since_tick = true;
    }
    ++sum.control_cycles;
    const Region region = tel.region;
    if (measuring) {
      sum.saturated_cycles += saturated ? 1 : 0;
      sum.max_joint_acc_rad_s2 = std::max(sum.max_joint_acc_rad_s2, cmd.qdd.cwiseAbs().maxCoeff());
      // Regions at the control rate (Eq. 25).
      const double in_region = k < steps ? dt : 0.0;
      if (region == Region::Outside) sum.time_in_region_s.outside += in_region;
      else if (region == Region::Protected) sum.time_in_region_s.protected_ += in_region;
      else sum.time_in_region_s.boundary += in_region;
      if (!first && region != last_region) ++sum.region_transitions;
      last_region = region;
      first = false;
      sum.max_risk_norm = std::max(sum.max_risk_norm, tel.r_plus_norm);
    }

    // Truth at the command rate: the actual robot against the actual scene, every pair exactly.
    const bool metric_tick = k % command_every == 0;
    const bool log_tick = k % log_every == 0;
    RobotMeasurement meas;
    if (metric_tick || log_tick) {
      measureRobot(c, space, task, kin_robot, kin_ref, moving, q_robot, qd_robot, truth, refs, meas);
      if (metric_tick && measuring) {
        acc.addTick(meas, t, static_cast<double>(command_every) * dt, contact_since_tick, k < steps);
        contact_since_tick = false;
      }
      if (log_tick && obs) {
        fillSample(c, space, truth, t, tel, meas, saturated, last_contacts, q_robot, qd_robot, cmd.qdd, sample);
        obs->onSample(sample);
        if (c.record_pairs) {
          const RiskWorkspace& risk = ws.risk();
          pairs_out.clear();
          for (int i = 0; i < risk.m; ++i) {
            const int k_pair = risk.active[static_cast<size_t>(i)];
            const RiskPair& p = space.pairs()[static_cast<size_t>(k_pair)];
            if (p.kind != PairKind::Environment && p.kind != PairKind::Self) continue;
            const PairState& ps = risk.pairs[static_cast<size_t>(k_pair)];
            pairs_out.push_back({t, k_pair, risk.r_plus[i], ps.distance, ps.geometry.point_a, ps.geometry.point_b});
          }
          obs->onPairs(pairs_out);
        }
      }
    }
    if (obs && k % progress_every == 0) obs->onProgress(t, c.duration);
  }
  for (const HumanSnapshot& h : human_sensed) sum.human_frames_used += h.arrived;
  acc.finish();
  if (scaled_time) sum.task_delay_s = std::max(0.0, static_cast<double>(steps + 1) * dt - t_task);
  sum.cycle_time_us_max = cycle_us.max();
  sum.cycle_time_us_p99 = cycle_us.quantile(0.99);
  sum.cycle_time_us_median = cycle_us.quantile(0.5);
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  sum.realtime_factor = sum.wall_time_s > 0 ? c.duration / sum.wall_time_s : 0.0;
  if (!std::isfinite(sum.min_distance_m)) sum.min_distance_m = std::numeric_limits<double>::infinity();
  if (mj) {
    sum.mujoco_warnings = mj->warningCount();
    sum.mujoco_warning_text = mj->warningText();
  }
  if (obs) obs->onFinish(sum);
  return sum;
}

}  // namespace riskspace
