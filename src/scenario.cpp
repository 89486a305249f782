#include "riskspace/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/human.hpp"
#include "riskspace/human_placement.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/robots.hpp"
#include "robot_yaml.hpp"
#include "yaml_util.hpp"

namespace riskspace {
namespace {

using detail::YamlField;
namespace fs = std::filesystem;

// ---- overrides ---------------------------------------------------------------------------------------

// The first n dotted parts of a key, joined again.
std::string joinParts(const std::vector<std::string>& parts, size_t n) {
  std::string out;
  for (size_t i = 0; i < n; ++i) out += (i ? "." : "") + parts[i];
  return out;
}

void applyOverride(YAML::Node root, const std::string& key, const std::string& value, const std::string& source) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (parts.empty()) throw InputError(source, 0, "--set", key, "empty key");
  YAML::Node node;
  node.reset(root);
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& p = parts[i];
    YAML::Node next;
    if (node.IsSequence()) {
      char* end = nullptr;
      const long idx = std::strtol(p.c_str(), &end, 10);
      if (*end != '\0' || idx < 0 || static_cast<size_t>(idx) >= node.size())
        throw InputError(source, 0, "--set " + key, p, "not an index of the list");
      next.reset(node[static_cast<size_t>(idx)]);
    } else if (node.IsMap() || !node.IsDefined() || node.IsNull()) {
      if (!node[p]) node[p] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[p]);
    } else {
      throw InputError(source, 0, "--set " + key, p, "'" + joinParts(parts, i) + "' is a single value, not a map or a list");
    }
    node.reset(next);
  }
  if (!node.IsSequence() && !node.IsMap() && node.IsDefined() && !node.IsNull())
    throw InputError(source, 0, "--set " + key, parts.back(),
                     "'" + joinParts(parts, parts.size() - 1) + "' is a single value, not a map or a list");
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError(source, 0, "--set " + key, value, "not a YAML value: " + e.msg);
  }
  if (node.IsSequence()) {
    char* end = nullptr;
    const long idx = std::strtol(parts.back().c_str(), &end, 10);
    if (*end != '\0' || idx < 0 || static_cast<size_t>(idx) >= node.size())
      throw InputError(source, 0, "--set " + key, parts.back(), "not an index of the list");
    node[static_cast<size_t>(idx)] = parsed;
  } else {
    node[parts.back()] = parsed;
  }
}

// Each named person of the environment takes its frames from a live source instead of its recording: the
// recording's keys go, `source` comes.
void applyLiveSources(YAML::Node root, const LiveSources& live, const std::string& source) {
  for (const auto& [name, endpoint] : live) {
    bool found = false;
    YAML::Node env = root["environment"];
    if (env && env.IsSequence())
      for (size_t i = 0; i < env.size(); ++i) {
        YAML::Node e = env[i];
        if (!e.IsMap() || !e["name"] || !e["name"].IsScalar() || e["name"].Scalar() != name) continue;
        YAML::Node h = e["human"];
        if (!h || !h.IsMap()) throw InputError(source, 0, "--person " + name, endpoint, "this environment body is not a person (no human: entry)");
        for (const char* k : {"file", "format", "frame_rate", "length_scale", "time_offset", "time_scale", "end"}) h.remove(k);
        h["source"] = endpoint;
        found = true;
      }
    if (!found) throw InputError(source, 0, "--person " + name, endpoint, "the scenario has no person of this name in environment:");
  }
}

YAML::Node parseDocument(const std::string& yaml, const std::string& source, const ScenarioOverrides& overrides,
                         const LiveSources& live = {}) {
  YAML::Node root;
  requireUtf8Text(yaml, source);
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML", "", "malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source, 1, "(document)", "", "a scenario is a map of keys");
  for (const auto& [k, v] : overrides) applyOverride(root, k, v, source);
  applyLiveSources(root, live, source);
  return root;
}

// ---- values ------------------------------------------------------------------------------------------

// A number as an error message shows it: the shortest text that reads back to the same double.
std::string number(double v) { return formatNumber(v); }

double positive(const YamlField& f) {
  const double v = f.asDouble();
  if (!(v > 0)) f.failValue(f.node().Scalar(), "must be positive");
  return v;
}

// A positive value up to `max` (a documented bound, docs/reliability.md); `what` names its unit.
double positiveAtMost(const YamlField& f, double max, const std::string& unit) {
  const double v = positive(f);
  if (v > max) f.failValue(f.node().Scalar(), "above the largest value riskspace takes, " + formatFixed(max, 0) + " " + unit);
  return v;
}

double nonNegative(const YamlField& f) {
  const double v = f.asDouble();
  if (!(v >= 0)) f.failValue(f.node().Scalar(), "must not be negative");
  return v;
}

// One of an enum's names (its table, enum_names.hpp), or an error listing them all.
template <class Enum>
Enum choice(const YamlField& f) {
  const std::string s = f.asString();
  if (const std::optional<Enum> v = enumFromName<Enum>(s)) return *v;
  std::vector<std::string> names;
  for (const auto& e : EnumNames<Enum>::table) names.emplace_back(e.name);
  const std::string close = detail::closestMatch(s, names);
  f.failValue(s, "unknown choice (expected one of: " + enumNameList<Enum>() + ")" +
                     (close.empty() ? "" : "; did you mean '" + close + "'?"));
}

Eigen::VectorXd jointValues(const YamlField& f, const Model& m, const char* what) {
  if (f.isScalar()) {
    const std::string s = f.asString();
    if (s == "home") return m.home();
    if (s == "zero") return Eigen::VectorXd::Zero(m.dof());
    f.failValue(s, std::string("expected 'home', 'zero' or a list of ") + std::to_string(m.dof()) + " " + what);
  }
  const std::vector<double> v = f.asDoubles();
  if (static_cast<int>(v.size()) != m.dof())
    f.failValue(std::to_string(v.size()) + " values", "expected " + std::to_string(m.dof()) + " (one per dof)");
  return Eigen::Map<const Eigen::VectorXd>(v.data(), m.dof());
}

