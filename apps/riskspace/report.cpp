// `riskspace report`: one self-contained HTML file of a run folder (docs/report.md): the 3D replay, the
// plots, the summary and the scenario. The viewer (three.js, uPlot) is bundled at build time and embedded
// in this program; the run's data goes into the page as one JSON document.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "embedded_files.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kMaxFrameRate = 30.0;      // replay frames per simulated second
constexpr double kActiveFrameRate = 120.0;  // ... while a pair is active
constexpr double kMaxMeanFrameRate = 60.0;  // ... at most, over the run
constexpr size_t kMaxFrames = 9000;          // ... and at most this many (long runs: fewer per second)
constexpr size_t kMaxSeriesPoints = 20000;

const char* embedded(const char* name) {
  for (const EmbeddedFile* f = kEmbeddedFiles; f->name; ++f)
    if (std::string(f->name) == name) return f->text;
  return nullptr;
}

// Positions to 0.1 mm (what a display needs; keeps the file small).
double mm(double v) { return std::isfinite(v) ? std::round(v * 1e4) / 1e4 : 0.0; }
double sig(double v) {
  if (!std::isfinite(v)) return NAN;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return std::strtod(buf, nullptr);
}
json numberOrNull(double v) { return std::isfinite(v) ? json(sig(v)) : json(nullptr); }

void pushQuat(json& arr, const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  for (double c : {q.w(), q.x(), q.y(), q.z()}) arr.push_back(std::round(c * 1e5) / 1e5);
}

