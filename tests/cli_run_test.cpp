// The riskspace program's `run`, `sweep` and `plot`: the files they write, what is in them, their errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "cli_support.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;

using test::CliRun;
using test::Csv;
using test::readCsv;
using test::readJson;
using test::run;
using test::shell;
using test::slurp;
using test::TempDir;

const std::string kExperiment1 = RISKSPACE_SOURCE_DIR "/scenarios/paper/experiment1.yaml";

// Experiment 1 up to 2.5 s: the obstacle appears at 1.79 s, so the run has all three phases.
class RunCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    result_ = new CliRun(run("run " + kExperiment1 + " --set duration=2.5 -o " + dir_->str("e1")));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete result_;
  }
  static fs::path folder() { return dir_->path() / "e1"; }
  static inline TempDir* dir_ = nullptr;
  static inline CliRun* result_ = nullptr;
};

TEST_F(RunCommand, WritesEveryFile) {
  ASSERT_EQ(result_->status, 0) << result_->out;
  for (const char* f : {"timeseries.csv", "pairs.csv", "summary.json", "run.json", "scenario.yaml"})
    EXPECT_TRUE(fs::exists(folder() / f)) << f;
  // The table on stdout, and where the files are.
  EXPECT_NE(result_->out.find("min distance"), std::string::npos) << result_->out;
  EXPECT_NE(result_->out.find("results in " + folder().string()), std::string::npos) << result_->out;
}

