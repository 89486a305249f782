// The run folder: its columns (one table for the writer and the reader), RunWriter, readRunFolder.
#include "riskspace/run_folder.hpp"
#include "riskspace/urdf.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- the columns -------------------------------------------------------------------------------------

// timeseries.csv's columns before the per-dof ones: a number of the sample, or a word.
struct SampleColumn {
  const char* name;
  double (*number)(const Sample&);   // nullptr for a word column
  const char* (*word)(const Sample&);
};
const SampleColumn kSampleColumns[] = {
    {"t", [](const Sample& s) { return s.t; }, nullptr},
    {"status", nullptr, [](const Sample& s) { return controlStatusName(s.status); }},
    {"region", nullptr, [](const Sample& s) { return regionName(s.region); }},
    {"m", [](const Sample& s) { return static_cast<double>(s.m); }, nullptr},
    {"in_layer", [](const Sample& s) { return static_cast<double>(s.in_layer); }, nullptr},
    {"r_plus_norm", [](const Sample& s) { return s.r_plus_norm; }, nullptr},
    {"min_distance", [](const Sample& s) { return s.min_distance; }, nullptr},
    {"min_self_distance", [](const Sample& s) { return s.min_self_distance; }, nullptr},
    {"min_joint_margin", [](const Sample& s) { return s.min_joint_margin; }, nullptr},
    {"sigma_min", [](const Sample& s) { return s.sigma_min; }, nullptr},
    {"b_f", [](const Sample& s) { return s.b_f; }, nullptr},
    {"tracking_error", [](const Sample& s) { return s.tracking_error; }, nullptr},
    {"saturated", [](const Sample& s) { return s.saturated ? 1.0 : 0.0; }, nullptr},
    {"contacts", [](const Sample& s) { return static_cast<double>(s.contacts); }, nullptr},
    {"stale", [](const Sample& s) { return s.stale ? 1.0 : 0.0; }, nullptr},
    {"tool_x", [](const Sample& s) { return s.tool.x(); }, nullptr},
    {"tool_y", [](const Sample& s) { return s.tool.y(); }, nullptr},
    {"tool_z", [](const Sample& s) { return s.tool.z(); }, nullptr},
    {"ref_x", [](const Sample& s) { return s.tool_ref.x(); }, nullptr},
    {"ref_y", [](const Sample& s) { return s.tool_ref.y(); }, nullptr},
    {"ref_z", [](const Sample& s) { return s.tool_ref.z(); }, nullptr},
    {"ssm_margin", [](const Sample& s) { return s.ssm_margin; }, nullptr},
    {"ssm_separation", [](const Sample& s) { return s.ssm_separation; }, nullptr},
    {"ssm_distance", [](const Sample& s) { return s.ssm_distance; }, nullptr},
    {"speed_scale", [](const Sample& s) { return s.speed_scale; }, nullptr},
};

// Then one column per dof of each of these, prefix + dof name...
struct DofColumns {
  const char* prefix;
  Eigen::VectorXd Sample::*values;
};
const DofColumns kDofColumns[] = {{"q_", &Sample::q}, {"qd_", &Sample::qd}, {"qdd_", &Sample::qdd}};

// ...then these per environment body, body name + suffix.
struct BodyColumn {
  const char* suffix;
  double (*value)(const Sample&, size_t body);
};
const BodyColumn kBodyColumns[] = {
    {"_visible", [](const Sample& s, size_t b) { return s.body_visible[b] ? 1.0 : 0.0; }},
    {"_ax", [](const Sample& s, size_t b) { return s.body_points[2 * b].x(); }},
    {"_ay", [](const Sample& s, size_t b) { return s.body_points[2 * b].y(); }},
    {"_az", [](const Sample& s, size_t b) { return s.body_points[2 * b].z(); }},
    {"_bx", [](const Sample& s, size_t b) { return s.body_points[2 * b + 1].x(); }},
    {"_by", [](const Sample& s, size_t b) { return s.body_points[2 * b + 1].y(); }},
    {"_bz", [](const Sample& s, size_t b) { return s.body_points[2 * b + 1].z(); }},
};

// pairs.csv's columns: how the writer gets each value and the reader puts it back.
struct PairColumn {
  const char* name;
  double (*get)(const PairSample&);
  void (*set)(PairSample&, double);
};
const PairColumn kPairColumns[] = {
    {"t", [](const PairSample& p) { return p.t; }, [](PairSample& p, double v) { p.t = v; }},
    {"pair", [](const PairSample& p) { return static_cast<double>(p.pair); }, [](PairSample& p, double v) { p.pair = static_cast<int>(v); }},
    {"r_plus", [](const PairSample& p) { return p.r_plus; }, [](PairSample& p, double v) { p.r_plus = v; }},
    {"distance", [](const PairSample& p) { return p.distance; }, [](PairSample& p, double v) { p.distance = v; }},
    {"ax", [](const PairSample& p) { return p.point_a.x(); }, [](PairSample& p, double v) { p.point_a.x() = v; }},
    {"ay", [](const PairSample& p) { return p.point_a.y(); }, [](PairSample& p, double v) { p.point_a.y() = v; }},
    {"az", [](const PairSample& p) { return p.point_a.z(); }, [](PairSample& p, double v) { p.point_a.z() = v; }},
    {"bx", [](const PairSample& p) { return p.point_b.x(); }, [](PairSample& p, double v) { p.point_b.x() = v; }},
    {"by", [](const PairSample& p) { return p.point_b.y(); }, [](PairSample& p, double v) { p.point_b.y() = v; }},
    {"bz", [](const PairSample& p) { return p.point_b.z(); }, [](PairSample& p, double v) { p.point_b.z() = v; }},
};

