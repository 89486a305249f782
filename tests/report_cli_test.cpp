// `riskspace report`: the data inside the HTML is the run's (docs/report.md), downsampled as documented,
// and a long run stays small. What the page draws is checked in a browser (tests/browser/).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "cli_support.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

using test::CliRun;
using test::run;
using test::slurp;

// The JSON document inside the report.
json reportData(const fs::path& html) {
  const std::string s = slurp(html);
  const std::string open = "<script id=\"riskspace-data\" type=\"application/json\">";
  const size_t a = s.find(open);
  if (a == std::string::npos) return json();
  const size_t b = s.find("</script>", a);
  std::string text = s.substr(a + open.size(), b - a - open.size());
  for (size_t i = 0; (i = text.find("<\\/", i)) != std::string::npos;) text.replace(i, 3, "</");
  return json::parse(text);
}

using test::TempDir;

const std::string kExperiment1 = RISKSPACE_SOURCE_DIR "/scenarios/paper/experiment1.yaml";

TEST(Report, HoldsTheRunsDataDownsampledAsDocumented) {
  TempDir dir;
  const fs::path run_dir = dir.path() / "e1";
  ASSERT_EQ(run("run -q " + kExperiment1 + " --set duration=4 -o " + run_dir.string()).status, 0);
  const CliRun r = run("report " + run_dir.string());
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_TRUE(fs::exists(run_dir / "report.html"));
  const json d = reportData(run_dir / "report.html");
  ASSERT_TRUE(d.is_object()) << "no data in the report";
  EXPECT_EQ(d["schema"], "riskspace.report/1");
  EXPECT_EQ(d["title"], "experiment1");
  const json summary = json::parse(slurp(run_dir / "summary.json"));
  EXPECT_EQ(d["summary"], summary);
  EXPECT_EQ(d["scenario_yaml"], slurp(run_dir / "scenario.yaml"));

  // Bodies: the UR5e's 8 capsules, then the obstacle.
  const SimulationConfig c = loadScenario((run_dir / "scenario.yaml").string());
  const RiskSpace space(c.model, c.scene, c.risk);
  const size_t nr = space.robotBodies().size(), nb = nr + c.scene.bodies.size();
  ASSERT_EQ(d["bodies"].size(), nb);
  EXPECT_EQ(d["bodies"][0]["group"], "robot");
  EXPECT_EQ(d["bodies"][nr]["name"], "obstacle");
  EXPECT_EQ(d["bodies"][nr]["kind"], "sphere");
  EXPECT_DOUBLE_EQ(d["bodies"][nr]["radius"].get<double>(), 0.06);

  // Frames: 30 per simulated second, 120 while a pair is active, at most 60 per second over the run; the
  // first and last rows and the closest approach included, in time order.
  const RunFolder folder = readRunFolder(run_dir.string());
  const TimeSeries& ts = folder.series;
  const std::vector<double>& ts_t = ts["t"];
  const std::vector<double>& ts_d = ts["min_distance"];
  const json& f = d["frames"];
  const size_t nf = f["t"].size();
  EXPECT_LE(nf, static_cast<size_t>(60 * 4));
  EXPECT_GE(nf, static_cast<size_t>(30 * 4));
  EXPECT_DOUBLE_EQ(f["t"][0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(f["t"][nf - 1].get<double>(), 4.0);
  size_t active_frames = 0;
  for (size_t k = 1; k < nf; ++k) {
    const double t0 = f["t"][k - 1].get<double>(), t1 = f["t"][k].get<double>();
    ASSERT_GT(t1, t0);
    EXPECT_LE(t1 - t0, 1.0 / 30 + 1.0 / 200 + 1e-9) << "t = " << t0;  // at most 30 frames/s, of 200 Hz rows
    if (f["region"][k - 1].get<int>() != 0 && f["region"][k].get<int>() != 0) {
      EXPECT_LE(t1 - t0, 1.0 / 100 + 1e-9) << "while avoiding, t = " << t0;  // 200 Hz log: every 2nd row
      ++active_frames;
    }
  }
  EXPECT_GT(active_frames, 30u);
  {
    double best = INFINITY, t_best = -1;
    for (size_t i = 0; i < ts.rows(); ++i)
      if (ts_d[i] < best) best = ts_d[i], t_best = ts_t[i];
    bool found = false;
    for (const auto& v : f["t"]) found = found || std::abs(v.get<double>() - t_best) < 1e-9;
    EXPECT_TRUE(found) << "the closest approach (t = " << t_best << ") is not a frame";
  }
  ASSERT_EQ(f["a"].size(), nf * nb * 3);
  ASSERT_EQ(f["q"].size(), nf * nb * 4);
  ASSERT_EQ(f["visible"].size(), nf * nb);
  ASSERT_EQ(f["pair_offsets"].size(), nf + 1);
  const size_t np = f["pair_offsets"][nf].get<size_t>();
  EXPECT_EQ(f["pair_data"].size(), 7 * np);
  ASSERT_EQ(f["pair_index"].size(), np);
  ASSERT_EQ(f["pair_distance"].size(), np);
  // The pairs are the risk space's, in its order; each frame's pairs are pairs.csv's rows at that time.
  ASSERT_EQ(d["pairs"].size(), space.pairs().size());
  for (size_t i = 0; i < space.pairs().size(); ++i) EXPECT_EQ(d["pairs"][i]["name"], space.pairs()[i].name) << i;
  {
    ASSERT_TRUE(folder.pairs.has_value()) << "no pairs.csv";
    for (size_t k = 0; k < nf; ++k) {
      const double t = f["t"][k].get<double>();
      std::vector<std::array<double, 3>> want, got;  // pair, distance, r_plus
      for (const PairSample& p : *folder.pairs)
        if (std::abs(p.t - t) < 1e-9) want.push_back({static_cast<double>(p.pair), p.distance, p.r_plus});
      for (size_t p = f["pair_offsets"][k].get<size_t>(); p < f["pair_offsets"][k + 1].get<size_t>(); ++p)
        got.push_back({f["pair_index"][p].get<double>(), f["pair_distance"][p].get<double>(), f["pair_data"][7 * p + 6].get<double>()});
      ASSERT_EQ(got.size(), want.size()) << "t = " << t;
      for (size_t j = 0; j < got.size(); ++j) {
        EXPECT_EQ(got[j][0], want[j][0]) << "t = " << t;
        EXPECT_NEAR(got[j][1], want[j][1], 1e-5 * (1 + std::abs(want[j][1]))) << "t = " << t;
        EXPECT_NEAR(got[j][2], want[j][2], 1e-5 * (1 + std::abs(want[j][2]))) << "t = " << t;
      }
    }
  }

  // Each frame's robot is the FK of that row's q (to the stored 0.1 mm), and the obstacle is visible from
  // its appearance at 1.79 s to its release at 3.16 s.
  KinematicsWorkspace kin(c.model);
  Eigen::VectorXd q(c.model.dof());
  size_t with_pairs = 0;
  for (size_t k = 0; k < nf; ++k) {
    const double t = f["t"][k].get<double>();
    size_t row = 0;
    while (row + 1 < ts.rows() && ts_t[row] < t - 1e-9) ++row;
    for (int j = 0; j < c.model.dof(); ++j) q[j] = ts["q_" + c.model.dofNames()[static_cast<size_t>(j)]][row];
    forwardKinematics(c.model, kin, q);
    for (size_t b = 0; b < nr; ++b) {
      const WorldShape w = robotWorldShape(space, kin, static_cast<int>(b));
      for (int i = 0; i < 3; ++i) ASSERT_NEAR(f["a"][(k * nb + b) * 3 + i].get<double>(), w.a[i], 5.1e-5) << "frame " << k << " body " << b;
    }
    EXPECT_EQ(f["visible"][k * nb + nr].get<int>() == 1, t >= 1.79 - 1e-9 && t < 3.16 - 1e-9) << "t = " << t;
    with_pairs += f["pair_offsets"][k + 1].get<size_t>() > f["pair_offsets"][k].get<size_t>();
    // Regions as logged.
    const Region reg = ts.region()[row];
    EXPECT_EQ(f["region"][k].get<int>(), reg == Region::Protected ? 1 : (reg == Region::Boundary ? 2 : 0));
  }
  EXPECT_GT(with_pairs, 10u);  // the obstacle was avoided while it was there

  // Series: every row of a short run; the minimum shown is the logged one (and the summary's, since the
  // log rate is the command rate); the shaded intervals are the logged S_B intervals.
  const json& s = d["series"];
  ASSERT_EQ(s["t"].size(), ts.rows());
  double min_shown = INFINITY, min_logged = INFINITY;
  for (const auto& v : s["min_distance"])
    if (!v.is_null()) min_shown = std::min(min_shown, v.get<double>());
  for (double v : ts_d) min_logged = std::min(min_logged, v);
  EXPECT_NEAR(min_shown, min_logged, 1e-6 * min_logged);
  EXPECT_NEAR(min_shown, summary["min_distance_m"].get<double>(), 1e-6);
  ASSERT_FALSE(d["boundary_layer_intervals_s"].empty());
  EXPECT_NEAR(d["boundary_layer_intervals_s"][0][0].get<double>(), 1.8, 0.01);
}

TEST(Report, ALongRunStaysSmall) {
  // 60 s: the replay is downsampled to at most 60 frames/s on average and the plots to at most 20 000 points, with the minimum
  // distance kept.
  TempDir dir;
  const fs::path run_dir = dir.path() / "long";
  ASSERT_EQ(run("run -q " + kExperiment1 + " --set duration=60 --set environment.0.disappear_at=50 -o " + run_dir.string()).status, 0);
  const CliRun r = run("report " + run_dir.string() + " -o " + (dir.path() / "long.html").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto size = fs::file_size(dir.path() / "long.html");
  std::printf("[ report   ] 60 s run: %.2f MB\n", static_cast<double>(size) / 1e6);
  EXPECT_LT(size, 20u * 1000 * 1000);
  const json d = reportData(dir.path() / "long.html");
  EXPECT_LE(d["frames"]["t"].size(), 60u * 60);
  EXPECT_LE(d["series"]["t"].size(), 20000u);
  const TimeSeries ts = readRunFolder(run_dir.string()).series;
  ASSERT_EQ(ts.rows(), 12001u);  // the CSV stays complete
  double min_shown = INFINITY, min_logged = INFINITY;
  for (const auto& v : d["series"]["min_distance"])
    if (!v.is_null()) min_shown = std::min(min_shown, v.get<double>());
  for (double v : ts["min_distance"]) min_logged = std::min(min_logged, v);
  EXPECT_NEAR(min_shown, min_logged, 1e-6 * min_logged);
}

TEST(Report, AVeryLongRunKeepsAtMost9000Frames) {
  // 400 s (at a 2 kHz control rate, to keep the test short): 30 frames/s would be 12 000 frames; the
  // replay thins out to at most 9000, evenly, and the file stays small.
  TempDir dir;
  const fs::path run_dir = dir.path() / "soak";
  ASSERT_EQ(run("run -q " + kExperiment1 + " --set duration=400 --set rates.control=2000 --set environment.0.disappear_at=350 -o " +
                run_dir.string()).status, 0);
  const CliRun r = run("report " + run_dir.string() + " -o " + (dir.path() / "soak.html").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto size = fs::file_size(dir.path() / "soak.html");
  std::printf("[ report   ] 400 s run: %.2f MB\n", static_cast<double>(size) / 1e6);
  EXPECT_LT(size, 40u * 1000 * 1000);
  const json d = reportData(dir.path() / "soak.html");
  const json& t = d["frames"]["t"];
  EXPECT_LE(t.size(), 9000u);
  EXPECT_GE(t.size(), 4000u);
  double gap = 0;
  for (size_t k = 1; k < t.size(); ++k) gap = std::max(gap, t[k].get<double>() - t[k - 1].get<double>());
  EXPECT_LE(gap, 400.0 / 4000 + 1e-9);  // evenly thinned: no hole in the replay
  EXPECT_LE(d["series"]["t"].size(), 20000u);
}

TEST(Report, RefusesAFolderThatIsNotARun) {
  TempDir dir;
  const CliRun r = run("report " + dir.path().string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("run.json"), std::string::npos) << r.out;
}

TEST(Report, NamesTheFileLineAndValueOfADamagedRun) {
  TempDir dir;
  const fs::path run_dir = dir.path() / "e1";
  ASSERT_EQ(run("run -q " + kExperiment1 + " --set duration=0.5 -o " + run_dir.string()).status, 0);
  const auto rewrite = [](const fs::path& p, const std::function<std::string(std::string)>& edit) {
    const std::string text = edit(slurp(p));
    std::ofstream(p, std::ios::binary) << text;
  };
  const std::string good_summary = slurp(run_dir / "summary.json"), good_ts = slurp(run_dir / "timeseries.csv"),
                    good_run = slurp(run_dir / "run.json");
  struct Case {
    const char* what;
    std::function<void()> damage;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"truncated summary.json",
       [&] { rewrite(run_dir / "summary.json", [](std::string t) { return t.substr(0, t.size() / 2); }); },
       {"summary.json:", "not valid JSON"}},
      {"truncated timeseries.csv row",
       [&] { rewrite(run_dir / "timeseries.csv", [](std::string t) { return t.substr(0, t.size() / 2); }); },
       {"timeseries.csv:", "truncated"}},
      {"a word for a number",
       [&] {
         rewrite(run_dir / "timeseries.csv", [](std::string t) {
           const size_t row3 = t.find('\n', t.find('\n', t.find('\n') + 1) + 1) + 1;
           return t.substr(0, row3) + "abc" + t.substr(t.find(',', row3));
         });
       },
       {"timeseries.csv:4", "t", "not a number", "abc"}},
      {"a renamed column",
       [&] {
         rewrite(run_dir / "timeseries.csv", [](std::string t) { return t.replace(t.find(",min_distance,"), 14, ",min_dist,"); });
       },
       {"timeseries.csv:1", "column 7", "min_dist", "unknown column"}},
      {"a key left out of run.json",
       [&] {
         rewrite(run_dir / "run.json", [](std::string t) {
           const size_t a = t.find("  \"robot_source\"");
           return t.erase(a, t.find('\n', a) + 1 - a);
         });
       },
       {"run.json:1", "robot_source", "missing key"}},
  };
  for (const Case& c : cases) {
    std::ofstream(run_dir / "summary.json", std::ios::binary) << good_summary;
    std::ofstream(run_dir / "timeseries.csv", std::ios::binary) << good_ts;
    std::ofstream(run_dir / "run.json", std::ios::binary) << good_run;
    c.damage();
    const CliRun r = run("report " + run_dir.string());
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.out;
    for (const std::string& s : c.says) EXPECT_NE(r.out.find(s), std::string::npos) << c.what << ": expected '" << s << "' in: " << r.out;
  }
}

}  // namespace
}  // namespace riskspace