TEST_F(RunCommand, SummaryHasTheDocumentedKeysAndConsistentValues) {
  ASSERT_EQ(result_->status, 0) << result_->out;
  const auto s = readJson(folder() / "summary.json");
  for (const char* k : {"min_distance_m", "min_self_distance_m", "min_joint_limit_margin_rad", "max_risk_norm", "tracking_error_rms_m",
                        "tracking_error_max_m", "time_in_region_s", "region_transitions", "max_joint_acc_rad_s2", "safety_violations",
                        "environment_contact", "self_contact", "joint_limit", "metrics", "nonfinite_commands", "cycle_time_us", "controller", "robot", "scenario", "duration_s", "saturated_cycles"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["scenario"], "experiment1");
  EXPECT_EQ(s["controller"], "vic");
  EXPECT_DOUBLE_EQ(s["duration_s"].get<double>(), 2.5);  // the --set reached the simulation
  const auto& reg = s["time_in_region_s"];
  const double total = reg["S_P"].get<double>() + reg["S_B"].get<double>() + reg["S_O"].get<double>();
  EXPECT_NEAR(total, 2.5, 1.0 / 20000);
  // Nothing near the robot before 1.79 s: at least that long outside the risk space.
  EXPECT_GE(reg["S_O"].get<double>(), 1.79 - 1e-3);
  EXPECT_GE(s["region_transitions"].get<int>(), 1);
  const auto& ct = s["cycle_time_us"];
  EXPECT_LE(ct["median"].get<double>(), ct["p99"].get<double>());
  EXPECT_LE(ct["p99"].get<double>(), ct["max"].get<double>());
  EXPECT_EQ(s["safety_violations"], 0);
  for (const char* kind : {"environment_contact", "self_contact", "joint_limit"}) {
    EXPECT_EQ(s[kind]["events"], 0) << kind;
    EXPECT_TRUE(s[kind]["first_s"].is_null()) << kind;
  }
  EXPECT_EQ(s["metrics"]["from_s"], 0.0);
  EXPECT_TRUE(s["metrics"]["to_s"].is_null());  // to the end
  EXPECT_EQ(s["nonfinite_commands"], 0);
  // The summary the program prints starts with the safety verdict.
  EXPECT_EQ(result_->out.rfind("safety: no violations", 0), 0u) << result_->out;
}

TEST_F(RunCommand, TimeSeriesHasTheDocumentedColumnsAndAgreesWithTheSummary) {
  ASSERT_EQ(result_->status, 0) << result_->out;
  const RunFolder run_folder = readRunFolder(folder().string());
  const TimeSeries& ts = run_folder.series;
  for (const char* c : {"t", "status", "region", "m", "r_plus_norm", "min_distance", "min_self_distance", "min_joint_margin",
                        "sigma_min", "tracking_error", "q_elbow_joint", "qd_elbow_joint", "qdd_elbow_joint", "obstacle_visible"})
    EXPECT_NE(std::find(ts.columns().begin(), ts.columns().end(), c), ts.columns().end()) << c;
  // Logged at 200 Hz for 2.5 s, both ends included.
  ASSERT_EQ(ts.rows(), 501u);
  const std::vector<double>& t = ts["t"];
  EXPECT_NEAR(t[500], 2.5, 1e-9);
  const SimulationSummary& s = run_folder.summary;
  double min_d = INFINITY, max_r = 0, max_e = 0;
  for (size_t i = 0; i < ts.rows(); ++i) {
    min_d = std::min(min_d, ts["min_distance"][i]);
    max_r = std::max(max_r, ts["r_plus_norm"][i]);
    max_e = std::max(max_e, ts["tracking_error"][i]);
    // The obstacle is visible exactly from its appearance on (the log sees what the world holds).
    EXPECT_EQ(ts["obstacle_visible"][i] == 1.0, t[i] >= 1.79 - 1e-9) << "t = " << t[i];
  }
  // The summary looks at every control cycle, the log at every 100th: the summary's extremes are at
  // least as extreme, and the log's are close (the motion is smooth).
  EXPECT_LE(s.min_distance_m, min_d + 1e-9);
  EXPECT_GE(s.max_risk_norm, max_r - 1e-9);
  EXPECT_GE(s.tracking_error_max_m, max_e - 1e-9);
  EXPECT_NEAR(s.min_distance_m, min_d, 5e-3);
  EXPECT_NEAR(s.tracking_error_max_m, max_e, 2e-3);
  // Before the obstacle no pair is active and the distance column is the robot's to nothing (infinite).
  EXPECT_EQ(ts["m"][0], 0);
  EXPECT_EQ(ts.region()[0], Region::Outside);
  EXPECT_EQ(ts["min_distance"][0], INFINITY);
}

TEST_F(RunCommand, TheWrittenScenarioReproducesTheRun) {
  ASSERT_EQ(result_->status, 0) << result_->out;
  // scenario.yaml holds the overrides: loading it gives the same configuration...
  const SimulationConfig c = loadScenario((folder() / "scenario.yaml").string());
  EXPECT_DOUBLE_EQ(c.duration, 2.5);
  EXPECT_EQ(c.name, "experiment1");
  // ...and running it gives the same numbers, bit for bit.
  TempDir again;
  const CliRun r = run("run -q " + (folder() / "scenario.yaml").string() + " -o " + again.str("e1"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(r.out.empty()) << "--quiet printed: " << r.out;
  const auto a = readJson(folder() / "summary.json"), b = readJson(again.path() / "e1" / "summary.json");
  for (const char* k : {"min_distance_m", "max_risk_norm", "tracking_error_rms_m", "max_joint_acc_rad_s2"})
    EXPECT_EQ(a[k].get<double>(), b[k].get<double>()) << k;
  EXPECT_EQ(slurp(folder() / "timeseries.csv"), slurp(again.path() / "e1" / "timeseries.csv"));
}

TEST(CliRun, ProgressBarOnATerminal) {
  // `script` gives the program a terminal; the bar is drawn on stderr and reaches 100 %.
  if (std::system("command -v script > /dev/null 2>&1") != 0) GTEST_SKIP() << "no `script` to provide a terminal";
  TempDir dir;
  const std::string inner = std::string(RISKSPACE_CLI) + " run " + kExperiment1 + " --set duration=0.5 -o " + dir.str("e1");
  const CliRun r = shell("script -qec '" + inner + "' /dev/null");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("100.0%"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[####"), std::string::npos) << r.out;
  // Without a terminal (the other tests) there is no bar.
  const CliRun plain = run("run " + kExperiment1 + " --set duration=0.5 -o " + dir.str("e2"));
  EXPECT_EQ(plain.out.find("100.0%"), std::string::npos) << plain.out;
}

TEST(CliRun, ErrorsNameTheFileFieldAndValue) {
  TempDir dir;
  CliRun r = run("run " + dir.str("missing.yaml") + " -o " + dir.str("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("missing.yaml"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "out")) << "a failed run left a folder";

  r = run("run " + kExperiment1 + " --set controller.sigma_treshold=0.1 -o " + dir.str("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("experiment1.yaml"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sigma_treshold"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sigma_threshold"), std::string::npos) << "no suggestion: " << r.out;

  r = run("run " + kExperiment1 + " --set controller.k_r=-5 -o " + dir.str("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("controller.k_r"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("-5"), std::string::npos) << r.out;

  r = run("run " + kExperiment1 + " --set duration -o " + dir.str("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("expected key=value"), std::string::npos) << r.out;
}

TEST(CliSweep, GridOfRunsAndItsTable) {
  TempDir dir;
  const CliRun r = run("sweep " + kExperiment1 +
                       " --set duration=2.2 --set controller.type=vic,transpose_jacobian --set risk.cartesian_buffer=0.2,0.3 -j 2 -o " +
                       dir.str("grid"));
  ASSERT_EQ(r.status, 0) << r.out;
  const Csv t = readCsv(dir.path() / "grid" / "sweep.csv");
  ASSERT_EQ(t.rows.size(), 4u);  // 1 × 2 × 2
  for (const char* c : {"run", "duration", "controller.type", "risk.cartesian_buffer", "min_distance_m", "tracking_error_rms_m",
                        "safety_violations", "environment_contacts", "self_contacts", "joint_limit_violations",
                        "min_self_distance_m", "min_joint_limit_margin_rad", "max_joint_acc_rad_s2", "error"})
    EXPECT_GE(t.col(c), 0) << c;
  std::map<std::pair<std::string, std::string>, double> rms;  // tracking error by grid point
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const std::string name = t.rows[i][0];
    ASSERT_TRUE(fs::exists(dir.path() / "grid" / name / "summary.json")) << name;
    const auto s = readJson(dir.path() / "grid" / name / "summary.json");
    // The table is the runs' summaries (at full precision).
    EXPECT_EQ(t.num(i, "min_distance_m"), s["min_distance_m"].get<double>()) << name;
    EXPECT_EQ(t.num(i, "tracking_error_rms_m"), s["tracking_error_rms_m"].get<double>()) << name;
    for (const char* count : {"safety_violations", "saturated_cycles", "stale_cycles", "nonfinite_commands", "region_transitions"})
      EXPECT_EQ(t.num(i, count), s[count].get<double>()) << name << " " << count;
    EXPECT_EQ(t.num(i, "environment_contacts"), s["environment_contact"]["events"].get<double>()) << name;
    EXPECT_EQ(t.num(i, "self_contacts"), s["self_contact"]["events"].get<double>()) << name;
    EXPECT_EQ(t.num(i, "joint_limit_violations"), s["joint_limit"]["events"].get<double>()) << name;
    EXPECT_EQ(t.num(i, "max_joint_acc_rad_s2"), s["max_joint_acc_rad_s2"].get<double>()) << name;
    EXPECT_EQ(t.rows[i][static_cast<size_t>(t.col("controller.type"))], s["controller"].get<std::string>() == "vic" ? "vic" : "transpose_jacobian");
    EXPECT_TRUE(t.rows[i][static_cast<size_t>(t.col("error"))].empty());
    // Each run folder holds the scenario with its own grid point applied.
    const SimulationConfig c = loadScenario((dir.path() / "grid" / name / "scenario.yaml").string());
    EXPECT_DOUBLE_EQ(c.risk.cartesian_buffer, std::stod(t.rows[i][static_cast<size_t>(t.col("risk.cartesian_buffer"))]));
    rms[{t.rows[i][static_cast<size_t>(t.col("controller.type"))], t.rows[i][static_cast<size_t>(t.col("risk.cartesian_buffer"))]}] =
        t.num(i, "tracking_error_rms_m");
  }
  ASSERT_EQ(rms.size(), 4u);
  // The axes change the outcome: a grid of identical runs would pass everything above. (Not the closest
  // distance: that is reached when the obstacle appears, whatever the controller.)
  const auto key = [](const char* a, const char* b) { return std::make_pair(std::string(a), std::string(b)); };
  EXPECT_NE(rms[key("vic", "0.2")], rms[key("vic", "0.3")]);
  EXPECT_NE(rms[key("vic", "0.3")], rms[key("transpose_jacobian", "0.3")]);
  // A grid point run on its own, in one thread, gives the same numbers as in the parallel sweep.
  const CliRun one = run("run -q " + kExperiment1 + " --set duration=2.2 --set controller.type=transpose_jacobian --set risk.cartesian_buffer=0.3 -o " +
                         dir.str("one"));
  ASSERT_EQ(one.status, 0) << one.out;
  EXPECT_EQ(readJson(dir.path() / "one" / "summary.json")["tracking_error_rms_m"].get<double>(), rms[key("transpose_jacobian", "0.3")]);
}

TEST(CliSweep, InvalidGridPointStopsBeforeAnyRun) {
  TempDir dir;
  const CliRun r = run("sweep " + kExperiment1 + " --set controller.k_r=100,-1 -o " + dir.str("grid"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("controller.k_r"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir.path() / "grid" / "run_000")) << "ran before validating the whole grid";
}

// Width and height from a PNG's IHDR chunk (0 × 0 when not a PNG).
std::pair<unsigned, unsigned> pngSize(const fs::path& p) {
  const std::string s = slurp(p);
  if (s.size() < 24 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || s.compare(12, 4, "IHDR") != 0) return {0, 0};
  auto be = [&](size_t o) {
    return (static_cast<unsigned>(static_cast<unsigned char>(s[o])) << 24) | (static_cast<unsigned>(static_cast<unsigned char>(s[o + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(s[o + 2])) << 8) | static_cast<unsigned>(static_cast<unsigned char>(s[o + 3]));
  };
  return {be(16), be(20)};
}

TEST_F(RunCommand, PlotDrawsTheFiguresWithTheBoundaryLayerShaded) {
  ASSERT_EQ(result_->status, 0) << result_->out;
  const fs::path out = dir_->path() / "plots";
  const CliRun r = run("plot " + folder().string() + " -o " + out.string());
  if (r.status != 0 && r.out.find("matplotlib") != std::string::npos) GTEST_SKIP() << "no matplotlib: " << r.out;
  ASSERT_EQ(r.status, 0) << r.out;
  // Six panels at 7 × 3 in and the stacked overview at 7 × 8 in, 120 dpi.
  for (const char* f : {"distance.png", "self_distance.png", "joint_margin.png", "risk.png", "tracking.png", "singular_values.png"})
    EXPECT_EQ(pngSize(out / f), std::make_pair(840u, 360u)) << f;
  EXPECT_EQ(pngSize(out / "overview.png"), std::make_pair(840u, 960u));
  // The shaded intervals are the run's S_B intervals, read independently from the time series.
  const TimeSeries ts = readRunFolder(folder().string()).series;
  const std::vector<double>& t = ts["t"];
  std::vector<std::pair<double, double>> expect;
  bool in = false;
  for (size_t i = 0; i < ts.rows(); ++i) {
    const bool b = ts.region()[i] == Region::Boundary;
    if (b && !in) expect.emplace_back(t[i], t[i]);
    if (!b && in) expect.back().second = t[i];
    if (b && i + 1 == ts.rows()) expect.back().second = t[i];
    in = b;
  }
  ASSERT_FALSE(expect.empty()) << "the run never entered the boundary layer: the shading is not exercised";
  const auto fig = readJson(out / "figures.json");
  ASSERT_EQ(fig["boundary_layer_intervals_s"].size(), expect.size());
  for (size_t i = 0; i < expect.size(); ++i) {
    EXPECT_DOUBLE_EQ(fig["boundary_layer_intervals_s"][i][0].get<double>(), expect[i].first);
    EXPECT_DOUBLE_EQ(fig["boundary_layer_intervals_s"][i][1].get<double>(), expect[i].second);
  }
  EXPECT_EQ(fig["figures"].size(), 7u);
}

TEST(CliPlot, RefusesAFolderThatIsNotARun) {
  TempDir dir;
  const CliRun r = run("plot " + dir.path().string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("no timeseries.csv"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace riskspace