// `motion`: an environment body's motion map, which also holds its `type: path`.
// Per-dof gains: one positive number for every dof, or a list of positive numbers (one per dof).
Eigen::VectorXd jointGains(const YamlField& f, const Model& m, const char* what) {
  Eigen::VectorXd v;
  if (f.isScalar()) {
    v = Eigen::VectorXd::Constant(m.dof(), f.asDouble());
  } else {
    const std::vector<double> g = f.asDoubles();
    if (static_cast<int>(g.size()) != m.dof())
      f.failValue(std::to_string(g.size()) + " values", "expected one number or " + std::to_string(m.dof()) + " (one per dof)");
    v = Eigen::Map<const Eigen::VectorXd>(g.data(), m.dof());
  }
  for (int i = 0; i < m.dof(); ++i)
    if (!(v[i] >= 0) || !std::isfinite(v[i])) f.failValue(number(v[i]), std::string(what) + " must be finite and not negative");
  return v;
}

// Joint velocities: 'zero' or a list, one per dof.
Eigen::VectorXd jointVelocities(const YamlField& f, const Model& m) {
  if (f.isScalar()) {
    const std::string s = f.asString();
    if (s == "zero") return Eigen::VectorXd::Zero(m.dof());
    f.failValue(s, "expected 'zero' or a list of " + std::to_string(m.dof()) + " joint velocities");
  }
  const std::vector<double> v = f.asDoubles();
  if (static_cast<int>(v.size()) != m.dof())
    f.failValue(std::to_string(v.size()) + " values", "expected " + std::to_string(m.dof()) + " (one per dof)");
  return Eigen::Map<const Eigen::VectorXd>(v.data(), m.dof());
}

Trajectory trajectory(const YamlField& f, int dim, const Model* model, bool motion = false) {
  if (motion) f.checkKeys({"type", "waypoints", "times", "max_velocity", "max_acceleration", "blend", "start"});
  else f.checkKeys({"waypoints", "times", "max_velocity", "max_acceleration", "blend", "start"});
  const TrajectoryBlend blend = f.has("blend") ? choice<TrajectoryBlend>(f["blend"])
                                               : TrajectoryBlend::Spline;
  const YamlField wf = f["waypoints"];
  wf.requireSequence();
  std::vector<Eigen::VectorXd> points;
  for (size_t i = 0; i < wf.size(); ++i) {
    const YamlField p = wf.at(i);
    Eigen::VectorXd v;
    if (model) v = jointValues(p, *model, "joint values");
    else v = p.asVector3();
    if (v.size() != dim) p.fail("expected " + std::to_string(dim) + " values");
    points.push_back(v);
  }
  if (points.size() < 2) wf.fail("a trajectory needs at least 2 waypoints");
  const double start = f.has("start") ? f["start"].asDouble() : 0.0;
  try {
    if (f.has("times")) {
      if (f.has("max_velocity") || f.has("max_acceleration")) f.fail("give either times or max_velocity and max_acceleration");
      std::vector<double> times = f["times"].asDoubles();
      for (double& t : times) t += start;
      return Trajectory(points, times, blend);
    }
    if (!f.has("max_velocity") || !f.has("max_acceleration"))
      f.fail("a trajectory needs times, or max_velocity and max_acceleration");
    return Trajectory::timed(points, positive(f["max_velocity"]), positive(f["max_acceleration"]), blend, start);
  } catch (const InputError& e) {
    if (e.source() == f.source()) throw;
    throw InputError(f.source(), f.line(), f.path() + (e.field().empty() ? "" : "." + e.field()), e.value(), e.problem());
  }
}

Shape shape(const YamlField& f) {
  const std::string type = f["type"].asString();
  if (type == "sphere") {
    f.checkKeys({"type", "radius", "center"});
    return Sphere{f.has("center") ? f["center"].asVector3() : Eigen::Vector3d::Zero(), positiveAtMost(f["radius"], kMaxLength, "m")};
  }
  if (type == "capsule") {
    f.checkKeys({"type", "a", "b", "radius"});
    return Capsule{f["a"].asVector3(), f["b"].asVector3(), positiveAtMost(f["radius"], kMaxLength, "m")};
  }
  if (type == "box") {
    f.checkKeys({"type", "size", "xyz", "rpy"});
    const Eigen::Vector3d size = f["size"].asVector3();
    if (!(size.array() > 0).all()) f["size"].fail("box edge lengths must be positive");
    return Box{detail::poseFromXyzRpy(f.has("xyz") ? f["xyz"].asVector3() : Eigen::Vector3d::Zero(),
                                      f.has("rpy") ? f["rpy"].asVector3() : Eigen::Vector3d::Zero()),
               0.5 * size};
  }
  if (type == "point") {
    f.checkKeys({"type", "position"});
    return Point{f.has("position") ? f["position"].asVector3() : Eigen::Vector3d::Zero()};
  }
  if (type == "convex") {
    f.checkKeys({"type", "vertices"});
    Convex cv;
    const YamlField vs = f["vertices"];
    vs.requireSequence();
    for (size_t i = 0; i < vs.size(); ++i) cv.vertices.push_back(vs.at(i).asVector3());
    if (cv.vertices.empty()) vs.fail("a convex body needs vertices");
    return cv;
  }
  f["type"].failValue(type, "unknown shape; expected sphere, capsule, box, point or convex");
}

// ---- sections ------------------------------------------------------------------------------------------

Rates rates(const YamlField& f) {
  f.checkKeys({"control", "command", "sensing", "log"});
  Rates r;
  if (f.has("control")) {
    r.control = positiveAtMost(f["control"], kMaxControlRate, "Hz");
    if (r.control < kMinControlRate)
      f["control"].failValue(f["control"].node().Scalar(), "below the least control rate riskspace runs, " + number(kMinControlRate) + " Hz");
  }
  if (f.has("command")) r.command = positive(f["command"]);
  if (f.has("sensing")) r.sensing = positive(f["sensing"]);
  if (f.has("log")) r.log = positive(f["log"]);
  if (r.command > r.control) f["command"].failValue(number(r.command), "the command rate cannot exceed the control rate");
  if (r.sensing > r.control) f["sensing"].failValue(number(r.sensing), "the sensing rate cannot exceed the control rate");
  if (r.log > r.control) f["log"].failValue(number(r.log), "the log rate cannot exceed the control rate");
  return r;
}

