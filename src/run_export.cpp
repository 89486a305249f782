// A run folder as an MCAP file (include/riskspace/run_export.hpp, docs/mcap.md). The robot is placed by the
// logged q through the scenario's model (as the report does); the environment bodies by their logged
// end points, oriented as at rest; the witness lines are pairs.csv's.
#include "riskspace/run_export.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <variant>
#include <vector>

#include "riskspace/controller.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/mcap.hpp"
#include "riskspace/mesh.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// ---- Foxglove's schemas (the subset of fields written), as JSON Schema ----

json timeSchema() {
  return {{"type", "object"},
          {"properties", {{"sec", {{"type", "integer"}, {"minimum", 0}}}, {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
}
json vec3Schema() {
  return {{"type", "object"}, {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}, {"z", {{"type", "number"}}}}}};
}
json quatSchema() {
  return {{"type", "object"},
          {"properties", {{"x", {{"type", "number"}}}, {"y", {{"type", "number"}}}, {"z", {{"type", "number"}}}, {"w", {{"type", "number"}}}}}};
}
json poseSchema() { return {{"type", "object"}, {"properties", {{"position", vec3Schema()}, {"orientation", quatSchema()}}}}; }
json colorSchema() {
  return {{"type", "object"},
          {"properties", {{"r", {{"type", "number"}}}, {"g", {{"type", "number"}}}, {"b", {{"type", "number"}}}, {"a", {{"type", "number"}}}}}};
}
json arrayOf(json item) { return {{"type", "array"}, {"items", std::move(item)}}; }

std::string sceneUpdateSchema() {
  const json shaped = {{"type", "object"}, {"properties", {{"pose", poseSchema()}, {"size", vec3Schema()}, {"color", colorSchema()}}}};
  json cylinder = shaped;
  cylinder["properties"]["bottom_scale"] = {{"type", "number"}};
  cylinder["properties"]["top_scale"] = {{"type", "number"}};
  const json line = {{"type", "object"},
                     {"properties",
                      {{"type", {{"type", "integer"}, {"description", "0 line strip, 1 line loop, 2 line list"}}},
                       {"pose", poseSchema()},
                       {"thickness", {{"type", "number"}}},
                       {"scale_invariant", {{"type", "boolean"}}},
                       {"points", arrayOf(vec3Schema())},
                       {"color", colorSchema()},
                       {"colors", arrayOf(colorSchema())},
                       {"indices", arrayOf({{"type", "integer"}})}}}};
  const json triangles = {{"type", "object"},
                          {"properties",
                           {{"pose", poseSchema()},
                            {"points", arrayOf(vec3Schema())},
                            {"color", colorSchema()},
                            {"colors", arrayOf(colorSchema())},
                            {"indices", arrayOf({{"type", "integer"}})}}}};
  const json kv = {{"type", "object"}, {"properties", {{"key", {{"type", "string"}}}, {"value", {{"type", "string"}}}}}};
  const json entity = {{"type", "object"},
                       {"properties",
                        {{"timestamp", timeSchema()},
                         {"frame_id", {{"type", "string"}}},
                         {"id", {{"type", "string"}}},
                         {"lifetime", timeSchema()},
                         {"frame_locked", {{"type", "boolean"}}},
                         {"metadata", arrayOf(kv)},
                         {"arrows", arrayOf({{"type", "object"}})},
                         {"cubes", arrayOf(shaped)},
                         {"spheres", arrayOf(shaped)},
                         {"cylinders", arrayOf(cylinder)},
                         {"lines", arrayOf(line)},
                         {"triangles", arrayOf(triangles)},
                         {"texts", arrayOf({{"type", "object"}})},
                         {"models", arrayOf({{"type", "object"}})}}}};
  const json deletion = {{"type", "object"},
                         {"properties",
                          {{"timestamp", timeSchema()},
                           {"type", {{"type", "integer"}, {"description", "0 matching id, 1 all"}}},
                           {"id", {{"type", "string"}}}}}};
  const json s = {{"title", "foxglove.SceneUpdate"},
                  {"description", "An update to the entities displayed in a 3D scene"},
                  {"type", "object"},
                  {"properties", {{"deletions", arrayOf(deletion)}, {"entities", arrayOf(entity)}}}};
  return s.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string frameTransformsSchema() {
  const json tf = {{"type", "object"},
                   {"properties",
                    {{"timestamp", timeSchema()},
                     {"parent_frame_id", {{"type", "string"}}},
                     {"child_frame_id", {{"type", "string"}}},
                     {"translation", vec3Schema()},
                     {"rotation", quatSchema()}}}};
  const json s = {{"title", "foxglove.FrameTransforms"},
                  {"description", "A list of transforms"},
                  {"type", "object"},
                  {"properties", {{"transforms", arrayOf(tf)}}}};
  return s.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string objectSchema(const std::string& title, const std::vector<std::string>& fields, const json& field_schema) {
  json props = {{"timestamp", timeSchema()}};
  for (const auto& f : fields) props[f] = field_schema;
  const json s = {{"title", title}, {"type", "object"}, {"properties", props}};
  return s.dump(-1, ' ', false, json::error_handler_t::replace);
}

// ---- message pieces ----

json stamp(double t) {
  const double ns = std::round(std::max(0.0, t) * 1e9);
  const auto total = static_cast<std::uint64_t>(ns);
  return {{"sec", total / 1000000000ull}, {"nsec", total % 1000000000ull}};
}
std::uint64_t nanoseconds(double t) { return static_cast<std::uint64_t>(std::round(std::max(0.0, t) * 1e9)); }
// Geometry to 10 µm and unit quaternions to 10⁻⁶ (what a display needs; a third of the file's size): the
// series keep every digit.
double finite(double v) { return std::isfinite(v) ? std::round(v * 1e5) / 1e5 : 0.0; }
double unit(double v) { return std::isfinite(v) ? std::round(v * 1e6) / 1e6 : 0.0; }
json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json vec3(const Eigen::Vector3d& v) { return {{"x", finite(v.x())}, {"y", finite(v.y())}, {"z", finite(v.z())}}; }
json quat(const Eigen::Quaterniond& q) { return {{"x", unit(q.x())}, {"y", unit(q.y())}, {"z", unit(q.z())}, {"w", unit(q.w())}}; }
json pose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) { return {{"position", vec3(p)}, {"orientation", quat(q)}}; }
json color(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }
json size3(double x, double y, double z) { return {{"x", finite(x)}, {"y", finite(y)}, {"z", finite(z)}}; }

json entity(double t, const std::string& id, const std::string& group) {
  return {{"timestamp", stamp(t)},        {"frame_id", "world"},       {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}}, {"frame_locked", false},
          {"metadata", json::array({{{"key", "group"}, {"value", group}}})},
          {"arrows", json::array()},      {"cubes", json::array()},    {"spheres", json::array()},
          {"cylinders", json::array()},   {"lines", json::array()},    {"triangles", json::array()},
          {"texts", json::array()},       {"models", json::array()}};
}

// The triangles of a convex body's hull (its vertices in its own frame), for a TriangleListPrimitive.
std::vector<Eigen::Vector3d> hullTriangles(const std::vector<Eigen::Vector3d>& vertices) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& tri : convexHullTriangles(vertices))
    for (int k : tri) out.push_back(vertices[static_cast<size_t>(k)]);
  return out;
}

