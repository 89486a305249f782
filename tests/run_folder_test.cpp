// The run folder: what RunWriter writes, readRunFolder reads back (every column as the observer saw it,
// the pairs, the summary, run.json), and a damaged file is an InputError that names the file, the line and
// the column or key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "planar_arm.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/simulator.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using Eigen::VectorXd;
using test::planarArm;
using test::slurp;
using test::TempDir;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The planar arm swings joint 1 towards 1 rad, into a ball that the virtual impedance avoids; a capsule
// moves nearby and appears at 0.3 s. No self or joint-limit pairs (so the least self distance is inf).
SimulationConfig swingPastABallAndACapsule() {
  SimulationConfig c;
  c.name = "run_folder_test";
  c.source = "run_folder_test.yaml";
  c.model = planarArm();
  c.q0 = VectorXd::Zero(3);
  c.qd0 = VectorXd::Zero(3);
  c.duration = 1.0;
  c.rates.control = 2000;
  c.rates.command = 200;
  c.rates.sensing = 30;
  c.rates.log = 200;
  c.avoidance = AvoidanceKind::VirtualImpedance;
  c.nominal.kind = NominalTask::Kind::JointImpedance;
  c.nominal.joint = JointImpedance::critical(3, 4.0);
  c.nominal.joint_setpoint = Vector3d(1.0, 0, 0);
  c.risk.self_collision = false;
  c.risk.joint_limits = false;
  EnvironmentBody ball;
  ball.name = "ball";
  ball.fixed = true;
  ball.shape = Sphere{Vector3d::Zero(), 0.05};
  ball.pose.translation() = 0.9 * Vector3d(std::cos(0.5), std::sin(0.5), 0);
  c.scene.bodies.push_back(ball);
  c.scripts.emplace_back();
  EnvironmentBody rod;
  rod.name = "rod";
  rod.shape = Capsule{Vector3d::Zero(), Vector3d(0.2, 0, 0), 0.03};
  rod.pose.translation() = Vector3d(0.3, -0.5, 0);
  c.scene.bodies.push_back(rod);
  BodyScript s;
  s.path = Trajectory({Vector3d(0.3, -0.5, 0), Vector3d(0.5, -0.4, 0.1)}, {0.0, 1.0}, TrajectoryBlend::Spline);
  s.appear_at = 0.3;
  c.scripts.push_back(s);
  return c;
}

// A RunWriter that also keeps what it was given.
struct WatchedWriter : RunWriter {
  using RunWriter::RunWriter;
  std::vector<Sample> samples;
  std::vector<PairSample> pairs;
  void onSample(const Sample& s) override {
    samples.push_back(s);
    RunWriter::onSample(s);
  }
  void onPairs(const std::vector<PairSample>& p) override {
    pairs.insert(pairs.end(), p.begin(), p.end());
    RunWriter::onPairs(p);
  }
};

const std::string kScenarioText = "name: run_folder_test\n# the scenario.yaml of the run, written as given\n";

// One run, written once, read by every test.
class WrittenRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    config_ = new SimulationConfig(swingPastABallAndACapsule());
    writer_ = new WatchedWriter(folder().string(), kScenarioText);
    summary_ = new SimulationSummary(simulate(*config_, writer_));
  }
  static void TearDownTestSuite() {
    delete writer_;
    delete summary_;
    delete config_;
    delete dir_;
  }
  static fs::path folder() { return dir_->path() / "run"; }

  static inline TempDir* dir_ = nullptr;
  static inline SimulationConfig* config_ = nullptr;
  static inline WatchedWriter* writer_ = nullptr;
  static inline SimulationSummary* summary_ = nullptr;
};

// A number as the CSV holds it: 9 significant digits, infinities and NaN as such.
void expectWritten(double read, double seen, const std::string& what) {
  if (std::isnan(seen)) EXPECT_TRUE(std::isnan(read)) << what;
  else if (std::isinf(seen)) EXPECT_EQ(read, seen) << what;
  else EXPECT_NEAR(read, seen, 6e-9 * std::abs(seen)) << what << ": read " << read << ", the observer saw " << seen;
}