RiskOptions risk(const YamlField& f) {
  f.checkKeys({"cartesian_buffer", "self_buffer", "joint_buffer", "joint_buffer_deg", "shaping", "bias", "self_collision", "joint_limits",
               "exclude_overlapping", "excluded", "min_core_distance"});
  RiskOptions o;
  if (f.has("cartesian_buffer")) o.cartesian_buffer = positiveAtMost(f["cartesian_buffer"], kMaxLength, "m");
  if (f.has("self_buffer")) o.self_buffer = positiveAtMost(f["self_buffer"], kMaxLength, "m");
  if (f.has("joint_buffer") && f.has("joint_buffer_deg")) f.fail("give joint_buffer or joint_buffer_deg, not both");
  if (f.has("joint_buffer")) o.joint_buffer = positive(f["joint_buffer"]);
  if (f.has("joint_buffer_deg")) o.joint_buffer = positive(f["joint_buffer_deg"]) * std::numbers::pi / 180.0;
  if (f.has("shaping"))
    o.shaping = choice<RiskShaping>(f["shaping"]);
  if (f.has("bias")) o.bias = choice<RiskBias>(f["bias"]);
  if (f.has("self_collision")) o.self_collision = f["self_collision"].asBool();
  if (f.has("joint_limits")) o.joint_limits = f["joint_limits"].asBool();
  if (f.has("exclude_overlapping")) o.exclude_overlapping = f["exclude_overlapping"].asBool();
  if (f.has("min_core_distance")) o.min_core_distance = positive(f["min_core_distance"]);
  if (f.has("excluded")) {
    const YamlField ex = f["excluded"];
    ex.requireSequence();
    for (size_t i = 0; i < ex.size(); ++i) {
      const YamlField pr = ex.at(i);
      pr.requireSequence();
      if (pr.size() != 2) pr.fail("an exclusion is a pair of names: [link, link or environment body]");
      o.excluded.emplace_back(pr.at(0).asString(), pr.at(1).asString());
    }
  }
  return o;
}

void controller(const YamlField& f, SimulationConfig& c) {
  f.checkKeys({"type", "k_r", "b_r", "bandwidth", "bandwidth_hz", "damping_ratio", "sigma_threshold", "boundary_layer",
               "qdot_threshold", "variable_damping", "brake_gain", "k_x", "b_x", "v0", "d_m", "n", "saturation"});
  if (f.has("saturation")) c.saturation = choice<Saturation>(f["saturation"]);
  c.avoidance = f.has("type") ? choice<AvoidanceKind>(f["type"])
                              : AvoidanceKind::VirtualImpedance;
  VicParams& p = c.vic;
  const bool bw = f.has("bandwidth") || f.has("bandwidth_hz");
  if (bw && (f.has("k_r") || f.has("b_r"))) f.fail("give k_r and b_r, or a bandwidth and damping_ratio, not both");
  if (f.has("bandwidth") && f.has("bandwidth_hz")) f.fail("give bandwidth [rad/s] or bandwidth_hz, not both");
  if (bw) {
    const double omega = f.has("bandwidth") ? positive(f["bandwidth"]) : 2 * std::numbers::pi * positive(f["bandwidth_hz"]);
    p.gains = ImpedanceGains::fromBandwidth(omega, f.has("damping_ratio") ? positive(f["damping_ratio"]) : 1.0);
  } else if (f.has("damping_ratio")) {
    f["damping_ratio"].fail("damping_ratio needs a bandwidth");
  }
  if (f.has("k_r")) p.gains.k_r = positive(f["k_r"]);
  if (f.has("b_r")) p.gains.b_r = positive(f["b_r"]);
  if (f.has("sigma_threshold")) p.sigma_threshold = positive(f["sigma_threshold"]);
  if (f.has("boundary_layer"))
    p.layer = choice<BoundaryLayer>(f["boundary_layer"]);
  if (f.has("qdot_threshold")) p.qdot_threshold = positive(f["qdot_threshold"]);
  if (f.has("variable_damping")) p.variable_damping = f["variable_damping"].asBool();
  if (f.has("brake_gain")) p.brake_gain = nonNegative(f["brake_gain"]);
  c.transpose_jacobian.k_r = p.gains.k_r;
  c.transpose_jacobian.b_r = p.gains.b_r;
  if (f.has("k_x")) c.transpose_jacobian.k_x = c.velocity_level.k_x = positive(f["k_x"]);
  if (f.has("b_x")) c.transpose_jacobian.b_x = positive(f["b_x"]);
  if (f.has("v0")) c.velocity_level.v0 = positive(f["v0"]);
  if (f.has("d_m")) c.velocity_level.d_m = positive(f["d_m"]);
  if (f.has("n")) c.velocity_level.n = positive(f["n"]);
}

// Speed and separation monitoring (ssm.hpp; docs/scenarios.md `ssm`).
void ssm(const YamlField& f, SimulationConfig& c) {
  f.checkKeys({"reaction_time", "deceleration", "intrusion", "sensor_uncertainty", "robot_uncertainty", "human_speed",
               "resume_rate", "standstill_speed"});
  SsmParams& p = c.ssm;
  if (f.has("reaction_time")) p.reaction_time = nonNegative(f["reaction_time"]);
  if (f.has("deceleration")) {
    const YamlField d = f["deceleration"];
    if (d.asString() == "limits") p.deceleration = std::numeric_limits<double>::quiet_NaN();
    else p.deceleration = positive(d);
  }
  if (f.has("intrusion")) p.intrusion = nonNegative(f["intrusion"]);
  if (f.has("sensor_uncertainty")) p.sensor_uncertainty = nonNegative(f["sensor_uncertainty"]);
  if (f.has("robot_uncertainty")) p.robot_uncertainty = nonNegative(f["robot_uncertainty"]);
  if (f.has("human_speed")) {
    const YamlField h = f["human_speed"];
    if (h.asString() == "measured") p.human_speed = std::numeric_limits<double>::quiet_NaN();
    else p.human_speed = nonNegative(h);
  }
  if (f.has("resume_rate")) p.resume_rate = positive(f["resume_rate"]);
  if (f.has("standstill_speed")) p.standstill_speed = nonNegative(f["standstill_speed"]);
  if (p.decelerationFromLimits()) {
    bool any = false;
    for (int j = 0; j < c.model.dof(); ++j) any |= std::isfinite(c.model.accelerationLimits()[j]);
    if (!any) f.fail("the robot has no joint acceleration limits for deceleration: limits; give a deceleration [m/s²]");
  }
}