constexpr ControlStatus kStatuses[] = {ControlStatus::Ok, ControlStatus::NonFiniteState, ControlStatus::NonFiniteScene,
                                       ControlStatus::NonFiniteNominal, ControlStatus::NumericalFailure};
constexpr Region kRegions[] = {Region::Outside, Region::Protected, Region::Boundary};

// Numbers in CSV: 9 significant digits; infinities as "inf" (and read back as such by the plotting tools).
std::string cell(double v) { return formatSignificant(v, 9); }

std::string join(const std::vector<std::string>& fields) {
  std::string out;
  for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// ---- run.json ----------------------------------------------------------------------------------------

RunInfo describeRun(const SimulationConfig& c, const RiskSpace& space) {
  RunInfo r;
  r.scenario = c.name;
  r.source = c.source;
  {
    // Where the scenario's relative paths (robot and recording files) start: what `riskspace report`
    // needs to load the scenario again from the run folder.
    std::error_code ec;
    const fs::path dir = fs::absolute(fs::path(c.source).parent_path(), ec);
    r.scenario_dir = ec ? "" : dir.lexically_normal().string();
  }
  r.robot = c.model.name();
  r.robot_source = c.model.source();
  r.dof_names = c.model.dofNames();
  r.plant = plantKindName(c.plant);
  r.controller = avoidanceKindName(c.avoidance);
  r.rates = c.rates;
  r.duration_s = c.duration;
  r.cartesian_buffer_m = c.risk.cartesian_buffer;
  r.joint_buffer_rad = c.risk.joint_buffer;
  r.sigma_threshold = c.vic.sigma_threshold;
  for (const auto& p : space.pairs()) r.pairs.push_back({p.name, pairKindName(p.kind), p.buffer});
  for (const auto& e : space.excluded()) r.excluded_pairs.push_back({e.a, e.b, e.reason});
  for (const auto& b : c.scene.bodies) r.environment.push_back({b.name, shapeKindName(b.shape), b.fixed});
  for (int i = 0; i < c.model.numLinks(); ++i) r.links.push_back({c.model.link(i).name, linkProtection(c.model, i)});
  for (const HumanBodies& h : c.humans) {
    if (!h.track) {  // a live person: its frames are in the summary
      RunInfo::Human out;
      out.name = h.name;
      out.file = h.endpoint;
      out.format = "live";
      out.end_s = c.duration;
      for (const HumanSegmentSpec& sp : h.segments()) out.segments.push_back(h.name + "/" + humanSegmentName(sp.segment));
      out.notes.push_back("frames received live from " + h.endpoint);
      r.humans.push_back(std::move(out));
      continue;
    }
    const HumanTrack& tr = *h.track;
    const HumanRecording& rec = tr.recording();
    RunInfo::Human out;
    out.name = h.name;
    out.file = rec.source;
    out.format = rec.format;
    out.frames = static_cast<long>(rec.frames.size());
    out.recording_s = rec.duration();
    out.start_s = tr.startTime();
    out.end_s = tr.endTime();
    for (const HumanSegmentSpec& sp : tr.segments()) out.segments.push_back(h.name + "/" + humanSegmentName(sp.segment));
    out.notes = rec.report.notes;
    for (const auto& n : tr.notes()) out.notes.push_back(n);
    r.humans.push_back(std::move(out));
  }
  for (const InputError& w : c.warnings) r.warnings.emplace_back(w.what());
  return r;
}

std::string runJson(const RunInfo& r) {
  json j;
  j["scenario"] = r.scenario;
  j["source"] = r.source;
  j["scenario_dir"] = r.scenario_dir;
  j["robot"] = r.robot;
  j["robot_source"] = r.robot_source;
  j["dof_names"] = r.dof_names;
  j["plant"] = r.plant;
  j["controller"] = r.controller;
  j["rates"] = {{"control", r.rates.control}, {"command", r.rates.command}, {"sensing", r.rates.sensing}, {"log", r.rates.log}};
  j["duration_s"] = r.duration_s;
  j["cartesian_buffer_m"] = r.cartesian_buffer_m;
  j["joint_buffer_rad"] = r.joint_buffer_rad;
  j["sigma_threshold"] = r.sigma_threshold;
  json pairs = json::array();
  for (const auto& p : r.pairs) pairs.push_back({{"name", p.name}, {"kind", p.kind}, {"buffer", p.buffer}});
  j["pairs"] = pairs;
  json excl = json::array();
  for (const auto& e : r.excluded_pairs) excl.push_back({{"a", e.a}, {"b", e.b}, {"reason", e.reason}});
  j["excluded_pairs"] = excl;
  json env = json::array();
  for (const auto& b : r.environment) env.push_back({{"name", b.name}, {"kind", b.kind}, {"fixed", b.fixed}});
  j["environment"] = env;
  json links = json::array();
  for (const auto& l : r.links) links.push_back({{"link", l.link}, {"protection", l.protection}});
  j["links"] = links;
  json humans = json::array();
  for (const auto& h : r.humans)
    humans.push_back({{"name", h.name},
                      {"file", h.file},
                      {"format", h.format},
                      {"frames", h.frames},
                      {"recording_s", h.recording_s},
                      {"start_s", h.start_s},
                      {"end_s", h.end_s},
                      {"segments", h.segments},
                      {"notes", h.notes}});
  j["humans"] = humans;
  j["warnings"] = r.warnings;
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

// ---- reading files -------------------------------------------------------------------------------------

std::string readText(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(p, ec))
    throw InputError(p.string(), 0, what, p.string(), "cannot open file (is this a run folder of `riskspace run`?)");
  return readInputFile(p.string(), what, kMaxRunFileBytes);
}

int lineAt(const std::string& text, size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n'));
}

// One step into a JSON document: a key of an object, or an element of a list.
struct Step {
  std::string key;
  size_t index = 0;
  bool is_index = false;
};

// Where the value at `steps` begins in `text` (valid JSON), for the line of a message; npos when not there.
class JsonLocator {
 public:
  explicit JsonLocator(const std::string& text) : s_(text) {}

  size_t find(const std::vector<Step>& steps) {
    i_ = 0;
    space();
    for (const Step& st : steps) {
      if (i_ >= s_.size()) return std::string::npos;
      if (st.is_index) {
        if (s_[i_] != '[') return std::string::npos;
        ++i_;
        for (size_t k = 0;; ++k) {
          space();
          if (i_ >= s_.size() || s_[i_] == ']') return std::string::npos;
          if (k == st.index) break;
          skipValue();
          space();
          if (i_ < s_.size() && s_[i_] == ',') ++i_;
        }
      } else {
        if (s_[i_] != '{') return std::string::npos;
        ++i_;
        for (;;) {
          space();
          if (i_ >= s_.size() || s_[i_] != '"') return std::string::npos;
          const size_t k0 = i_ + 1;
          skipString();
          const bool match = s_.compare(k0, i_ - 1 - k0, st.key) == 0 && i_ - 1 - k0 == st.key.size();
          space();
          if (i_ < s_.size() && s_[i_] == ':') ++i_;
          space();
          if (match) break;
          skipValue();
          space();
          if (i_ < s_.size() && s_[i_] == ',') ++i_;
        }
      }
      space();
    }
    return i_;
  }

 private:
  void space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  void skipString() {
    for (++i_; i_ < s_.size() && s_[i_] != '"'; ++i_)
      if (s_[i_] == '\\') ++i_;
    ++i_;
  }
  void skipValue() {
    if (i_ >= s_.size()) return;
    if (s_[i_] == '"') return skipString();
    if (s_[i_] == '{' || s_[i_] == '[') {
      int depth = 0;
      while (i_ < s_.size()) {
        const char ch = s_[i_];
        if (ch == '"') {
          skipString();
          continue;
        }
        if (ch == '{' || ch == '[') ++depth;
        if (ch == '}' || ch == ']') --depth;
        ++i_;
        if (depth == 0) return;
      }
      return;
    }
    while (i_ < s_.size() && s_[i_] != ',' && s_[i_] != '}' && s_[i_] != ']') ++i_;
  }

  const std::string& s_;
  size_t i_ = 0;
};

// A JSON file of the run folder, read with messages that name the file, the line and the key.
class JsonFile {
 public:
  struct Node {
    const json* value;
    std::vector<Step> steps;
  };

  JsonFile(const fs::path& p, const std::string& what) : path_(p.string()), text_(readText(p, what)) {
    try {
      doc_ = json::parse(text_);
    } catch (const json::out_of_range& e) {  // a number beyond the double range
      throw InputError(path_, 0, what, "", std::string("not readable JSON: ") + e.what());
    } catch (const json::parse_error& e) {
      const size_t at = std::min(text_.size(), static_cast<size_t>(e.byte > 0 ? e.byte - 1 : 0));
      const size_t bol = text_.rfind('\n', at == 0 ? 0 : at - 1);
      const size_t start = bol == std::string::npos ? 0 : bol + 1;
      const std::string near = text_.substr(start, std::min<size_t>(40, text_.find('\n', start) - start));
      throw InputError(path_, lineAt(text_, at), what, near, "not valid JSON (a truncated or edited run folder?)");
    }
    if (!doc_.is_object()) fail(root(), "expected a JSON object");
  }

  Node root() const { return {&doc_, {}}; }

  Node member(const Node& obj, const char* key) const {
    if (!obj.value->is_object()) fail(obj, "expected an object");
    Node n{nullptr, obj.steps};
    n.steps.push_back({key, 0, false});
    const auto it = obj.value->find(key);
    if (it == obj.value->end()) {
      // The line of the object that lacks it.
      throw InputError(path_, line(obj), name(n), "", "missing key (a truncated or edited run folder?)");
    }
    n.value = &*it;
    return n;
  }
  bool has(const Node& obj, const char* key) const { return obj.value->is_object() && obj.value->contains(key); }
  size_t size(const Node& list) const {
    if (!list.value->is_array()) fail(list, "expected a list");
    return list.value->size();
  }
  Node element(const Node& list, size_t i) const {
    Node n{&(*list.value)[i], list.steps};
    n.steps.push_back({"", i, true});
    return n;
  }

  std::string string(const Node& n) const {
    if (!n.value->is_string()) fail(n, "expected a string");
    return n.value->get<std::string>();
  }
  /// A number; `null` (what the writer makes of a value that is not finite) reads as `null_value`.
  double number(const Node& n, double null_value = kNaN) const {
    if (n.value->is_null()) return null_value;
    if (!n.value->is_number()) fail(n, "expected a number");
    return n.value->get<double>();
  }
  long integer(const Node& n) const {
    if (n.value->is_number_integer()) return n.value->get<long>();
    if (n.value->is_number_float()) {
      const double v = n.value->get<double>();
      if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e18) return static_cast<long>(v);
    }
    fail(n, "expected a whole number");
  }
  bool boolean(const Node& n) const {
    if (!n.value->is_boolean()) fail(n, "expected true or false");
    return n.value->get<bool>();
  }
  std::vector<std::string> strings(const Node& n) const {
    std::vector<std::string> out;
    for (size_t i = 0, k = size(n); i < k; ++i) out.push_back(string(element(n, i)));
    return out;
  }

  // Shorthands for a member of an object.
  std::string str(const Node& obj, const char* key) const { return string(member(obj, key)); }
  double num(const Node& obj, const char* key, double null_value = kNaN) const { return number(member(obj, key), null_value); }
  long whole(const Node& obj, const char* key) const { return integer(member(obj, key)); }

  [[noreturn]] void fail(const Node& n, const std::string& problem) const {
    std::string v = n.value ? n.value->dump() : "";
    if (v.size() > 40) v = v.substr(0, 37) + "...";
    throw InputError(path_, line(n), name(n), v, problem);
  }

 private:
  static std::string name(const Node& n) {
    std::string s;
    for (const Step& st : n.steps) s += st.is_index ? "[" + std::to_string(st.index) + "]" : (s.empty() ? "" : ".") + st.key;
    return s;
  }
  int line(const Node& n) const {
    const size_t at = JsonLocator(text_).find(n.steps);
    return at == std::string::npos ? 0 : lineAt(text_, at);
  }

  std::string path_, text_;
  json doc_;
};