TEST_F(WrittenRun, TheColumnsAreWhatTheObserverSaw) {
  const RunFolder f = readRunFolder(folder().string());
  const TimeSeries& ts = f.series;
  const std::vector<std::string>& dofs = config_->model.dofNames();
  ASSERT_EQ(dofs, (std::vector<std::string>{"joint1", "joint2", "joint3"}));
  // The header is the schema, in its order; written here independently of the library's table.
  std::map<std::string, std::function<double(const Sample&)>> value = {
      {"t", [](const Sample& s) { return s.t; }},
      {"m", [](const Sample& s) { return s.m; }},
      {"in_layer", [](const Sample& s) { return s.in_layer; }},
      {"r_plus_norm", [](const Sample& s) { return s.r_plus_norm; }},
      {"min_distance", [](const Sample& s) { return s.min_distance; }},
      {"min_self_distance", [](const Sample& s) { return s.min_self_distance; }},
      {"min_joint_margin", [](const Sample& s) { return s.min_joint_margin; }},
      {"sigma_min", [](const Sample& s) { return s.sigma_min; }},
      {"b_f", [](const Sample& s) { return s.b_f; }},
      {"tracking_error", [](const Sample& s) { return s.tracking_error; }},
      {"saturated", [](const Sample& s) { return s.saturated ? 1.0 : 0.0; }},
      {"contacts", [](const Sample& s) { return s.contacts; }},
      {"stale", [](const Sample& s) { return s.stale ? 1.0 : 0.0; }},
      {"tool_x", [](const Sample& s) { return s.tool.x(); }},
      {"tool_y", [](const Sample& s) { return s.tool.y(); }},
      {"tool_z", [](const Sample& s) { return s.tool.z(); }},
      {"ref_x", [](const Sample& s) { return s.tool_ref.x(); }},
      {"ref_y", [](const Sample& s) { return s.tool_ref.y(); }},
      {"ref_z", [](const Sample& s) { return s.tool_ref.z(); }},
      {"ssm_margin", [](const Sample& s) { return s.ssm_margin; }},
      {"ssm_separation", [](const Sample& s) { return s.ssm_separation; }},
      {"ssm_distance", [](const Sample& s) { return s.ssm_distance; }},
      {"speed_scale", [](const Sample& s) { return s.speed_scale; }},
  };
  for (size_t j = 0; j < dofs.size(); ++j) {
    const int i = static_cast<int>(j);
    value["q_" + dofs[j]] = [i](const Sample& s) { return s.q[i]; };
    value["qd_" + dofs[j]] = [i](const Sample& s) { return s.qd[i]; };
    value["qdd_" + dofs[j]] = [i](const Sample& s) { return s.qdd[i]; };
  }
  const std::vector<std::string> bodies = {"ball", "rod"};
  for (size_t b = 0; b < bodies.size(); ++b) {
    value[bodies[b] + "_visible"] = [b](const Sample& s) { return s.body_visible[b] ? 1.0 : 0.0; };
    for (int k = 0; k < 3; ++k) {
      value[bodies[b] + "_a" + "xyz"[k]] = [b, k](const Sample& s) { return s.body_points[2 * b][k]; };
      value[bodies[b] + "_b" + "xyz"[k]] = [b, k](const Sample& s) { return s.body_points[2 * b + 1][k]; };
    }
  }
  const std::vector<std::string>& cols = ts.columns();
  EXPECT_EQ(cols, timeSeriesColumns(dofs, bodies));
  ASSERT_EQ(cols.size(), value.size() + 2);  // and status, region
  EXPECT_EQ(cols[0], "t");
  EXPECT_EQ(cols[1], "status");
  EXPECT_EQ(cols[2], "region");
  EXPECT_EQ(cols[25], "q_joint1");
  EXPECT_EQ(cols.back(), "rod_bz");

  const std::vector<Sample>& seen = writer_->samples;
  ASSERT_EQ(seen.size(), 201u);  // 1 s at 200 Hz, both ends
  ASSERT_EQ(ts.rows(), seen.size());
  for (const std::string& c : cols) {
    if (c == "status" || c == "region") continue;
    ASSERT_TRUE(value.count(c)) << "unexpected column " << c;
    ASSERT_TRUE(ts.has(c)) << c;
    const std::vector<double>& v = ts[c];
    ASSERT_EQ(v.size(), seen.size()) << c;
    for (size_t i = 0; i < seen.size(); ++i) expectWritten(v[i], value[c](seen[i]), c + " at row " + std::to_string(i + 2));
  }
  size_t active = 0, boundary = 0, rod_seen = 0;
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(ts.status()[i], seen[i].status) << i;
    EXPECT_EQ(ts.region()[i], seen[i].region) << i;
    active += seen[i].region != Region::Outside;
    boundary += seen[i].region == Region::Boundary;
    rod_seen += seen[i].body_visible[1];
  }
  // The run exercises what the columns can hold: pairs active, the boundary layer, a body that appears,
  // a capsule whose ends differ, an infinite column.
  EXPECT_GT(active, 20u);
  EXPECT_GT(boundary, 0u);
  EXPECT_NEAR(static_cast<double>(rod_seen), 141, 1);  // from 0.3 s
  EXPECT_GT((seen.back().body_points[2] - seen.back().body_points[3]).norm(), 0.19);
  EXPECT_EQ(ts["min_self_distance"][0], kInf);
}