void nominal(const YamlField& f, SimulationConfig& c) {
  const Model& m = c.model;
  const std::string type = f["type"].asString();
  NominalTask& t = c.nominal;
  t.kind = choice<NominalTask::Kind>(f["type"]);
  if (t.kind == NominalTask::Kind::None) {
    f.checkKeys({"type"});
    return;
  }
  if (t.kind == NominalTask::Kind::JointImpedance) {
    f.checkKeys({"type", "omega", "stiffness", "damping", "setpoint", "trajectory"});
    t.joint = JointImpedance::critical(m.dof(), f.has("omega") ? positive(f["omega"]) : 4.0);
    if (f.has("stiffness")) t.joint.stiffness = jointGains(f["stiffness"], m, "stiffnesses");
    if (f.has("damping")) t.joint.damping = jointGains(f["damping"], m, "dampings");
    t.joint_setpoint = f.has("setpoint") ? jointValues(f["setpoint"], m, "joint values") : c.q0;
    if (f.has("trajectory")) t.joint_path = trajectory(f["trajectory"], m.dof(), &m);
    return;
  }
  f.checkKeys({"type", "k_x", "b_x", "orientation", "k_w", "b_w", "null_damping", "tool_offset", "link", "singular_region",
               "max_damping", "orientation_off_while_avoiding", "trajectory"});
  CartesianImpedanceParams& p = t.cartesian;
  if (f.has("k_x")) p.k_x = positive(f["k_x"]);
  if (f.has("b_x")) p.b_x = positive(f["b_x"]);
  if (f.has("orientation"))
    p.orientation = choice<OrientationMode>(f["orientation"]);
  if (f.has("k_w")) p.k_w = positive(f["k_w"]);
  if (f.has("b_w")) p.b_w = positive(f["b_w"]);
  if (f.has("null_damping")) p.null_damping = nonNegative(f["null_damping"]);
  if (f.has("tool_offset")) p.tool_offset = f["tool_offset"].asVector3();
  if (f.has("link")) {
    const std::string ln = f["link"].asString();
    p.link = m.linkIndex(ln);
    if (p.link < 0) f["link"].failValue(ln, "no link with this name");
  }
  if (f.has("singular_region")) p.singular_region = positive(f["singular_region"]);
  if (f.has("max_damping")) p.max_damping = nonNegative(f["max_damping"]);
  if (f.has("orientation_off_while_avoiding")) t.orientation_off_while_avoiding = f["orientation_off_while_avoiding"].asBool();
  if (f.has("trajectory")) t.cartesian_path = trajectory(f["trajectory"], 3, nullptr);
}

// ---- tracked people (docs/humans.md) -----------------------------------------------------------------

// `sensor`: world_T_sensor from xyz, rpy and axes (R = R(rpy) · R(axes)).
Eigen::Isometry3d sensorPose(const YamlField& f) {
  f.requireMap();
  f.checkKeys({"xyz", "rpy", "axes"});
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  if (f.has("axes")) {
    const YamlField af = f["axes"];
    af.requireSequence();
    if (af.size() != 3) af.fail("axes is a list of 3 world axes (the directions of the sensor's x, y and z), e.g. [+y, +z, +x]");
    for (size_t i = 0; i < 3; ++i) {
      const YamlField e = af.at(i);
      std::string s = e.asString();
      double sign = 1.0;
      if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
        sign = s[0] == '-' ? -1.0 : 1.0;
        s = s.substr(1);
      }
      if (s.size() != 1 || s[0] < 'x' || s[0] > 'z') e.failValue(e.asString(), "expected a world axis: +x, -x, +y, -y, +z or -z");
      axes.col(static_cast<Eigen::Index>(i)) = sign * Eigen::Vector3d::Unit(s[0] - 'x');
    }
    if (!(std::abs(axes.determinant() - 1.0) < 1e-9))
      af.fail("the axes must be three different world axes forming a right-handed frame (x × y = z)");
  }
  Eigen::Isometry3d pose = detail::poseFromXyzRpy(f.has("xyz") ? f["xyz"].asVector3() : Eigen::Vector3d::Zero(),
                                                  f.has("rpy") ? f["rpy"].asVector3() : Eigen::Vector3d::Zero());
  pose.linear() = pose.linear() * axes;
  return pose;
}

// One body part's radius, or every body part of a kind ("forearm": both forearms).
void segmentRadii(const YamlField& f, HumanBodyOptions& body) {
  f.requireMap();
  f.checkKeys({"head", "neck", "torso", "shoulder", "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "shoulder_left",
               "shoulder_right", "upper_arm_left", "upper_arm_right", "forearm_left", "forearm_right", "hand_left", "hand_right",
               "thigh_left", "thigh_right", "shin_left", "shin_right", "foot_left", "foot_right"});
  // Kinds first, then single segments (which win).
  for (int pass = 0; pass < 2; ++pass)
    for (const std::string& key : f.keys()) {
      const bool single = humanSegmentFromName(key) != HumanSegment::Count;
      if (single != (pass == 1)) continue;
      const double r = positiveAtMost(f[key], kMaxLength, "m");
      for (int i = 0; i < kHumanSegments; ++i) {
        const auto s = static_cast<HumanSegment>(i);
        if (key == humanSegmentName(s) || (!single && key == humanSegmentKind(s))) body.radius[static_cast<size_t>(i)] = r;
      }
    }
}

// A person's bodies join the scenario: their buffer, a script each that points at the person.
void addPersonBodies(const YamlField& b, HumanBodies hb, SimulationConfig& c) {
  if (b.has("buffer"))
    for (int body : hb.bodies) c.scene.bodies[static_cast<size_t>(body)].buffer = positive(b["buffer"]);
  for (size_t i = 0; i < hb.bodies.size(); ++i) {
    BodyScript s;
    s.human = static_cast<int>(c.humans.size());
    c.scripts.push_back(std::move(s));
  }
  c.humans.push_back(std::move(hb));
}

// Empty when `endpoint` is tcp://HOST:PORT with a port in 1..65535, else what is wrong.
std::string tcpEndpointProblem(const std::string& endpoint) {
  const std::string scheme = "tcp://";
  if (endpoint.rfind(scheme, 0) != 0) return "must be tcp://HOST:PORT (a ZeroMQ publisher of skeleton frames)";
  const std::string rest = endpoint.substr(scheme.size());
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) return "must be tcp://HOST:PORT: no host or no port";
  const std::string port = rest.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos) return "the port must be a number";
  const long p = std::stol(port);
  if (p < 1 || p > 65535) return "the port must be between 1 and 65535";
  return "";
}