// One body as primitives of an entity: a capsule as a cylinder and two spheres, a sphere, a box as a cube,
// a point as a 1 cm sphere (or its radius), a convex body as its hull's triangles.
void addShape(json& e, const WorldShape& w, const json& rgba, const std::vector<Eigen::Vector3d>* hull_tris) {
  switch (w.kind) {
    case ShapeKind::Capsule: {
      const Eigen::Vector3d d = w.b - w.a;
      const double len = d.norm();
      const Eigen::Quaterniond q = len > 1e-12 ? Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / len)
                                               : Eigen::Quaterniond::Identity();
      const double dia = 2 * w.radius;
      e["cylinders"].push_back({{"pose", pose(0.5 * (w.a + w.b), q)},
                                {"size", size3(dia, dia, len)},
                                {"bottom_scale", 1.0},
                                {"top_scale", 1.0},
                                {"color", rgba}});
      for (const Eigen::Vector3d& c : {w.a, w.b})
        e["spheres"].push_back({{"pose", pose(c, Eigen::Quaterniond::Identity())}, {"size", size3(dia, dia, dia)}, {"color", rgba}});
      break;
    }
    case ShapeKind::Sphere:
    case ShapeKind::Point: {
      const double dia = w.radius > 0 ? 2 * w.radius : 0.01;
      e["spheres"].push_back({{"pose", pose(w.a, Eigen::Quaterniond::Identity())}, {"size", size3(dia, dia, dia)}, {"color", rgba}});
      break;
    }
    case ShapeKind::Box:
      e["cubes"].push_back({{"pose", pose(w.a, Eigen::Quaterniond(w.R))},
                            {"size", size3(2 * w.half.x(), 2 * w.half.y(), 2 * w.half.z())},
                            {"color", rgba}});
      break;
    case ShapeKind::Convex: {
      json pts = json::array();
      if (hull_tris)
        for (const auto& p : *hull_tris) pts.push_back(vec3(p));
      e["triangles"].push_back({{"pose", pose(w.a, Eigen::Quaterniond(w.R))},
                                {"points", pts},
                                {"color", rgba},
                                {"colors", json::array()},
                                {"indices", json::array()}});
      break;
    }
  }
}