TEST_F(WrittenRun, ThePairsAreWhatTheObserverSaw) {
  const RunFolder f = readRunFolder(folder().string());
  ASSERT_TRUE(f.pairs.has_value());
  const std::vector<PairSample>& seen = writer_->pairs;
  ASSERT_GT(seen.size(), 20u);
  ASSERT_EQ(f.pairs->size(), seen.size());
  for (size_t i = 0; i < seen.size(); ++i) {
    const PairSample& p = (*f.pairs)[i];
    const std::string at = "pairs.csv row " + std::to_string(i + 2);
    EXPECT_EQ(p.pair, seen[i].pair) << at;
    expectWritten(p.t, seen[i].t, at + " t");
    expectWritten(p.r_plus, seen[i].r_plus, at + " r_plus");
    expectWritten(p.distance, seen[i].distance, at + " distance");
    for (int k = 0; k < 3; ++k) {
      expectWritten(p.point_a[k], seen[i].point_a[k], at + " a");
      expectWritten(p.point_b[k], seen[i].point_b[k], at + " b");
    }
  }
  // Each pair's time is a row's time, the same number in both files.
  const std::vector<double>& t = f.series["t"];
  for (const PairSample& p : *f.pairs) EXPECT_NE(std::find(t.begin(), t.end(), p.t), t.end()) << p.t;
}