void humanEntry(const YamlField& b, const std::string& name, const std::string& base_dir, SimulationConfig& c) {
  b.checkKeys({"name", "human", "buffer"});
  const YamlField h = b["human"];
  h.requireMap();
  h.checkKeys({"file", "source", "clock", "format", "frame_rate", "length_scale", "body_id", "sensor", "time_offset", "time_scale", "end", "prediction", "horizon", "measurement_noise", "velocity_noise",
               "latency", "velocity_time_constant", "acceleration_time_constant", "acceleration", "inferred", "inflate_by",
               "timeout", "radii", "segments"});
  // A recording (file:) or a live tracker (source: tcp://HOST:PORT, docs/live.md), not both.
  const bool live = h.has("source");
  if (live && h.has("file")) h["source"].failValue(h["source"].asString(), "a person comes from a recording (file) or a live source, not both");
  if (!live && !h.has("file")) h.fail("needs `file:` (a recording) or `source:` (a live tracker, tcp://HOST:PORT)");
  if (live)
    for (const char* k : {"format", "frame_rate", "length_scale", "body_id", "time_offset", "time_scale", "end"})
      if (h.has(k)) h[k].failValue(h[k].asString(), "applies to a recording (file:), not to a live source");
  if (!live && h.has("clock")) h["clock"].failValue(h["clock"].asString(), "applies to a live source (source:), not to a recording");
  RecordingOptions ro;
  if (h.has("format"))
    ro.format = choice<RecordingFormat>(h["format"]);
  if (h.has("frame_rate")) ro.frame_rate_hz = positive(h["frame_rate"]);
  if (h.has("length_scale")) ro.length_scale = positive(h["length_scale"]);
  if (h.has("body_id")) {
    const double id = nonNegative(h["body_id"]);
    if (id != std::floor(id) || id > 1e15) h["body_id"].failValue(h["body_id"].asString(), "expected a body id: an integer >= 0");
    ro.body_id = static_cast<long long>(id);
  }
  HumanTrackOptions o;
  if (h.has("sensor")) o.placement.sensor = sensorPose(h["sensor"]);
  if (h.has("time_offset")) o.placement.time_offset = h["time_offset"].asDouble();
  if (h.has("time_scale")) o.placement.time_scale = positive(h["time_scale"]);
  if (h.has("end"))
    o.placement.end = choice<RecordingEnd>(h["end"]);
  HumanSensing& se = o.sensing;
  if (h.has("prediction"))
    se.prediction = choice<HumanPrediction>(h["prediction"]);
  if (h.has("measurement_noise")) se.measurement_noise = positive(h["measurement_noise"]);
  if (h.has("velocity_noise")) se.velocity_noise = positive(h["velocity_noise"]);
  if (h.has("horizon")) se.horizon = positive(h["horizon"]);
  if (h.has("latency")) se.latency = nonNegative(h["latency"]);
  if (h.has("velocity_time_constant")) se.velocity_time_constant = nonNegative(h["velocity_time_constant"]);
  if (h.has("acceleration_time_constant")) se.acceleration_time_constant = nonNegative(h["acceleration_time_constant"]);
  if (h.has("acceleration")) se.acceleration = h["acceleration"].asBool();
  if (h.has("inferred"))
    se.inferred = choice<InferredPolicy>(h["inferred"]);
  if (h.has("inflate_by")) {
    se.inflate_by = nonNegative(h["inflate_by"]);
    if (se.inflate_by > kMaxLength)
      h["inflate_by"].failValue(h["inflate_by"].node().Scalar(), "above the largest value riskspace takes, " + number(kMaxLength) + " m");
  }
  if (h.has("timeout")) se.timeout = positive(h["timeout"]);
  if (h.has("radii")) segmentRadii(h["radii"], o.body);
  if (h.has("segments")) {
    const YamlField sf = h["segments"];
    sf.requireSequence();
    o.body.enabled.fill(false);
    std::vector<std::string> names;
    for (int i = 0; i < kHumanSegments; ++i) {
      names.emplace_back(humanSegmentName(static_cast<HumanSegment>(i)));
      names.emplace_back(humanSegmentKind(static_cast<HumanSegment>(i)));
    }
    for (size_t k = 0; k < sf.size(); ++k) {
      const std::string s = sf.at(k).asString();
      bool any = false;
      for (int i = 0; i < kHumanSegments; ++i)
        if (s == humanSegmentName(static_cast<HumanSegment>(i)) || s == humanSegmentKind(static_cast<HumanSegment>(i)))
          any = o.body.enabled[static_cast<size_t>(i)] = true;
      if (!any) {
        const std::string close = detail::closestMatch(s, names);
        sf.at(k).failValue(s, "not a body part (docs/humans.md)" + (close.empty() ? std::string() : "; did you mean '" + close + "'?"));
      }
    }
  }
  if (live) {
    const YamlField sf = h["source"];
    const std::string endpoint = sf.asString();
    const std::string problem = tcpEndpointProblem(endpoint);
    if (!problem.empty()) sf.failValue(endpoint, problem);
    bool sensor_clock = false;
    if (h.has("clock")) {
      const std::string ck = h["clock"].asString();
      if (ck != "arrival" && ck != "sensor") h["clock"].failValue(ck, "must be arrival or sensor");
      sensor_clock = ck == "sensor";
    }
    auto track = std::make_shared<LiveHumanTrack>(o, name);
    for (const HumanSegmentSpec& sp : track->segments()) {
      const std::string body = name + "/" + humanSegmentName(sp.segment);
      if (c.scene.bodyIndex(body) >= 0) b["name"].failValue(name, "two environment bodies have the name " + body);
    }
    HumanBodies hb = addLivePersonToScene(c.scene, name, track, endpoint);
    hb.sensor_clock = sensor_clock;
    addPersonBodies(b, std::move(hb), c);
    return;
  }
  // The recording, relative to the scenario file.
  const YamlField ff = h["file"];
  const fs::path fp(ff.asString());
  const std::string path = (fp.is_relative() && !base_dir.empty() ? fs::path(base_dir) / fp : fp).lexically_normal().string();
  if (!fs::exists(path)) ff.failValue(ff.asString(), "no such recording (looked for " + path + ")");
  auto track = std::make_shared<const HumanTrack>(readRecording(path, ro), o, path);
  if (track->segments().empty())
    h.fail("the recording gives no body part to track (" + (track->notes().empty() ? std::string("no joints") : track->notes().back()) + ")");
  // Is the placed person plausible? A warning per failed check, naming the field most likely at fault.
  for (const PlacementCheck& pc : checkPlacement(track->recording(), o.placement.sensor, c.model.base().translation())) {
    if (pc.ok) continue;
    // The field: sensor.axes for an upside-down or lying person, sensor.xyz for a far one, else the file's unit.
    auto field = [&](const char* key, const char* sub) -> std::pair<std::string, int> {
      if (!h.has(key)) return {h.path() + "." + key, h.line()};
      const YamlField k = h[key];
      if (sub && k.isMap() && k.has(sub)) return {k[sub].path(), k[sub].line()};
      return {k.path(), k.line()};
    };
    const auto [path_, line_] = pc.check == "head_above_pelvis" && pc.value < pc.low ? field("sensor", "axes")
                                : pc.check == "distance"                             ? field("sensor", "xyz")
                                : h.has("length_scale")                              ? field("length_scale", nullptr)
                                                                                     : field("file", nullptr);
    c.warnings.emplace_back(h.source(), line_, path_, formatNumber(pc.value), "person '" + name + "': " + pc.check + ": " + pc.message);
  }
  for (const HumanSegmentSpec& sp : track->segments()) {
    const std::string body = name + "/" + humanSegmentName(sp.segment);
    if (c.scene.bodyIndex(body) >= 0) b["name"].failValue(name, "two environment bodies have the name " + body);
  }
  addPersonBodies(b, addPersonToScene(c.scene, name, track), c);
}