RunInfo readRunInfo(const fs::path& p) {
  const JsonFile f(p, "run.json");
  const JsonFile::Node r = f.root();
  RunInfo info;
  info.scenario = f.str(r, "scenario");
  info.source = f.str(r, "source");
  info.scenario_dir = f.str(r, "scenario_dir");
  info.robot = f.str(r, "robot");
  info.robot_source = f.str(r, "robot_source");
  info.dof_names = f.strings(f.member(r, "dof_names"));
  info.plant = f.str(r, "plant");
  info.controller = f.str(r, "controller");
  const JsonFile::Node rates = f.member(r, "rates");
  info.rates.control = f.num(rates, "control");
  info.rates.command = f.num(rates, "command");
  info.rates.sensing = f.num(rates, "sensing");
  info.rates.log = f.num(rates, "log");
  info.duration_s = f.num(r, "duration_s");
  info.cartesian_buffer_m = f.num(r, "cartesian_buffer_m");
  info.joint_buffer_rad = f.num(r, "joint_buffer_rad");
  info.sigma_threshold = f.num(r, "sigma_threshold");
  const JsonFile::Node pairs = f.member(r, "pairs");
  for (size_t i = 0, n = f.size(pairs); i < n; ++i) {
    const JsonFile::Node e = f.element(pairs, i);
    info.pairs.push_back({f.str(e, "name"), f.str(e, "kind"), f.num(e, "buffer")});
  }
  const JsonFile::Node excl = f.member(r, "excluded_pairs");
  for (size_t i = 0, n = f.size(excl); i < n; ++i) {
    const JsonFile::Node e = f.element(excl, i);
    info.excluded_pairs.push_back({f.str(e, "a"), f.str(e, "b"), f.str(e, "reason")});
  }
  const JsonFile::Node env = f.member(r, "environment");
  for (size_t i = 0, n = f.size(env); i < n; ++i) {
    const JsonFile::Node e = f.element(env, i);
    info.environment.push_back({f.str(e, "name"), f.str(e, "kind"), f.boolean(f.member(e, "fixed"))});
  }
  const JsonFile::Node humans = f.member(r, "humans");
  for (size_t i = 0, n = f.size(humans); i < n; ++i) {
    const JsonFile::Node e = f.element(humans, i);
    RunInfo::Human h;
    h.name = f.str(e, "name");
    h.file = f.str(e, "file");
    h.format = f.str(e, "format");
    h.frames = f.whole(e, "frames");
    h.recording_s = f.num(e, "recording_s");
    h.start_s = f.num(e, "start_s");
    h.end_s = f.num(e, "end_s");
    h.segments = f.strings(f.member(e, "segments"));
    h.notes = f.strings(f.member(e, "notes"));
    info.humans.push_back(std::move(h));
  }
  if (r.value->contains("warnings")) info.warnings = f.strings(f.member(r, "warnings"));
  return info;
}