TEST_F(WrittenRun, TheSummaryAndTheRunDescriptionReadBack) {
  const RunFolder f = readRunFolder(folder().string());
  const SimulationSummary& a = f.summary;
  const SimulationSummary& b = *summary_;
  // JSON keeps every double exactly; a value that is not finite is null, read back as what it was.
  EXPECT_EQ(a.scenario, "run_folder_test");
  EXPECT_EQ(a.scenario, b.scenario);
  EXPECT_EQ(a.robot, b.robot);
  EXPECT_EQ(a.controller, "vic");
  EXPECT_EQ(a.plant, b.plant);
  EXPECT_EQ(a.duration_s, b.duration_s);
  EXPECT_EQ(a.min_distance_m, b.min_distance_m);
  EXPECT_EQ(a.min_distance_time_s, b.min_distance_time_s);
  EXPECT_EQ(b.min_self_distance_m, kInf);  // no self pairs: written as null
  EXPECT_EQ(a.min_self_distance_m, kInf);
  EXPECT_EQ(a.min_joint_limit_margin_rad, b.min_joint_limit_margin_rad);
  EXPECT_EQ(a.max_risk_norm, b.max_risk_norm);
  EXPECT_GT(a.max_risk_norm, 0.0);
  EXPECT_EQ(a.tracking_error_rms_m, b.tracking_error_rms_m);
  EXPECT_EQ(a.tracking_error_max_m, b.tracking_error_max_m);
  EXPECT_EQ(a.time_in_region_s.protected_, b.time_in_region_s.protected_);
  EXPECT_EQ(a.time_in_region_s.boundary, b.time_in_region_s.boundary);
  EXPECT_EQ(a.time_in_region_s.outside, b.time_in_region_s.outside);
  EXPECT_EQ(a.region_transitions, b.region_transitions);
  EXPECT_GT(a.region_transitions, 0);
  EXPECT_EQ(a.time_in_buffer_s, b.time_in_buffer_s);
  EXPECT_EQ(a.max_joint_acc_rad_s2, b.max_joint_acc_rad_s2);
  EXPECT_EQ(a.safety_violations, b.safety_violations);
  for (const auto& [x, y] : {std::pair{&a.environment_contact, &b.environment_contact}, std::pair{&a.self_contact, &b.self_contact},
                             std::pair{&a.joint_limit, &b.joint_limit}}) {
    EXPECT_EQ(x->events, y->events);
    EXPECT_EQ(x->samples, y->samples);
    EXPECT_EQ(x->time_s, y->time_s);
    EXPECT_EQ(x->worst, y->worst);
    EXPECT_EQ(y->first_s, -1);  // none: written as null
    EXPECT_EQ(x->first_s, -1);
  }
  EXPECT_EQ(a.metrics.from, b.metrics.from);
  EXPECT_EQ(b.metrics.to, a.metrics.to);  // inf: written as null
  EXPECT_EQ(a.nonfinite_commands, b.nonfinite_commands);
  EXPECT_EQ(a.saturated_cycles, b.saturated_cycles);
  EXPECT_EQ(a.control_cycles, 2001);
  EXPECT_EQ(a.stale_cycles, b.stale_cycles);
  EXPECT_EQ(a.human_frames_used, b.human_frames_used);
  EXPECT_EQ(a.human_hidden_cycles, b.human_hidden_cycles);
  EXPECT_EQ(a.cycle_time_us_median, b.cycle_time_us_median);
  EXPECT_EQ(a.cycle_time_us_p99, b.cycle_time_us_p99);
  EXPECT_EQ(a.cycle_time_us_max, b.cycle_time_us_max);
  EXPECT_EQ(a.wall_time_s, b.wall_time_s);
  EXPECT_EQ(a.realtime_factor, b.realtime_factor);
  // Written again, the summary read back is the file.
  EXPECT_EQ(summaryJson(a), slurp(folder() / "summary.json"));

  const RunInfo& r = f.run;
  EXPECT_EQ(r.scenario, "run_folder_test");
  EXPECT_EQ(r.source, "run_folder_test.yaml");
  EXPECT_EQ(r.robot, "planar3");
  EXPECT_EQ(r.dof_names, config_->model.dofNames());
  EXPECT_EQ(r.plant, "kinematic");
  EXPECT_EQ(r.controller, "vic");
  EXPECT_EQ(r.rates.control, 2000);
  EXPECT_EQ(r.rates.log, 200);
  EXPECT_EQ(r.duration_s, 1.0);
  EXPECT_EQ(r.cartesian_buffer_m, config_->risk.cartesian_buffer);
  EXPECT_EQ(r.sigma_threshold, config_->vic.sigma_threshold);
  const RiskSpace space(config_->model, config_->scene, config_->risk);
  ASSERT_EQ(r.pairs.size(), space.pairs().size());
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    EXPECT_EQ(r.pairs[i].name, space.pairs()[i].name) << i;
    EXPECT_EQ(r.pairs[i].kind, "environment") << i;
    EXPECT_EQ(r.pairs[i].buffer, space.pairs()[i].buffer) << i;
  }
  ASSERT_EQ(r.environment.size(), 2u);
  EXPECT_EQ(r.environment[0].name, "ball");
  EXPECT_EQ(r.environment[0].kind, "sphere");
  EXPECT_TRUE(r.environment[0].fixed);
  EXPECT_EQ(r.environment[1].name, "rod");
  EXPECT_EQ(r.environment[1].kind, "capsule");
  EXPECT_FALSE(r.environment[1].fixed);
  EXPECT_TRUE(r.humans.empty());
  EXPECT_EQ(f.scenario_yaml, kScenarioText);
}

TEST_F(WrittenRun, WithoutRecordedPairsThereIsNoPairsFile) {
  SimulationConfig c = swingPastABallAndACapsule();
  c.duration = 0.1;
  c.record_pairs = false;
  const fs::path dir = dir_->path() / "no_pairs";
  {
    RunWriter writer(dir.string(), kScenarioText);
    simulate(c, &writer);
  }
  EXPECT_FALSE(fs::exists(dir / "pairs.csv"));
  const RunFolder f = readRunFolder(dir.string());
  EXPECT_FALSE(f.pairs.has_value());
  EXPECT_EQ(f.series.rows(), 21u);
}