void environment(const YamlField& f, SimulationConfig& c, const std::string& base_dir) {
  f.requireSequence();
  for (size_t i = 0; i < f.size(); ++i) {
    const YamlField b = f.at(i);
    b.requireMap();
    b.checkKeys({"name", "shape", "pose", "fixed", "motion", "appear_at", "disappear_at", "human", "buffer"});
    if (b.has("human")) {
      const std::string name = b["name"].asString();
      for (const EnvironmentBody& e : c.scene.bodies)
        if (e.name == name || e.name.rfind(name + "/", 0) == 0) b["name"].failValue(name, "two environment bodies have this name");
      humanEntry(b, name, base_dir, c);
      continue;
    }
    EnvironmentBody eb;
    eb.name = b["name"].asString();
    if (c.scene.bodyIndex(eb.name) >= 0) b["name"].failValue(eb.name, "two environment bodies have this name");
    eb.shape = shape(b["shape"]);
    if (b.has("pose")) eb.pose = detail::parsePose(b["pose"]);
    if (b.has("fixed")) eb.fixed = b["fixed"].asBool();
    if (b.has("buffer")) eb.buffer = positive(b["buffer"]);
    BodyScript s;
    if (b.has("motion")) {
      const YamlField mf = b["motion"];
      const std::string type = mf["type"].asString();
      if (type == "static") {
        mf.checkKeys({"type"});
      } else if (type == "path") {
        // Read in place (a YAML::Clone would lose the line marks of every node in it).
        s.path = trajectory(mf, 3, nullptr, true);
        if (eb.fixed) mf.fail("a fixed body cannot move");
      } else {
        mf["type"].failValue(type, "unknown motion; expected static or path");
      }
    }
    if (b.has("appear_at")) s.appear_at = b["appear_at"].asDouble();
    if (b.has("disappear_at")) s.disappear_at = b["disappear_at"].asDouble();
    if (s.disappear_at <= s.appear_at) b["disappear_at"].fail("disappear_at must come after appear_at");
    c.scene.bodies.push_back(eb);
    c.scripts.push_back(std::move(s));
  }
}

}  // namespace

std::string resolvedScenarioText(const std::string& yaml, const std::string& source, const ScenarioOverrides& overrides,
                                 const LiveSources& live) {
  YAML::Emitter out;
  out << parseDocument(yaml, source, overrides, live);
  return std::string(out.c_str()) + "\n";
}