SimulationSummary readSummary(const fs::path& p) {
  const JsonFile f(p, "summary.json");
  const JsonFile::Node r = f.root();
  SimulationSummary s;
  s.scenario = f.str(r, "scenario");
  s.robot = f.str(r, "robot");
  s.controller = f.str(r, "controller");
  s.plant = f.str(r, "plant");
  s.duration_s = f.num(r, "duration_s");
  s.min_distance_m = f.num(r, "min_distance_m", kInf);  // null: nothing was ever visible
  s.min_distance_time_s = f.num(r, "min_distance_time_s");
  s.min_self_distance_m = f.num(r, "min_self_distance_m", kInf);
  s.min_joint_limit_margin_rad = f.num(r, "min_joint_limit_margin_rad", kInf);
  s.max_risk_norm = f.num(r, "max_risk_norm");
  s.tracking_error_rms_m = f.num(r, "tracking_error_rms_m");
  s.tracking_error_max_m = f.num(r, "tracking_error_max_m");
  const JsonFile::Node reg = f.member(r, "time_in_region_s");
  s.time_in_region_s.protected_ = f.num(reg, "S_P");
  s.time_in_region_s.boundary = f.num(reg, "S_B");
  s.time_in_region_s.outside = f.num(reg, "S_O");
  s.region_transitions = static_cast<int>(f.whole(r, "region_transitions"));
  s.time_in_buffer_s = f.num(r, "time_in_buffer_s");
  s.max_joint_acc_rad_s2 = f.num(r, "max_joint_acc_rad_s2");
  const JsonFile::Node win = f.member(r, "metrics");
  s.metrics.from = f.num(win, "from_s");
  s.metrics.to = f.num(win, "to_s", kInf);  // null: to the end
  s.safety_violations = f.whole(r, "safety_violations");
  auto safety = [&](const char* key, const char* worst, SafetyCount& out) {
    const JsonFile::Node n = f.member(r, key);
    out.events = f.whole(n, "events");
    out.samples = f.whole(n, "samples");
    out.time_s = f.num(n, "time_s");
    out.first_s = f.num(n, "first_s", -1.0);  // null: never
    out.worst = f.num(n, worst);
  };
  safety("environment_contact", "max_penetration_m", s.environment_contact);
  safety("self_contact", "max_penetration_m", s.self_contact);
  safety("joint_limit", "max_excess", s.joint_limit);
  if (f.has(r, "ssm")) {  // runs before SSM was measured have none
    const JsonFile::Node n = f.member(r, "ssm");
    s.ssm_least_margin_m = f.num(n, "least_margin_m", kInf);
    s.ssm_least_margin_time_s = f.num(n, "least_margin_time_s");
    const JsonFile::Node v = f.member(n, "violation");
    s.ssm_violation.events = f.whole(v, "events");
    s.ssm_violation.samples = f.whole(v, "samples");
    s.ssm_violation.time_s = f.num(v, "time_s");
    s.ssm_violation.first_s = f.num(v, "first_s", -1.0);
    s.ssm_violation.worst = f.num(v, "max_shortfall_m");
    s.task_slowed_s = f.num(n, "task_slowed_s");
    s.task_stopped_s = f.num(n, "task_stopped_s");
    s.task_delay_s = f.num(n, "task_delay_s");
  }
  s.mujoco_contact_cycles = f.whole(r, "mujoco_contact_cycles");
  s.mujoco_warnings = f.has(r, "mujoco_warnings") ? f.whole(r, "mujoco_warnings") : 0;  // (older run folders have none)
  if (f.has(r, "mujoco_warning_text")) s.mujoco_warning_text = f.str(r, "mujoco_warning_text");
  s.torque_saturated_cycles = f.whole(r, "torque_saturated_cycles");
  s.max_joint_torque_nm = f.num(r, "max_joint_torque_nm", std::numeric_limits<double>::quiet_NaN());  // null: no torques
  s.max_torque_ratio = f.num(r, "max_torque_ratio", std::numeric_limits<double>::quiet_NaN());
  s.nonfinite_commands = f.whole(r, "nonfinite_commands");
  s.saturated_cycles = f.whole(r, "saturated_cycles");
  s.control_cycles = f.whole(r, "control_cycles");
  s.stale_cycles = f.whole(r, "stale_cycles");
  s.human_frames_used = f.whole(r, "human_frames_used");
  s.human_hidden_cycles = f.whole(r, "human_hidden_cycles");
  const JsonFile::Node ct = f.member(r, "cycle_time_us");
  s.cycle_time_us_median = f.num(ct, "median");
  s.cycle_time_us_p99 = f.num(ct, "p99");
  s.cycle_time_us_max = f.num(ct, "max");
  s.wall_time_s = f.num(r, "wall_time_s");
  s.realtime_factor = f.num(r, "realtime_factor");
  return s;
}