json shapeJson(const std::string& name, const char* group, const WorldShape& w) {
  json b = {{"name", name}, {"group", group}, {"radius", w.radius}};
  switch (w.kind) {
    case ShapeKind::Capsule: b["kind"] = "capsule"; break;
    case ShapeKind::Sphere: b["kind"] = "sphere"; break;
    case ShapeKind::Box: b["kind"] = "box"; b["half"] = {w.half.x(), w.half.y(), w.half.z()}; break;
    case ShapeKind::Point: b["kind"] = "point"; break;
    case ShapeKind::Convex: {
      b["kind"] = "convex";
      json v = json::array();
      if (w.hull)
        for (const auto& p : w.hull->vertices) v.push_back({p.x(), p.y(), p.z()});
      b["vertices"] = v;
      break;
    }
  }
  return b;
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

// JSON inside <script>: "</" would end the element.
std::string scriptSafe(std::string s) {
  for (size_t i = 0; (i = s.find("</", i)) != std::string::npos; i += 3) s.replace(i, 2, "<\\/");
  return s;
}

void runReport(const std::string& dir_arg, const std::string& out_arg, const std::string& data_arg) {
  const fs::path dir(dir_arg);
  const char* js = embedded("report_viewer.js");
  const char* css = embedded("report_viewer.css");
  if ((!js || !css) && data_arg.empty())
    throw Error("this build of riskspace has no report viewer: it is bundled from report/ with npm at build time "
                "(run scripts/install-deps, then rebuild); --data FILE writes the report's data alone");
  const RunFolder folder = readRunFolder(dir_arg);
  const TimeSeries& ts = folder.series;
  // The scenario again, for the robot and the bodies' shapes; its relative paths start where the
  // original file was.
  std::string base = folder.run.scenario_dir;
  if (base.empty() || !fs::exists(base)) base = fs::path(folder.run.source).parent_path().string();
  const SimulationConfig config = loadScenarioString(folder.scenario_yaml, (dir / "scenario.yaml").string(), base);
  const Model& model = config.model;
  const RiskSpace space(model, config.scene, config.risk);
  if (ts.rows() == 0) throw InputError(ts.source(), 2, "rows", "", "no samples");
  const size_t n = ts.rows();
  const std::vector<double>& t = ts["t"];
  const std::vector<Region>& region = ts.region();

  json data;
  data["schema"] = "riskspace.report/1";
  data["title"] = folder.summary.scenario;
  data["summary"] = json::parse(summaryJson(folder.summary));
  data["scenario_yaml"] = folder.scenario_yaml;
  data["cartesian_buffer_m"] = config.risk.cartesian_buffer;
  data["self_buffer_m"] = config.risk.self_buffer;
  data["joint_buffer_rad"] = config.risk.joint_buffer;
  data["sigma_threshold"] = config.vic.sigma_threshold;

  // Bodies: the robot's (shapes from the model, placed by the logged q), then the environment's.
  KinematicsWorkspace kin(model);
  forwardKinematics(model, kin, config.q0);
  json bodies = json::array();
  const int nr = static_cast<int>(space.robotBodies().size());
  for (int i = 0; i < nr; ++i) bodies.push_back(shapeJson(space.robotBodies()[static_cast<size_t>(i)].name, "robot", robotWorldShape(space, kin, i)));
  std::vector<bool> human_body(config.scene.bodies.size(), false);
  for (const auto& h : config.humans)
    for (int b : h.bodies) human_body[static_cast<size_t>(b)] = true;
  SceneState rest(config.scene);
  const int ne = static_cast<int>(config.scene.bodies.size());
  for (int e = 0; e < ne; ++e)
    bodies.push_back(shapeJson(config.scene.bodies[static_cast<size_t>(e)].name, human_body[static_cast<size_t>(e)] ? "human" : "environment",
                               environmentWorldShape(space, rest, e)));
  data["bodies"] = bodies;
  std::vector<int> links;
  json link_names = json::array();
  for (int l = 0; l < model.numLinks(); ++l)
    if (!model.support(l).empty() || l == 0) {
      links.push_back(l);
      link_names.push_back(model.link(l).name);
    }
  data["links"] = link_names;

  // Which rows become replay frames: kMaxFrameRate per simulated second, kActiveFrameRate while a pair is
  // active (avoidance is brief: at 30 frames/s a reach is two frames), at most kMaxMeanFrameRate per second
  // over the run; the first and last rows and the row of the closest approach always.
  const double duration = t.back() - t.front();
  const double log_dt = n > 1 ? duration / static_cast<double>(n - 1) : 1.0;
  const auto strideFor = [&](double rate) {
    return std::max<size_t>(1, static_cast<size_t>(std::ceil(1.0 / (rate * log_dt) - 1e-9)));
  };
  // Long runs: the 30 per second thin out so that they are at most half of kMaxFrames.
  const size_t stride = std::max(strideFor(kMaxFrameRate), (2 * n + kMaxFrames - 1) / kMaxFrames);
  std::vector<bool> active(n);
  for (size_t i = 0; i < n; ++i) active[i] = region[i] == Region::Protected || region[i] == Region::Boundary;
  const std::vector<double>& min_distance = ts["min_distance"];
  size_t closest = 0;
  for (size_t i = 0; i < n; ++i)
    if (std::isfinite(min_distance[i]) && (!std::isfinite(min_distance[closest]) || min_distance[i] < min_distance[closest])) closest = i;
  const size_t budget = std::min(kMaxFrames, static_cast<size_t>(std::ceil(kMaxMeanFrameRate * std::max(duration, 1.0))));
  std::vector<size_t> frame_rows;
  for (size_t active_stride = strideFor(kActiveFrameRate);; active_stride *= 2) {
    frame_rows.clear();
    for (size_t i = 0; i < n; ++i)
      if (i % stride == 0 || (active[i] && i % active_stride == 0) || i == closest || i == n - 1) frame_rows.push_back(i);
    if (frame_rows.size() <= budget || active_stride >= stride) break;
  }

  // Active pairs by log time (the same printed time in both files, so the same number).
  std::map<double, std::vector<size_t>> pairs_at;
  if (folder.pairs)
    for (size_t i = 0; i < folder.pairs->size(); ++i)
      if (!std::isnan((*folder.pairs)[i].t)) pairs_at[(*folder.pairs)[i].t].push_back(i);

  std::vector<const std::vector<double>*> qcol;
  for (const auto& d : model.dofNames()) qcol.push_back(&ts["q_" + d]);
  using Column = const std::vector<double>*;
  struct EnvCols {
    Column vis, ax, ay, az, bx, by, bz;
  };
  std::vector<EnvCols> ec;
  for (const auto& b : config.scene.bodies)
    ec.push_back({&ts[b.name + "_visible"], &ts[b.name + "_ax"], &ts[b.name + "_ay"], &ts[b.name + "_az"], &ts[b.name + "_bx"],
                  &ts[b.name + "_by"], &ts[b.name + "_bz"]});

  json ft = json::array(), fregion = json::array(), fvis = json::array(), fa = json::array(), fb = json::array(),
       fq = json::array(), flink = json::array(), poff = json::array(), pdata = json::array(), pindex = json::array(),
       pdist = json::array();
  auto regionCode = [](Region r) { return r == Region::Protected ? 1 : (r == Region::Boundary ? 2 : 0); };
  Eigen::VectorXd q(model.dof());
  long pairs_total = 0;
  for (size_t row : frame_rows) {
    ft.push_back(sig(t[row]));
    fregion.push_back(regionCode(region[row]));
    for (int d = 0; d < model.dof(); ++d) q[d] = (*qcol[static_cast<size_t>(d)])[row];
    forwardKinematics(model, kin, q);
    for (int i = 0; i < nr; ++i) {
      const WorldShape w = robotWorldShape(space, kin, i);
      fvis.push_back(1);
      for (int k = 0; k < 3; ++k) fa.push_back(mm(w.a[k]));
      const Eigen::Vector3d b = w.kind == ShapeKind::Capsule ? w.b : w.a;
      for (int k = 0; k < 3; ++k) fb.push_back(mm(b[k]));
      pushQuat(fq, w.R);
    }
    for (int e = 0; e < ne; ++e) {
      const EnvCols& c = ec[static_cast<size_t>(e)];
      const EnvironmentBody& body = config.scene.bodies[static_cast<size_t>(e)];
      fvis.push_back((*c.vis)[row] == 1.0 ? 1 : 0);
      const WorldShape w = environmentWorldShape(space, rest, e);  // orientation: the rest pose's (scripts move the origin)
      const bool capsule = std::holds_alternative<Capsule>(body.shape);
      const std::array<Column, 3> ca{c.ax, c.ay, c.az}, cb{c.bx, c.by, c.bz};
      for (Column k : ca) fa.push_back(mm((*k)[row]));
      for (Column k : capsule ? cb : ca) fb.push_back(mm((*k)[row]));
      pushQuat(fq, w.R);
    }
    for (int l : links) {
      const auto& pose = kin.links[static_cast<size_t>(l)].pose;
      for (int k = 0; k < 3; ++k) flink.push_back(mm(pose.translation()[k]));
      pushQuat(flink, pose.linear());
    }
    poff.push_back(pairs_total);
    const auto it = pairs_at.find(t[row]);
    if (it != pairs_at.end())
      for (size_t pr : it->second) {
        const PairSample& p = (*folder.pairs)[pr];
        for (int k = 0; k < 3; ++k) pdata.push_back(mm(p.point_a[k]));
        for (int k = 0; k < 3; ++k) pdata.push_back(mm(p.point_b[k]));
        pdata.push_back(sig(p.r_plus));
        pindex.push_back(static_cast<long>(p.pair));
        pdist.push_back(sig(p.distance));
        ++pairs_total;
      }
  }
  poff.push_back(pairs_total);
  data["frames"] = {{"t", ft}, {"region", fregion}, {"visible", fvis}, {"a", fa}, {"b", fb}, {"q", fq},
                    {"link_pose", flink}, {"pair_offsets", poff}, {"pair_data", pdata}, {"pair_index", pindex},
                    {"pair_distance", pdist}};
  // The risk space's pairs, as run.json lists them (pair_index refers to these).
  json pair_list = json::array();
  for (const RunInfo::Pair& p : folder.run.pairs) pair_list.push_back({{"name", p.name}, {"kind", p.kind}, {"buffer", sig(p.buffer)}});
  data["pairs"] = pair_list;

  // Series: every row, or per bucket the rows of the least and the largest closest distance (so that the
  // minimum shown is the run's logged minimum).
  std::vector<size_t> srows;
  if (n <= kMaxSeriesPoints) {
    for (size_t i = 0; i < n; ++i) srows.push_back(i);
  } else {
    const size_t bucket = (2 * n + kMaxSeriesPoints - 1) / kMaxSeriesPoints;
    for (size_t s0 = 0; s0 < n; s0 += bucket) {
      size_t lo = s0, hi = s0;
      for (size_t i = s0; i < std::min(n, s0 + bucket); ++i) {
        const double v = min_distance[i];
        if (v < min_distance[lo] || !std::isfinite(min_distance[lo])) lo = i;
        if (v > min_distance[hi] || !std::isfinite(min_distance[hi])) hi = i;
      }
      srows.push_back(std::min(lo, hi));
      if (lo != hi) srows.push_back(std::max(lo, hi));
    }
  }
  json series;
  series["t"] = json::array();
  for (size_t i : srows) series["t"].push_back(sig(t[i]));
  for (const char* name : {"min_distance", "min_self_distance", "min_joint_margin", "r_plus_norm", "tracking_error", "sigma_min"}) {
    const std::vector<double>& c = ts[name];
    json v = json::array();
    const bool sigma = std::string(name) == "sigma_min";
    const std::vector<double>& m = ts["m"];
    for (size_t i : srows) v.push_back(sigma && m[i] == 0 ? json(nullptr) : numberOrNull(c[i]));
    series[name] = v;
  }
  // The SSM margin, when some person was visible (run folders from before SSM was measured have none).
  if (ts.has("ssm_margin") && std::any_of(ts["ssm_margin"].begin(), ts["ssm_margin"].end(), [](double v) { return std::isfinite(v); })) {
    const std::vector<double>& c = ts["ssm_margin"];
    json v = json::array();
    for (size_t i : srows) v.push_back(numberOrNull(c[i]));
    series["ssm_margin"] = v;
  }
  data["series"] = series;
  json intervals = json::array();
  bool in = false;
  double start = 0;
  for (size_t i = 0; i < n; ++i) {
    const bool b = region[i] == Region::Boundary;
    if (b && !in) start = t[i];
    if (!b && in) intervals.push_back({start, t[i]});
    in = b;
  }
  if (in) intervals.push_back({start, t.back()});
  data["boundary_layer_intervals_s"] = intervals;

  if (!data_arg.empty()) {
    std::ofstream(data_arg, std::ios::binary) << data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
    std::printf("report data: %s\n", data_arg.c_str());
    if (!js || !css) return;
  }
  const fs::path out = out_arg.empty() ? dir / "report.html" : fs::path(out_arg);
  std::ofstream html(out, std::ios::binary);
  if (!html) throw InputError(out.string(), 0, "-o", out.string(), "cannot write the report");
  html << "<!doctype html><html><head><meta charset=\"utf-8\"><title>riskspace: " << htmlEscape(data["title"].get<std::string>())
       << "</title><style>" << css << "</style></head><body><div id=\"riskspace-report\"></div>"
       << "<script id=\"riskspace-data\" type=\"application/json\">" << scriptSafe(data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)) << "</script><script>"
       << js << "</script></body></html>\n";
  html.close();
  std::printf("report: %s (%.1f MB; %zu replay frames, %zu plot points)\n", out.string().c_str(),
              static_cast<double>(fs::file_size(out)) / 1e6, frame_rows.size(), srows.size());
}

}  // namespace

void addReportCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto data = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("report", "One self-contained HTML file of a run: 3D replay, plots, summary (docs/report.md)");
  cmd->add_option("run", *dir, "run folder (written by `riskspace run`)")->required();
  cmd->add_option("-o,--output", *out, "the HTML file to write (default: RUN/report.html)");
  cmd->add_option("--data", *data, "also write the report's data (JSON, docs/report.md) to this file");
  cmd->callback([dir, out, data] { runReport(*dir, *out, *data); });
}

}  // namespace riskspace::cli