namespace {

// A stiffness k and damping b that the control rate can integrate: ω Δt ≤ 0.5 with ω = √k, and b Δt ≤ 1
// (explicit integration of r̈ = −b ṙ − k r, and of the task's impedance, diverges well before ω Δt = 2;
// docs/reliability.md). The error names the field the user wrote: the gain, the bandwidth it came from, or
// the control rate when the gains are the defaults.
void checkIntegrable(const YamlField& root, const char* section, const char* k_key, double k, const char* b_key, double b,
                     double rate) {
  const double dt = 1 / rate;
  const double wdt = std::sqrt(k) * dt, bdt = b * dt;
  if (wdt <= 0.5 && bdt <= 1) return;
  const bool stiff = wdt > 0.5;
  const char* key = stiff ? k_key : b_key;
  const std::string problem =
      std::string(stiff ? k_key : b_key) + " " + formatSignificant(stiff ? k : b) + " is " +
      (stiff ? "a bandwidth √" + std::string(k_key) + " of " + formatSignificant(std::sqrt(k)) + " rad/s"
             : std::string("a damping rate of ") + formatSignificant(b) + " 1/s") +
      ", more than " + number(rate) + " Hz control integrates (" +
      (stiff ? "ω Δt = " + formatSignificant(wdt, 3) + ", at most 0.5" : "b Δt = " + formatSignificant(bdt, 3) + ", at most 1") +
      "): lower it or raise rates.control";
  if (root.has(section)) {
    const YamlField s = root[section];
    if (s.isMap()) {
      for (const char* alt : {key, stiff ? "bandwidth" : "damping_ratio", "bandwidth", "bandwidth_hz", "omega"})
        if (s.has(alt)) s[alt].failValue(s[alt].node().Scalar(), problem);
    }
  }
  if (root.has("rates") && root["rates"].isMap() && root["rates"].has("control"))
    root["rates"]["control"].failValue(root["rates"]["control"].node().Scalar(), problem);
  root.fail(problem);
}

SimulationConfig configFromDocument(const YAML::Node& doc, const std::string& source, const std::string& base_dir) {
  const YamlField root(source, doc, "");
  root.checkKeys({"name", "description", "robot", "base", "initial", "duration", "rates", "plant", "risk", "controller",
                  "nominal", "environment", "output", "metrics", "ssm"});
  SimulationConfig c;
  c.source = source;
  c.name = root.has("name") ? root["name"].asString() : fs::path(source).stem().string();
  // The robot: a built-in name, or a file relative to the scenario; or a map of that (`model`), another
  // sidecar and limits to override.
  {
    const YamlField rf = root["robot"];
    if (rf.isMap()) rf.checkKeys({"model", "sidecar", "acceleration_limits", "velocity_limits", "effort_limits", "jerk_limits"});
    const YamlField mf = rf.isMap() ? rf["model"] : rf;
    std::string spec = mf.asString();
    bool builtin = false;
    for (const auto& b : builtinRobotNames()) builtin |= spec == b;
    if (!builtin) {
      const fs::path p(spec);
      spec = (p.is_relative() ? fs::path(base_dir) / p : p).string();
      if (!fs::exists(spec)) mf.failValue(mf.asString(), "no built-in robot and no file with this name (looked for " + spec + ")");
    }
    std::string sidecar;
    if (rf.isMap() && rf.has("sidecar")) {
      const YamlField sf = rf["sidecar"];
      const fs::path p(sf.asString());
      sidecar = (p.is_relative() ? fs::path(base_dir) / p : p).string();
      if (!fs::exists(sidecar)) sf.failValue(sf.asString(), "no such sidecar file (looked for " + sidecar + ")");
    }
    LoadedRobot r = sidecar.empty() ? loadRobotWithUrdf(spec) : loadRobotWithSidecar(spec, sidecar);
    c.model = std::move(r.model);
    if (const std::string w = robotSizeWarning(c.model); !w.empty()) c.warnings.emplace_back(source, mf.line(), mf.path(), mf.asString(), w);
    c.urdf_text = std::move(r.urdf_text);
    c.urdf_source = std::move(r.urdf_source);
    if (rf.isMap()) {
      for (const auto& [key, which] : {std::pair{"acceleration_limits", Model::Limit::Acceleration},
                                       std::pair{"velocity_limits", Model::Limit::Velocity}, std::pair{"effort_limits", Model::Limit::Effort},
                                       std::pair{"jerk_limits", Model::Limit::Jerk}}) {
        if (!rf.has(key)) continue;
        const YamlField lf = rf[key];
        lf.requireMap();
        for (const std::string& joint : lf.keys()) {
          const auto& names = c.model.dofNames();
          const auto it = std::find(names.begin(), names.end(), joint);
          if (it == names.end()) {
            std::string close = detail::closestMatch(joint, names);
            for (const std::string& nm : names)  // "elbow" for "elbow_joint"
              if (close.empty() && nm.find(joint) != std::string::npos) close = nm;
            lf.failValue(joint, "not a joint of the robot" + (close.empty() ? std::string() : "; did you mean '" + close + "'?"));
          }
          const std::string text = lf[joint].isScalar() ? lf[joint].node().Scalar() : "";
          const bool none = text == ".inf" || text == ".Inf" || text == ".INF" || text == "inf";  // no limit
          const double value = none ? std::numeric_limits<double>::infinity() : positive(lf[joint]);
          c.model = c.model.withLimit(static_cast<int>(it - names.begin()), which, value, source);
        }
      }
    }
  }
  if (root.has("base")) c.model = c.model.withBase(detail::parsePose(root["base"]) * c.model.base());
  c.q0 = c.model.home();
  c.qd0 = Eigen::VectorXd::Zero(c.model.dof());
  if (root.has("initial")) {
    const YamlField in = root["initial"];
    in.checkKeys({"q", "qd"});
    if (in.has("q")) c.q0 = jointValues(in["q"], c.model, "joint values");
    if (in.has("qd")) c.qd0 = jointVelocities(in["qd"], c.model);
    for (int d = 0; d < c.model.dof(); ++d)
      if (c.q0[d] < c.model.lowerLimits()[d] || c.q0[d] > c.model.upperLimits()[d])
        in["q"].failValue(number(c.q0[d]), "joint " + c.model.dofNames()[static_cast<size_t>(d)] + " starts outside its limits");
    for (int d = 0; d < c.model.dof(); ++d)
      if (std::abs(c.qd0[d]) > c.model.velocityLimits()[d])
        in["qd"].failValue(number(c.qd0[d]), "joint " + c.model.dofNames()[static_cast<size_t>(d)] + " starts faster than its velocity limit (" +
                                                 formatSignificant(c.model.velocityLimits()[d]) + " rad/s)");
  }
  c.duration = positiveAtMost(root["duration"], kMaxDuration, "s");
  if (root.has("rates")) c.rates = rates(root["rates"]);
  {
    // Bounded work (docs/reliability.md): control cycles and log rows, and at least one cycle.
    const YamlField df = root["duration"];
    const auto count = [](double v) { return std::to_string(std::llround(v)); };
    if (c.duration * c.rates.control > kMaxControlCycles)
      df.failValue(df.node().Scalar(), "at rates.control " + number(c.rates.control) + " Hz this is " + count(c.duration * c.rates.control) +
                                           " control cycles, more than the " + count(kMaxControlCycles) + " a run may take");
    if (c.duration * c.rates.log > kMaxLogRows)
      df.failValue(df.node().Scalar(), "at rates.log " + number(c.rates.log) + " Hz this is " + count(c.duration * c.rates.log) +
                                           " log rows, more than the " + count(kMaxLogRows) + " a run may write");
    if (c.duration * c.rates.control < 1)
      df.failValue(df.node().Scalar(), "shorter than one control cycle (" + number(1 / c.rates.control) + " s)");
  }
  if (root.has("plant")) {
    const YamlField pf = root["plant"];
    pf.checkKeys({"type", "torque_gain", "velocity_gain", "saturate"});
    c.plant = choice<PlantKind>(pf["type"]);
    if (pf.has("torque_gain")) c.torque_gain = positive(pf["torque_gain"]);
    if (pf.has("velocity_gain")) c.velocity_gain = positive(pf["velocity_gain"]);
    if (pf.has("saturate")) c.saturate = pf["saturate"].asBool();
    if (c.plant == PlantKind::MuJoCo && c.urdf_text.empty())
      pf["type"].failValue("mujoco", "the MuJoCo plant needs a robot described by a URDF");
  }
  if (root.has("risk")) c.risk = risk(root["risk"]);
  if (root.has("controller")) controller(root["controller"], c);
  else {
    c.transpose_jacobian.k_r = c.vic.gains.k_r;
    c.transpose_jacobian.b_r = c.vic.gains.b_r;
  }
  c.nominal.joint = JointImpedance::critical(c.model.dof(), 4.0);
  c.nominal.joint_setpoint = c.q0;
  if (root.has("nominal")) nominal(root["nominal"], c);
  if (root.has("environment")) environment(root["environment"], c, base_dir);
  if (root.has("ssm")) ssm(root["ssm"], c);
  // The people SSM measures to: the tracked people's segments (none: every moving body, simulator.hpp).
  for (const HumanBodies& h : c.humans) c.ssm.bodies.insert(c.ssm.bodies.end(), h.bodies.begin(), h.bodies.end());
  if (c.avoidance == AvoidanceKind::Ssm && !root.has("ssm") && c.ssm.decelerationFromLimits()) {
    bool any = false;
    for (int j = 0; j < c.model.dof(); ++j) any |= std::isfinite(c.model.accelerationLimits()[j]);
    if (!any) root.fail("controller.type ssm on a robot without joint acceleration limits needs ssm.deceleration [m/s²]");
  }
  if (root.has("metrics")) {
    const YamlField mf = root["metrics"];
    mf.checkKeys({"from", "to"});
    if (mf.has("from")) c.metrics.from = nonNegative(mf["from"]);
    if (mf.has("to")) c.metrics.to = positive(mf["to"]);
    if (c.metrics.to < c.metrics.from)
      mf["to"].failValue(mf["to"].node().Scalar(), "the window ends before it starts (from " + number(c.metrics.from) + " s)");
    if (c.metrics.from > c.duration)
      mf["from"].failValue(mf["from"].node().Scalar(), "the window starts after the run ends (duration " + number(c.duration) + " s)");
  }
  if (root.has("output")) {
    const YamlField of = root["output"];
    of.checkKeys({"pairs"});
    if (of.has("pairs")) c.record_pairs = of["pairs"].asBool();
  }
  // Gains the control rate can integrate.
  checkIntegrable(root, "controller", "k_r", c.vic.gains.k_r, "b_r", c.vic.gains.b_r, c.rates.control);
  if (c.avoidance == AvoidanceKind::TransposeJacobian)
    checkIntegrable(root, "controller", "k_x", c.transpose_jacobian.k_x, "b_x", c.transpose_jacobian.b_x, c.rates.control);
  if (c.nominal.kind == NominalTaskParams::Kind::CartesianImpedance) {
    checkIntegrable(root, "nominal", "k_x", c.nominal.cartesian.k_x, "b_x", c.nominal.cartesian.b_x, c.rates.control);
    checkIntegrable(root, "nominal", "k_w", c.nominal.cartesian.k_w, "b_w", c.nominal.cartesian.b_w, c.rates.control);
  } else if (c.nominal.kind == NominalTaskParams::Kind::JointImpedance && c.nominal.joint.stiffness.size() > 0) {
    checkIntegrable(root, "nominal", "stiffness", c.nominal.joint.stiffness.maxCoeff(), "damping", c.nominal.joint.damping.maxCoeff(),
                    c.rates.control);
  }
  // Names the options refer to must exist (the risk space checks again, without lines).
  if (root.has("risk") && root["risk"].has("excluded")) {
    const YamlField ex = root["risk"]["excluded"];
    for (size_t i = 0; i < ex.size(); ++i)
      for (size_t j = 0; j < 2; ++j) {
        const YamlField nf = ex.at(i).at(j);
        const std::string name = nf.asString();
        if (c.model.linkIndex(name) < 0 && c.scene.bodyIndex(name) < 0)
          nf.failValue(name, "neither a link of the robot nor an environment body");
      }
    for (size_t i = 0; i < ex.size(); ++i)
      if (c.model.linkIndex(ex.at(i).at(0).asString()) < 0 && c.model.linkIndex(ex.at(i).at(1).asString()) < 0)
        ex.at(i).failValue("[" + ex.at(i).at(0).asString() + ", " + ex.at(i).at(1).asString() + "]",
                           "a pair needs a link of the robot: two environment bodies never form a pair");
  }
  return c;
}

// "environment.0.appear_at" -> "environment[0].appear_at" (the field paths of errors).
std::string overrideFieldPath(const std::string& key) {
  std::string out, part;
  std::stringstream ss(key);
  while (std::getline(ss, part, '.')) {
    const bool index = !out.empty() && !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
    out += index ? "[" + part + "]" : (out.empty() ? "" : ".") + part;
  }
  return out;
}

}  // namespace