// A CSV file of the run folder (no quoted fields): its header, checked against the columns the run
// calls for, then its rows, each checked to have the header's number of fields.
class CsvFile {
 public:
  CsvFile(const fs::path& p, const std::string& what, const std::vector<std::string>& expected, const std::string& why)
      : path_(p.string()), text_(readText(p, what)) {
    if (!nextLine()) throw InputError(path_, 1, "header", "", "empty file");
    split();
    header_.assign(fields_.begin(), fields_.end());
    std::set<std::string> seen;
    for (size_t c = 0; c < header_.size(); ++c) {
      if (std::find(expected.begin(), expected.end(), header_[c]) == expected.end())
        throw InputError(path_, 1, column(c), header_[c], "unknown column (expected " + why + ")");
      if (!seen.insert(header_[c]).second) throw InputError(path_, 1, column(c), header_[c], "column given twice");
    }
    for (const std::string& e : expected)
      if (!seen.count(e)) throw InputError(path_, 1, "header", e, "missing column (expected " + why + ")");
  }

  const std::vector<std::string>& header() const { return header_; }

  /// The next row that is not empty; false at the end of the file.
  bool next() {
    while (nextLine())
      if (!line_.empty()) {
        split();
        if (fields_.size() != header_.size())
          throw InputError(path_, number_, "row", std::to_string(fields_.size()) + " fields",
                           "expected " + std::to_string(header_.size()) + " as in the header (a truncated run?)");
        return true;
      }
    return false;
  }
  int line() const { return number_; }
  std::string_view field(size_t c) const { return fields_[c]; }