TEST_F(WrittenRun, AColumnThatIsNotThereIsAnInputErrorNamingTheFile) {
  const RunFolder f = readRunFolder(folder().string());
  try {
    (void)f.series["q_joint4"];
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), (folder() / "timeseries.csv").string());
    EXPECT_EQ(e.value(), "q_joint4");
    EXPECT_NE(e.problem().find("missing column"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(f.series.has("region"));
  EXPECT_THROW((void)f.series["region"], InputError);  // words: region()
}

// ---- damaged files -------------------------------------------------------------------------------------

std::vector<std::string> lines(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void writeLines(const fs::path& p, const std::vector<std::string>& ls) {
  std::ofstream out(p, std::ios::binary);
  for (const auto& l : ls) out << l << '\n';
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

std::string join(const std::vector<std::string>& fields) {
  std::string out;
  for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + fields[i];
  return out;
}

size_t indexOf(const std::vector<std::string>& v, const std::string& x) {
  return static_cast<size_t>(std::find(v.begin(), v.end(), x) - v.begin());
}

// The 0-based index of the first line at or after `from` that contains `text`.
size_t lineWith(const std::vector<std::string>& ls, const std::string& text, size_t from = 0) {
  for (size_t i = from; i < ls.size(); ++i)
    if (ls[i].find(text) != std::string::npos) return i;
  ADD_FAILURE() << "no line with " << text;
  return 0;
}

// A line `"key": value` of a JSON file with another value (its comma kept).
std::string withValue(const std::string& line, const std::string& value) {
  const bool comma = !line.empty() && line.back() == ',';
  return line.substr(0, line.find(':') + 2) + value + (comma ? "," : "");
}

struct Damage {
  const char* what;
  const char* file;
  // Edits the file's lines; returns the line (1-based) that the error must name (0: none).
  std::function<int(std::vector<std::string>&)> edit;
  std::string field, value, problem;  // the error's field and value (exact), a part of its problem
};

TEST_F(WrittenRun, ADamagedFileIsAnInputErrorNamingTheFileTheLineAndTheColumn) {
  const std::vector<std::string> header = split(lines(folder() / "timeseries.csv")[0]);
  const auto cell = [&](std::vector<std::string>& ls, size_t line, const std::string& column, const std::string& text) {
    std::vector<std::string> f = split(ls[line - 1]);
    f[indexOf(header, column)] = text;
    ls[line - 1] = join(f);
  };
  const std::vector<Damage> damages = {
      {"a short row", "timeseries.csv",
       [](std::vector<std::string>& ls) {
         ls[2] = ls[2].substr(0, ls[2].rfind(','));
         return 3;
       },
       "row", std::to_string(header.size() - 1) + " fields", "truncated"},
      {"a row with a field too many", "timeseries.csv",
       [](std::vector<std::string>& ls) {
         ls[40] += ",0";
         return 41;
       },
       "row", std::to_string(header.size() + 1) + " fields", "expected " + std::to_string(header.size())},
      {"the start of a number", "timeseries.csv",
       [&](std::vector<std::string>& ls) {
         cell(ls, 4, "min_distance", "1.5e");
         return 4;
       },
       "column 7 (min_distance)", "1.5e", "not a number"},
      {"a word for a number", "timeseries.csv",
       [&](std::vector<std::string>& ls) {
         cell(ls, 9, "q_joint2", "abc");
         return 9;
       },
       "column 27 (q_joint2)", "abc", "not a number"},
      {"an unknown region", "timeseries.csv",
       [&](std::vector<std::string>& ls) {
         cell(ls, 5, "region", "S_X");
         return 5;
       },
       "column 3 (region)", "S_X", "expected S_O, S_P or S_B"},
      {"an unknown status", "timeseries.csv",
       [&](std::vector<std::string>& ls) {
         cell(ls, 6, "status", "fine");
         return 6;
       },
       "column 2 (status)", "fine", "expected ok, "},
      {"a renamed column", "timeseries.csv",
       [&](std::vector<std::string>& ls) {
         cell(ls, 1, "sigma_min", "sigma");
         return 1;
       },
       "column 10 (sigma)", "sigma", "unknown column"},
      {"a column left out", "timeseries.csv",
       [&](std::vector<std::string>& ls) {
         const size_t c = indexOf(header, "rod_ay");
         for (auto& l : ls) {
           std::vector<std::string> f = split(l);
           f.erase(f.begin() + static_cast<long>(c));
           l = join(f);
         }
         return 1;
       },
       "header", "rod_ay", "missing column"},
      {"an empty file", "timeseries.csv",
       [](std::vector<std::string>& ls) {
         ls.clear();
         return 1;
       },
       "header", "", "empty file"},
      {"a pair that run.json does not list", "pairs.csv",
       [](std::vector<std::string>& ls) {
         std::vector<std::string> f = split(ls[6]);
         f[1] = "99";
         ls[6] = join(f);
         return 7;
       },
       "column 2 (pair)", "99", "not a pair index"},
      {"a short pairs row", "pairs.csv",
       [](std::vector<std::string>& ls) {
         ls[1] = ls[1].substr(0, ls[1].find(','));
         return 2;
       },
       "row", "1 fields", "truncated"},
      {"a key left out", "summary.json",
       [](std::vector<std::string>& ls) {
         ls.erase(ls.begin() + static_cast<long>(lineWith(ls, "\"safety_violations\"")));
         return 1;  // the object that lacks it
       },
       "safety_violations", "", "missing key"},
      {"a word for a number", "summary.json",
       [](std::vector<std::string>& ls) {
         const size_t i = lineWith(ls, "\"max_risk_norm\"");
         ls[i] = withValue(ls[i], "\"big\"");
         return static_cast<int>(i + 1);
       },
       "max_risk_norm", "\"big\"", "expected a number"},
      {"a nested key of the wrong type", "summary.json",
       [](std::vector<std::string>& ls) {
         const size_t i = lineWith(ls, "\"p99\"", lineWith(ls, "\"cycle_time_us\""));
         ls[i] = withValue(ls[i], "[1]");
         return static_cast<int>(i + 1);
       },
       "cycle_time_us.p99", "[1]", "expected a number"},
      {"a pair name that is not a string", "run.json",
       [](std::vector<std::string>& ls) {
         const size_t i = lineWith(ls, "\"name\"", lineWith(ls, "\"name\"", lineWith(ls, "\"pairs\"")) + 1);
         ls[i] = withValue(ls[i], "7");
         return static_cast<int>(i + 1);
       },
       "pairs[1].name", "7", "expected a string"},
      {"a syntax error", "run.json",
       [](std::vector<std::string>& ls) {
         const size_t i = lineWith(ls, "\"robot\"");
         ls[i] = "  \"robot\" \"planar3\",";
         return static_cast<int>(i + 1);
       },
       "run.json", "  \"robot\" \"planar3\",", "not valid JSON"},
  };
  for (const Damage& d : damages) {
    const fs::path dir = dir_->path() / "damaged";
    fs::remove_all(dir);
    fs::copy(folder(), dir, fs::copy_options::recursive);
    std::vector<std::string> ls = lines(dir / d.file);
    const int line = d.edit(ls);
    writeLines(dir / d.file, ls);
    try {
      readRunFolder(dir.string());
      ADD_FAILURE() << d.what << " in " << d.file << ": no error";
    } catch (const InputError& e) {
      const std::string at = std::string(d.what) + " in " + d.file + ": " + e.what();
      EXPECT_EQ(e.source(), (dir / d.file).string()) << at;
      EXPECT_EQ(e.line(), line) << at;
      EXPECT_EQ(e.field(), d.field) << at;
      EXPECT_EQ(e.value(), d.value) << at;
      EXPECT_NE(e.problem().find(d.problem), std::string::npos) << at;
      // what() reads file:line: field: problem
      EXPECT_EQ(std::string(e.what()).rfind((dir / d.file).string() + ":" + std::to_string(line) + ": ", 0), 0u) << at;
    }
  }
}

TEST_F(WrittenRun, AMissingFileIsAnInputErrorNamingIt) {
  for (const char* file : {"run.json", "summary.json", "scenario.yaml", "timeseries.csv"}) {
    const fs::path dir = dir_->path() / "incomplete";
    fs::remove_all(dir);
    fs::copy(folder(), dir, fs::copy_options::recursive);
    fs::remove(dir / file);
    try {
      readRunFolder(dir.string());
      ADD_FAILURE() << "without " << file << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), (dir / file).string()) << e.what();
      EXPECT_NE(e.problem().find("cannot open file"), std::string::npos) << e.what();
    }
  }
}

TEST_F(WrittenRun, AnEmptyCellReadsAsNaN) {
  const fs::path dir = dir_->path() / "empty_cell";
  fs::remove_all(dir);
  fs::copy(folder(), dir, fs::copy_options::recursive);
  std::vector<std::string> ls = lines(dir / "timeseries.csv");
  const std::vector<std::string> header = split(ls[0]);
  std::vector<std::string> f = split(ls[10]);
  f[indexOf(header, "tracking_error")] = "";
  ls[10] = join(f);
  writeLines(dir / "timeseries.csv", ls);
  const RunFolder r = readRunFolder(dir.string());
  EXPECT_TRUE(std::isnan(r.series["tracking_error"][9]));
  EXPECT_FALSE(std::isnan(r.series["tracking_error"][8]));
  EXPECT_FALSE(std::isnan(r.series["min_distance"][9]));
}

}  // namespace
}  // namespace riskspace