namespace {

// An error (or warning) on a field an override set (or created) is not in the file: yaml-cpp marks the nodes
// it parsed from the override's text as line 1, and new keys have no line (the enclosing map's would be
// reported). Such errors get no line and name the override instead; others stay as they are.
InputError attributed(const InputError& e, const std::string& source, const ScenarioOverrides& overrides) {
  if (e.source() == source)
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
      const std::string path = overrideFieldPath(it->first);
      const std::string& f = e.field();
      if (f == path || f.rfind(path + ".", 0) == 0 || f.rfind(path + "[", 0) == 0)
        return InputError(source, 0, f, e.value(), e.problem() + " (from --set " + printable(it->first) + "=" + printable(it->second) + ")");
    }
  return e;
}

}  // namespace

SimulationConfig loadScenarioString(const std::string& yaml, const std::string& source, const std::string& base_dir,
                                    const ScenarioOverrides& overrides, const LiveSources& live) {
  const YAML::Node doc = parseDocument(yaml, source, overrides, live);
  try {
    SimulationConfig c = configFromDocument(doc, source, base_dir);
    for (InputError& w : c.warnings) w = attributed(w, source, overrides);
    return c;
  } catch (const InputError& e) {
    if (e.source() == source && !overrides.empty()) {
      const InputError a = attributed(e, source, overrides);
      if (a.line() != e.line() || a.problem() != e.problem()) throw a;
    }
    throw;
  }
}

SimulationConfig loadScenario(const std::string& path, const ScenarioOverrides& overrides, const LiveSources& live) {
  return loadScenarioString(readInputFile(path, "scenario", kMaxDescriptionBytes), path, fs::path(path).parent_path().string(), overrides, live);
}

}  // namespace riskspace