  /// The field as a number: empty is NaN; inf, -inf and nan as such.
  double number(size_t c) const {
    const std::string_view s = fields_[c];
    if (s.empty()) return kNaN;
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (end != s.data() + s.size() || (ec != std::errc() && ec != std::errc::result_out_of_range)) fail(c, "not a number");
    if (ec == std::errc::result_out_of_range) return std::strtod(std::string(s).c_str(), nullptr);  // a denormal, 0 or ±inf
    return v;
  }

  [[noreturn]] void fail(size_t c, const std::string& problem) const {
    throw InputError(path_, number_, column(c), std::string(fields_[c]), problem);
  }

 private:
  std::string column(size_t c) const {
    return "column " + std::to_string(c + 1) + (c < header_.size() ? " (" + header_[c] + ")" : "");
  }
  bool nextLine() {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    line_ = std::string_view(text_).substr(pos_, end - pos_);
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  void split() {
    fields_.clear();
    size_t start = 0;
    for (size_t i = 0; i <= line_.size(); ++i)
      if (i == line_.size() || line_[i] == ',') {
        fields_.push_back(line_.substr(start, i - start));
        start = i + 1;
      }
  }

  std::string path_, text_;
  size_t pos_ = 0;
  int number_ = 0;
  std::string_view line_;
  std::vector<std::string_view> fields_;
  std::vector<std::string> header_;
};

template <typename Enum, size_t N>
Enum parseWord(const CsvFile& f, size_t c, const Enum (&values)[N], const char* (*name)(Enum)) {
  for (Enum v : values)
    if (f.field(c) == name(v)) return v;
  std::string expected;
  for (size_t i = 0; i < N; ++i) expected += std::string(i == 0 ? "" : (i + 1 == N ? " or " : ", ")) + name(values[i]);
  f.fail(c, "expected " + expected);
}

TimeSeries readTimeSeries(const fs::path& p, const RunInfo& run) {
  std::vector<std::string> bodies;
  for (const auto& b : run.environment) bodies.push_back(b.name);
  CsvFile f(p, "timeseries.csv", timeSeriesColumns(run.dof_names, bodies), "for run.json's dof_names and environment");
  const std::vector<std::string>& header = f.header();
  // Per header column: its numeric slot, or a word column.
  constexpr size_t kStatus = std::numeric_limits<size_t>::max(), kRegion = kStatus - 1;
  std::vector<size_t> slot;
  size_t numeric = 0;
  for (const std::string& c : header) slot.push_back(c == "status" ? kStatus : (c == "region" ? kRegion : numeric++));
  std::vector<std::vector<double>> values(numeric);
  std::vector<ControlStatus> status;
  std::vector<Region> region;
  while (f.next()) {
    for (size_t c = 0; c < header.size(); ++c) {
      if (slot[c] == kStatus) status.push_back(parseWord(f, c, kStatuses, controlStatusName));
      else if (slot[c] == kRegion) region.push_back(parseWord(f, c, kRegions, regionName));
      else values[slot[c]].push_back(f.number(c));
    }
  }
  return TimeSeries(p.string(), header, std::move(values), std::move(status), std::move(region));
}

std::vector<PairSample> readPairs(const fs::path& p, size_t pair_count) {
  CsvFile f(p, "pairs.csv", pairsColumns(), "t, pair, r_plus, distance, ax, ay, az, bx, by, bz");
  std::vector<const PairColumn*> col;
  for (const std::string& name : f.header())
    for (const PairColumn& pc : kPairColumns)
      if (name == pc.name) col.push_back(&pc);
  std::vector<PairSample> out;
  while (f.next()) {
    PairSample s{};
    for (size_t c = 0; c < col.size(); ++c) {
      const double v = f.number(c);
      if (std::string_view(col[c]->name) == "pair" && !(v >= 0 && v < static_cast<double>(pair_count) && v == std::floor(v)))
        f.fail(c, "not a pair index: run.json lists " + std::to_string(pair_count) + " pairs");
      col[c]->set(s, v);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace

// ---- the columns -------------------------------------------------------------------------------------

std::vector<std::string> timeSeriesColumns(const std::vector<std::string>& dof_names, const std::vector<std::string>& body_names) {
  std::vector<std::string> out;
  for (const SampleColumn& c : kSampleColumns) out.emplace_back(c.name);
  for (const DofColumns& d : kDofColumns)
    for (const auto& nm : dof_names) out.push_back(d.prefix + nm);
  for (const auto& b : body_names)
    for (const BodyColumn& c : kBodyColumns) out.push_back(b + c.suffix);
  return out;
}

bool isWordColumn(const std::string& column) {
  for (const SampleColumn& c : kSampleColumns)
    if (c.word && column == c.name) return true;
  return false;
}

void timeSeriesNumbers(const Sample& s, std::vector<double>& out) {
  for (const SampleColumn& c : kSampleColumns)
    if (c.number) out.push_back(c.number(s));
  for (const DofColumns& d : kDofColumns)
    for (int i = 0; i < (s.*d.values).size(); ++i) out.push_back((s.*d.values)[i]);
  for (size_t b = 0; b < s.body_visible.size(); ++b)
    for (const BodyColumn& c : kBodyColumns) out.push_back(c.value(s, b));
}

std::vector<std::string> pairsColumns() {
  std::vector<std::string> out;
  for (const PairColumn& c : kPairColumns) out.emplace_back(c.name);
  return out;
}

// ---- writing -------------------------------------------------------------------------------------------

RunWriter::RunWriter(const std::string& dir, const std::string& scenario_text) : dir_(dir), scenario_text_(scenario_text) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir_, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(dir_, 0, "output directory", dir_, "exists and is not a folder");
  created_ = !fs::exists(st);
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_, 0, "output directory", dir_, "cannot create it: " + ec.message());
}

void RunWriter::discard() noexcept {
  ts_.close();
  pairs_.close();
  std::error_code ec;
  for (const char* f : {"timeseries.csv", "pairs.csv", "run.json", "scenario.yaml", "summary.json"}) fs::remove(fs::path(dir_) / f, ec);
  if (created_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
}

RunWriter::~RunWriter() = default;

void RunWriter::onStart(const SimulationConfig& c, const RiskSpace& space) {
  dof_ = c.model.dof();
  bodies_ = c.scene.bodies.size();
  std::vector<std::string> body_names;
  for (const auto& b : c.scene.bodies) body_names.push_back(b.name);
  ts_.open(dir_ + "/timeseries.csv");
  if (!ts_) throw InputError(dir_, 0, "timeseries.csv", "", "cannot write");
  ts_ << join(timeSeriesColumns(c.model.dofNames(), body_names)) << '\n';
  if (c.record_pairs) {
    pairs_.open(dir_ + "/pairs.csv");
    pairs_ << join(pairsColumns()) << '\n';
  }
  std::ofstream(dir_ + "/run.json") << runJson(describeRun(c, space));
  std::ofstream(dir_ + "/scenario.yaml") << scenario_text_;
}

void RunWriter::onSample(const Sample& s) {
  bool first = true;
  const auto put = [&](const std::string& text) {
    if (!first) ts_ << ',';
    ts_ << text;
    first = false;
  };
  for (const SampleColumn& c : kSampleColumns) put(c.number ? cell(c.number(s)) : std::string(c.word(s)));
  for (const DofColumns& d : kDofColumns)
    for (int i = 0; i < dof_; ++i) put(cell((s.*d.values)[i]));
  for (size_t b = 0; b < bodies_; ++b)
    for (const BodyColumn& c : kBodyColumns) put(cell(c.value(s, b)));
  ts_ << '\n';
}

void RunWriter::onPairs(const std::vector<PairSample>& pairs) {
  if (!pairs_) return;
  for (const auto& p : pairs) {
    bool first = true;
    for (const PairColumn& c : kPairColumns) {
      if (!first) pairs_ << ',';
      pairs_ << cell(c.get(p));
      first = false;
    }
    pairs_ << '\n';
  }
}

std::string summaryJson(const SimulationSummary& s) {
  json j;
  j["scenario"] = s.scenario;
  j["robot"] = s.robot;
  j["controller"] = s.controller;
  j["plant"] = s.plant;
  j["duration_s"] = s.duration_s;
  j["min_distance_m"] = number(s.min_distance_m);
  j["min_distance_time_s"] = s.min_distance_time_s;
  j["min_self_distance_m"] = number(s.min_self_distance_m);
  j["min_joint_limit_margin_rad"] = number(s.min_joint_limit_margin_rad);
  j["max_risk_norm"] = s.max_risk_norm;
  j["tracking_error_rms_m"] = s.tracking_error_rms_m;
  j["tracking_error_max_m"] = s.tracking_error_max_m;
  j["time_in_region_s"] = {{"S_P", s.time_in_region_s.protected_}, {"S_B", s.time_in_region_s.boundary}, {"S_O", s.time_in_region_s.outside}};
  j["region_transitions"] = s.region_transitions;
  j["time_in_buffer_s"] = s.time_in_buffer_s;
  j["max_joint_acc_rad_s2"] = s.max_joint_acc_rad_s2;
  j["metrics"] = {{"from_s", s.metrics.from}, {"to_s", number(s.metrics.to)}};
  j["safety_violations"] = s.safety_violations;
  auto safety = [](const SafetyCount& c, const char* worst) {
    return json{{"events", c.events}, {"samples", c.samples}, {"time_s", c.time_s},
                {"first_s", c.first_s >= 0 ? json(c.first_s) : json(nullptr)}, {worst, c.worst}};
  };
  j["environment_contact"] = safety(s.environment_contact, "max_penetration_m");
  j["self_contact"] = safety(s.self_contact, "max_penetration_m");
  j["joint_limit"] = safety(s.joint_limit, "max_excess");
  j["ssm"] = {{"least_margin_m", number(s.ssm_least_margin_m)},
              {"least_margin_time_s", s.ssm_least_margin_time_s},
              {"violation", safety(s.ssm_violation, "max_shortfall_m")},
              {"task_slowed_s", s.task_slowed_s},
              {"task_stopped_s", s.task_stopped_s},
              {"task_delay_s", s.task_delay_s}};
  j["mujoco_contact_cycles"] = s.mujoco_contact_cycles;
  j["mujoco_warnings"] = s.mujoco_warnings;
  j["mujoco_warning_text"] = s.mujoco_warning_text;
  j["torque_saturated_cycles"] = s.torque_saturated_cycles;
  j["max_joint_torque_nm"] = number(s.max_joint_torque_nm);
  j["max_torque_ratio"] = number(s.max_torque_ratio);
  j["nonfinite_commands"] = s.nonfinite_commands;
  j["saturated_cycles"] = s.saturated_cycles;
  j["control_cycles"] = s.control_cycles;
  j["stale_cycles"] = s.stale_cycles;
  j["human_frames_used"] = s.human_frames_used;
  j["human_hidden_cycles"] = s.human_hidden_cycles;
  j["cycle_time_us"] = {{"median", s.cycle_time_us_median}, {"p99", s.cycle_time_us_p99}, {"max", s.cycle_time_us_max}};
  j["wall_time_s"] = s.wall_time_s;
  j["realtime_factor"] = s.realtime_factor;
  if (s.live) {
    const LiveReport& l = *s.live;
    auto stats = [](const LoopStats& x) { return json{{"median", x.median}, {"p99", x.p99}, {"max", x.max}, {"count", x.count}}; };
    json people = json::array();
    for (const LivePersonReport& p : l.people) {
      json faults = json::object();
      for (const auto& [k, v] : p.faults) faults[k] = v;
      people.push_back({{"name", p.name}, {"endpoint", p.endpoint}, {"frames_used", p.frames_used},
                        {"first_frame_s", p.first_frame_s >= 0 ? json(p.first_frame_s) : json(nullptr)},
                        {"first_frame_number", p.first_frame_number},
                        {"frame_to_command_ms", stats(p.frame_to_command_ms)}, {"received", p.received},
                        {"accepted", p.accepted}, {"faults", faults}, {"joints_dropped_by_jump", p.joints_dropped_by_jump},
                        {"interarrival_ms", stats(p.interarrival_ms)}, {"latency_ms", stats(p.latency_ms)},
                        {"stale_episodes", p.stale_episodes},
                        {"first_stale_s", p.first_stale_s >= 0 ? json(p.first_stale_s) : json(nullptr)},
                        {"arrival_before_stale_s", p.arrival_before_stale_s >= 0 ? json(p.arrival_before_stale_s) : json(nullptr)},
                        {"first_brake_command_s", p.first_brake_command_s >= 0 ? json(p.first_brake_command_s) : json(nullptr)}});
    }
    j["live"] = {{"exit", l.exit}, {"message", l.message}, {"robot", l.robot}, {"scheduling", l.scheduling},
                 {"realtime", l.realtime}, {"control_rate_hz", l.control_rate_hz}, {"period_us", l.period_us},
                 {"lateness_us", stats(l.lateness_us)}, {"compute_us", stats(l.compute_us)}, {"overruns", l.overruns},
                 {"resyncs", l.resyncs}, {"schedule_kept", l.scheduleKept()}, {"robot_states", l.robot_states},
                 {"robot_state_interval_ms", stats(l.robot_state_interval_ms)},
                 {"max_following_error_rad", l.max_following_error_rad}, {"commands_sent", l.commands_sent},
                 {"log_dropped", l.log_dropped},
                 {"brake_started_s", l.brake_started_s >= 0 ? json(l.brake_started_s) : json(nullptr)},
                 {"stopped_s", l.stopped_s >= 0 ? json(l.stopped_s) : json(nullptr)}, {"people", people}};
  }
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

void RunWriter::onFinish(const SimulationSummary& summary) {
  ts_.flush();
  if (pairs_) pairs_.flush();
  std::ofstream(dir_ + "/summary.json") << summaryJson(summary);
}

// ---- reading -------------------------------------------------------------------------------------------

TimeSeries::TimeSeries(std::string source, std::vector<std::string> columns, std::vector<std::vector<double>> values,
                       std::vector<ControlStatus> status, std::vector<Region> region)
    : source_(std::move(source)), columns_(std::move(columns)), values_(std::move(values)), status_(std::move(status)),
      region_(std::move(region)) {
  for (const std::string& c : columns_)
    if (!isWordColumn(c)) index_.emplace(c, index_.size());
  if (index_.size() != values_.size() || region_.size() != status_.size())
    throw Error("TimeSeries of " + source_ + ": " + std::to_string(values_.size()) + " value columns for " +
                std::to_string(index_.size()) + " numeric columns, " + std::to_string(status_.size()) + " statuses and " +
                std::to_string(region_.size()) + " regions");
  for (size_t i = 0; i < values_.size(); ++i)
    if (values_[i].size() != status_.size())
      throw Error("TimeSeries of " + source_ + ": column " + std::to_string(i) + " has " + std::to_string(values_[i].size()) +
                  " rows, the status column " + std::to_string(status_.size()));
}

const std::vector<double>& TimeSeries::operator[](const std::string& column) const {
  const auto it = index_.find(column);
  if (it == index_.end())
    throw InputError(source_, 1, "column", column,
                     isWordColumn(column) ? "holds words, not numbers (TimeSeries::status(), region())" : "missing column");
  return values_[it->second];
}

RunFolder readRunFolder(const std::string& dir) {
  const fs::path d(dir);
  RunFolder f;
  f.dir = dir;
  f.run = readRunInfo(d / "run.json");
  f.summary = readSummary(d / "summary.json");
  f.scenario_yaml = readText(d / "scenario.yaml", "scenario.yaml");
  f.series = readTimeSeries(d / "timeseries.csv", f.run);
  if (fs::exists(d / "pairs.csv")) f.pairs = readPairs(d / "pairs.csv", f.run.pairs.size());
  return f;
}

}  // namespace riskspace