// Green (r_+ = 0) to red (r_+ = 1).
json riskColor(double r) {
  const double x = std::clamp(std::isfinite(r) ? r : 1.0, 0.0, 1.0);
  return color(x, 1.0 - x, 0.0, 1.0);
}

struct Group {
  const char* name;
  std::vector<const char*> columns;
};
const std::vector<Group>& groups() {
  static const std::vector<Group> g = {
      {"distance", {"min_distance", "min_self_distance", "min_joint_margin", "contacts"}},
      {"risk", {"r_plus_norm", "m", "in_layer", "saturated", "stale"}},
      {"singular_values", {"sigma_min", "b_f"}},
      {"tracking", {"tracking_error", "tool_x", "tool_y", "tool_z", "ref_x", "ref_y", "ref_z"}},
      {"ssm", {"ssm_margin", "ssm_separation", "ssm_distance", "speed_scale"}},
  };
  return g;
}

}  // namespace

std::string seriesGroupOf(const std::string& column) {
  if (column == "t") return "";
  if (column == "status" || column == "region") return "risk";
  for (const Group& g : groups())
    for (const char* c : g.columns)
      if (column == c) return g.name;
  for (const char* p : {"q_", "qd_", "qdd_"})
    if (column.rfind(p, 0) == 0) return "joints";
  return "";  // a body column
}

McapExportResult exportRunToMcap(const std::string& run_dir, const std::string& mcap_file, const McapExportOptions& options) {
  if (!(options.scene_rate_hz >= 0) || !std::isfinite(options.scene_rate_hz))
    throw InputError(mcap_file, 0, "--scene-rate", formatNumber(options.scene_rate_hz), "must be 0 (every row) or a positive rate [Hz]");
  const RunFolder folder = readRunFolder(run_dir);
  const TimeSeries& ts = folder.series;
  if (ts.rows() == 0) throw InputError(ts.source(), 2, "rows", "", "no samples to export");
  std::string base = folder.run.scenario_dir;
  if (base.empty() || !fs::exists(base)) base = fs::path(folder.run.source).parent_path().string();
  const SimulationConfig config = loadScenarioString(folder.scenario_yaml, (fs::path(run_dir) / "scenario.yaml").string(), base);
  const Model& model = config.model;
  const RiskSpace space(model, config.scene, config.risk);
  KinematicsWorkspace kin(model);
  SceneState rest(config.scene);
  const int nr = static_cast<int>(space.robotBodies().size()), ne = static_cast<int>(config.scene.bodies.size());

  std::vector<bool> human(static_cast<size_t>(ne), false);
  for (const auto& h : config.humans)
    for (int b : h.bodies) human[static_cast<size_t>(b)] = true;
  const bool any_human = std::find(human.begin(), human.end(), true) != human.end();
  const bool any_other = std::find(human.begin(), human.end(), false) != human.end();

  std::vector<int> links;
  for (int l = 0; l < model.numLinks(); ++l)
    if (!model.support(l).empty() || l == 0) links.push_back(l);

  // Convex bodies: their hull's triangles, once.
  std::vector<std::vector<Eigen::Vector3d>> robot_hull(static_cast<size_t>(nr)), env_hull(static_cast<size_t>(ne));
  forwardKinematics(model, kin, config.q0);
  for (int i = 0; i < nr; ++i) {
    const WorldShape w = robotWorldShape(space, kin, i);
    if (w.kind == ShapeKind::Convex && w.hull) robot_hull[static_cast<size_t>(i)] = hullTriangles(w.hull->vertices);
  }
  for (int e = 0; e < ne; ++e) {
    const WorldShape w = environmentWorldShape(space, rest, e);
    if (w.kind == ShapeKind::Convex && w.hull) env_hull[static_cast<size_t>(e)] = hullTriangles(w.hull->vertices);
  }

  McapWriter mcap(mcap_file);
  McapExportResult result;
  const std::uint16_t scene_schema = mcap.addSchema("foxglove.SceneUpdate", "jsonschema", sceneUpdateSchema());
  const std::uint16_t tf_schema = mcap.addSchema("foxglove.FrameTransforms", "jsonschema", frameTransformsSchema());
  std::map<std::string, std::uint16_t> channel;
  auto addChannel = [&](const std::string& topic, std::uint16_t schema, const std::string& schema_name) {
    channel[topic] = mcap.addChannel(schema, topic, "json");
    result.schema_of[topic] = schema_name;
    result.per_topic[topic] = 0;
  };
  addChannel("/robot/bodies", scene_schema, "foxglove.SceneUpdate");
  if (any_human) addChannel("/people/bodies", scene_schema, "foxglove.SceneUpdate");
  if (any_other) addChannel("/environment/bodies", scene_schema, "foxglove.SceneUpdate");
  addChannel("/tf", tf_schema, "foxglove.FrameTransforms");
  if (folder.pairs) addChannel("/risk/pairs", scene_schema, "foxglove.SceneUpdate");
  // The series groups: the columns this run has, in the file's order.
  std::map<std::string, std::vector<std::string>> group_columns;
  for (const std::string& c : ts.columns()) {
    const std::string g = seriesGroupOf(c);
    if (!g.empty() && g != "joints") group_columns[g].push_back(c);
  }
  for (auto& [g, cols] : group_columns) {
    const std::string name = "riskspace.series." + g;
    const std::uint16_t s = mcap.addSchema(name, "jsonschema", objectSchema(name, cols, {{"type", {"number", "string", "null"}}}));
    addChannel("/series/" + g, s, name);
  }
  {
    const std::string name = "riskspace.series.joints";
    const json per_dof = {{"type", "object"}, {"additionalProperties", {{"type", {"number", "null"}}}}};
    addChannel("/series/joints", mcap.addSchema(name, "jsonschema", objectSchema(name, {"q", "qd", "qdd"}, per_dof)), name);
  }
  addChannel("/summary", mcap.addSchema("riskspace.summary", "jsonschema", R"({"title":"riskspace.summary","type":"object"})"),
             "riskspace.summary");
  addChannel("/run", mcap.addSchema("riskspace.run", "jsonschema", R"({"title":"riskspace.run","type":"object"})"), "riskspace.run");

  auto put = [&](const std::string& topic, double t, const json& msg) {
    const std::string text = msg.dump(-1, ' ', false, json::error_handler_t::replace);
    const std::uint64_t ns = nanoseconds(t);
    mcap.write(channel.at(topic), ns, ns, text);
    ++result.per_topic[topic];
  };

  const std::vector<double>& t = ts["t"];
  const size_t n = ts.rows();
  // Once, at the start: the summary and what the run was.
  put("/summary", t.front(), json::parse(summaryJson(folder.summary)));
  {
    std::ifstream in(fs::path(run_dir) / "run.json");
    std::stringstream ss;
    ss << in.rdbuf();
    put("/run", t.front(), json::parse(ss.str()));
  }

  std::map<double, std::vector<size_t>> pairs_at;
  if (folder.pairs)
    for (size_t i = 0; i < folder.pairs->size(); ++i)
      if (!std::isnan((*folder.pairs)[i].t)) pairs_at[(*folder.pairs)[i].t].push_back(i);

  std::vector<const std::vector<double>*> qcol, qdcol, qddcol;
  for (const auto& d : model.dofNames()) {
    qcol.push_back(&ts["q_" + d]);
    qdcol.push_back(&ts["qd_" + d]);
    qddcol.push_back(&ts["qdd_" + d]);
  }
  struct EnvCols {
    const std::vector<double>*vis, *ax, *ay, *az, *bx, *by, *bz;
  };
  std::vector<EnvCols> ec;
  for (const auto& b : config.scene.bodies)
    ec.push_back({&ts[b.name + "_visible"], &ts[b.name + "_ax"], &ts[b.name + "_ay"], &ts[b.name + "_az"], &ts[b.name + "_bx"],
                  &ts[b.name + "_by"], &ts[b.name + "_bz"]});
  // Column lookups for the series, with the word columns' text.
  std::map<std::string, const std::vector<double>*> numeric;
  for (const auto& [g, cols] : group_columns)
    for (const auto& c : cols)
      if (!isWordColumn(c)) numeric[c] = &ts[c];

  const json robot_rgba = color(0.30, 0.55, 0.85, 0.8), human_rgba = color(0.95, 0.60, 0.20, 0.8),
             env_rgba = color(0.6, 0.6, 0.6, 0.6);
  // The scene rows: every stride-th and the last.
  const double log_dt = n > 1 ? (t.back() - t.front()) / static_cast<double>(n - 1) : 0.0;
  size_t stride = 1;
  if (options.scene_rate_hz > 0 && log_dt > 0)
    stride = std::max<size_t>(1, static_cast<size_t>(std::llround(1.0 / (options.scene_rate_hz * log_dt))));
  Eigen::VectorXd q(model.dof());
  for (size_t row = 0; row < n; ++row) {
    const double tr = t[row];
    const bool scene_row = row % stride == 0 || row + 1 == n;
    if (scene_row) ++result.scene_rows;
    for (int d = 0; d < model.dof(); ++d) q[d] = (*qcol[static_cast<size_t>(d)])[row];
    if (scene_row) forwardKinematics(model, kin, q);

    if (scene_row) {
      json robot = {{"deletions", json::array()}, {"entities", json::array()}};
      for (int i = 0; i < nr; ++i) {
        json e = entity(tr, space.robotBodies()[static_cast<size_t>(i)].name, "robot");
        addShape(e, robotWorldShape(space, kin, i), robot_rgba, &robot_hull[static_cast<size_t>(i)]);
        robot["entities"].push_back(std::move(e));
      }
      put("/robot/bodies", tr, robot);

      json people = {{"deletions", json::array()}, {"entities", json::array()}}, others = people;
      for (int e = 0; e < ne; ++e) {
        const EnvCols& c = ec[static_cast<size_t>(e)];
        const EnvironmentBody& body = config.scene.bodies[static_cast<size_t>(e)];
        json& target = human[static_cast<size_t>(e)] ? people : others;
        if ((*c.vis)[row] != 1.0) {
          target["deletions"].push_back({{"timestamp", stamp(tr)}, {"type", 0}, {"id", body.name}});
          continue;
        }
        WorldShape w = environmentWorldShape(space, rest, e);  // orientation and size: the rest pose's
        w.a = Eigen::Vector3d((*c.ax)[row], (*c.ay)[row], (*c.az)[row]);
        if (std::holds_alternative<Capsule>(body.shape)) w.b = Eigen::Vector3d((*c.bx)[row], (*c.by)[row], (*c.bz)[row]);
        json en = entity(tr, body.name, human[static_cast<size_t>(e)] ? "human" : "environment");
        addShape(en, w, human[static_cast<size_t>(e)] ? human_rgba : env_rgba, &env_hull[static_cast<size_t>(e)]);
        target["entities"].push_back(std::move(en));
      }
      if (any_human) put("/people/bodies", tr, people);
      if (any_other) put("/environment/bodies", tr, others);

      json tfs = json::array();
      for (int l : links) {
        const auto& p = kin.links[static_cast<size_t>(l)].pose;
        tfs.push_back({{"timestamp", stamp(tr)},
                       {"parent_frame_id", "world"},
                       {"child_frame_id", model.link(l).name},
                       {"translation", vec3(p.translation())},
                       {"rotation", quat(Eigen::Quaterniond(p.linear()))}});
      }
      put("/tf", tr, {{"transforms", tfs}});

      if (folder.pairs) {
        json e = entity(tr, "active_pairs", "risk");
        json pts = json::array(), cols = json::array(), meta = e["metadata"];
        const auto it = pairs_at.find(tr);
        if (it != pairs_at.end())
          for (size_t pr : it->second) {
            const PairSample& p = (*folder.pairs)[pr];
            pts.push_back(vec3(p.point_a));
            pts.push_back(vec3(p.point_b));
            cols.push_back(riskColor(p.r_plus));
            cols.push_back(riskColor(p.r_plus));
            meta.push_back({{"key", folder.run.pairs[static_cast<size_t>(p.pair)].name},
                            {"value", "r_plus " + formatSignificant(p.r_plus) + ", d " + formatSignificant(p.distance) + " m"}});
          }
        e["metadata"] = meta;
        e["lines"].push_back({{"type", 2},
                              {"pose", pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity())},
                              {"thickness", 0.004},
                              {"scale_invariant", false},
                              {"points", pts},
                              {"color", color(1, 0, 0, 1)},
                              {"colors", cols},
                              {"indices", json::array()}});
        put("/risk/pairs", tr, {{"deletions", json::array()}, {"entities", json::array({e})}});
      }
    }

    for (const auto& [g, cols] : group_columns) {
      json m = {{"timestamp", stamp(tr)}};
      for (const auto& c : cols) {
        if (c == "status") m[c] = controlStatusName(ts.status()[row]);
        else if (c == "region") m[c] = regionName(ts.region()[row]);
        else m[c] = numberOrNull((*numeric.at(c))[row]);
      }
      put("/series/" + g, tr, m);
    }
    json jq = json::object(), jqd = json::object(), jqdd = json::object();
    for (int d = 0; d < model.dof(); ++d) {
      const std::string& nm = model.dofNames()[static_cast<size_t>(d)];
      jq[nm] = numberOrNull((*qcol[static_cast<size_t>(d)])[row]);
      jqd[nm] = numberOrNull((*qdcol[static_cast<size_t>(d)])[row]);
      jqdd[nm] = numberOrNull((*qddcol[static_cast<size_t>(d)])[row]);
    }
    put("/series/joints", tr, {{"timestamp", stamp(tr)}, {"q", jq}, {"qd", jqd}, {"qdd", jqdd}});
  }
  mcap.close();
  result.rows = n;
  result.scene_stride = stride;
  result.messages = mcap.messageCount();
  result.chunks = mcap.chunkCount();
  result.bytes = fs::file_size(mcap_file);
  return result;
}

}  // namespace riskspace
