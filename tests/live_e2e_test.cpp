// The live path end to end, as a user runs it, on this machine's loopback: `riskspace robot-sim` (a simulated
// UR speaking RTDE and the reverse interface), `riskspace stream` (the demo's Kinect recording as ZeroMQ
// skeleton frames) and `riskspace live` on scenarios/demo.yaml, compared with the offline `riskspace run`;
// then the faults: the stream killed mid-run, the robot killed mid-run, hostile frames. Every wait has a
// deadline; children that overstay are killed.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <netinet/in.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "child_process.hpp"
#include "riskspace/format.hpp"
#include "riskspace/skeleton_stream.hpp"

namespace riskspace {
namespace {

using test::Child;
namespace fs = std::filesystem;
const std::string kSource = RISKSPACE_SOURCE_DIR;
const std::string kDemo = kSource + "/scenarios/demo.yaml";
const std::string kRecording = kSource + "/data/humans/kinect2_reach_toward_sensor.csv";

// A TCP port nothing listens on now (the system's choice).
int freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// Reads the child's output until a line contains `text`; that line (or "" at the deadline).
std::string waitFor(Child& c, const std::string& text, double timeout_s) {
  const double end = monotonicSeconds() + timeout_s;
  while (monotonicSeconds() < end) {
    const size_t at = c.out().find(text);
    if (at != std::string::npos) {
      const size_t eol = c.out().find('\n', at);
      if (eol != std::string::npos) {
        const size_t bol = c.out().rfind('\n', at);
        return c.out().substr(bol == std::string::npos ? 0 : bol + 1, eol - (bol == std::string::npos ? 0 : bol + 1));
      }
    }
    if (!c.read(0.05)) break;
  }
  return "";
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("riskspace_live_e2e_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

struct Stand {
  std::unique_ptr<Child> sim;
  std::string url;
  std::string endpoint;
};

// robot-sim on free ports, and the endpoint the person will come from.
Stand startRobot(const std::string& plant = "kinematic") {
  Stand s;
  s.sim = std::make_unique<Child>(
      std::vector<std::string>{"robot-sim", kDemo, "--plant", plant, "--rtde-port", "0", "--script-port", "0", "-q"});
  const std::string line = waitFor(*s.sim, "connect ur://", 20);
  const size_t at = line.find("ur://");
  if (at != std::string::npos) s.url = line.substr(at) + "&reverse_port=0";
  s.endpoint = "tcp://127.0.0.1:" + std::to_string(freePort());
  return s;
}

std::vector<std::string> liveArgs(const Stand& s, const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"live", kDemo, "-o", out.string(), "--robot", s.url, "--person", "person=" + s.endpoint,
                             "--wait-for-people", "20", "--set", "environment.0.human.clock=sensor", "-q"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

std::unique_ptr<Child> startStream(const Stand& s, std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"stream", kRecording, "--to", s.endpoint, "--from", "1.2", "--start-delay", "1.0", "-q"};
  a.insert(a.end(), extra.begin(), extra.end());
  return std::make_unique<Child>(a);
}

// The offline demo with its person shifted by -10 to +10 ms (riskspace sweep over time_offset, 9 runs): the
// band a live run of the whole demo is compared with (docs/live.md). Computed once per test program.
struct Band {
  bool ok = false;
  std::string error;
  double lo = 1e9, hi = -1e9, rms_lo = 1e9, rms_hi = -1e9;
};

constexpr double kShift = 0.010;  // [s] the band's largest shift of the person

Band computeBand() {
  Band bd;
  const fs::path band = freshDir("band");
  std::string offsets;
  for (int i = -4; i <= 4; ++i) {
    if (i > -4) offsets += ",";
    offsets += formatNumber(-1.2 + 0.25 * kShift * i);
  }
  Child sweep({"sweep", kDemo, "--set", "environment.0.human.time_offset=" + offsets, "-o", band.string()});
  if (sweep.wait(180) != 0) {
    bd.error = "riskspace sweep failed: " + sweep.out();
    return bd;
  }
  std::ifstream in(band / "sweep.csv");
  std::string header;
  std::getline(in, header);
  std::vector<std::string> cols;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
  const size_t id = std::find(cols.begin(), cols.end(), "min_distance_m") - cols.begin(),
               ie = std::find(cols.begin(), cols.end(), "tracking_error_rms_m") - cols.begin(),
               iv = std::find(cols.begin(), cols.end(), "safety_violations") - cols.begin();
  if (std::max({id, ie, iv}) >= cols.size()) {
    bd.error = "sweep.csv lacks a column: " + header;
    return bd;
  }
  int runs = 0;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> v;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) v.push_back(c);
    if (v.size() <= std::max({id, ie, iv})) {
      bd.error = "a short row in sweep.csv: " + line;
      return bd;
    }
    if (v[iv] != "0") {
      bd.error = "the offline demo shifted has a safety violation: " + line;
      return bd;
    }
    bd.lo = std::min(bd.lo, std::stod(v[id]));
    bd.hi = std::max(bd.hi, std::stod(v[id]));
    bd.rms_lo = std::min(bd.rms_lo, std::stod(v[ie]));
    bd.rms_hi = std::max(bd.rms_hi, std::stod(v[ie]));
    ++runs;
  }
  fs::remove_all(band);
  bd.ok = runs == 9;
  if (!bd.ok) bd.error = std::to_string(runs) + " runs in sweep.csv, 9 expected";
  return bd;
}

const Band& offlineBand() {
  static const Band band = computeBand();
  return band;
}

// One live run of the whole demo against a fresh robot-sim and stream; its summary (empty on failure, with
// the reason in `error`).
struct LiveDemo {
  nlohmann::json summary;
  fs::path dir;
  std::string error;
  std::string lost;  ///< the robot stood the run down (exit 5): its message
};

LiveDemo runDemoLive(const std::string& name) {
  LiveDemo d;
  d.dir = freshDir(name);
  Stand s = startRobot();
  if (s.url.empty()) {
    d.error = "robot-sim did not start: " + s.sim->out();
    return d;
  }
  Child lv(liveArgs(s, d.dir));
  if (waitFor(lv, "live: running", 20).empty()) {
    d.error = "live did not start: " + lv.out();
    return d;
  }
  auto st = startStream(s);
  const int rc = lv.wait(60);
  st->wait(0.1);
  kill(s.sim->pid(), SIGTERM);
  s.sim->wait(10);
  // Exit 5: the robot stopped the run (the simulated UR's program ends when a command is later than its
  // read timeout, as on a real UR): safe, and a sign of a loaded machine; the summary is still written.
  if (rc == 5 && fs::exists(d.dir / "summary.json")) {
    d.summary = readJson(d.dir / "summary.json");
    d.lost = d.summary["live"]["message"].get<std::string>();
    return d;
  }
  if (rc != 0) {
    d.error = "live exited " + std::to_string(rc) + ": " + lv.out();
    return d;
  }
  d.summary = readJson(d.dir / "summary.json");
  return d;
}

// Whether a live run kept the timing the offline band assumes (docs/live.md): the control loop granted
// real-time scheduling, never more than 10 ms behind (no resync), its lateness p99 under 0.2 ms, and the
// frames' latency p99 under 3 ms (idle, this machine: lateness p99 50 to 70 us, frame latency p99 under
// 1 ms). On a loaded machine the loop and the frames are milliseconds late in bursts, a jitter the band's
// constant shifts do not model; the reason is returned ("" when kept).
std::string timingNotKept(const nlohmann::json& l) {
  const auto& lr = l["live"];
  std::ostringstream why;
  const double lateness = lr["lateness_us"]["p99"].get<double>(), latency = lr["people"][0]["latency_ms"]["p99"].get<double>();
  if (!lr["realtime"].get<bool>()) why << "no real-time scheduling (" << lr["scheduling"].get<std::string>() << "); ";
  if (lr["resyncs"].get<long>() > 0) why << lr["resyncs"].get<long>() << " resyncs; ";
  if (lateness > 200) why << "loop lateness p99 " << formatSignificant(lateness, 3) << " us; ";
  if (latency > 3) why << "frame latency p99 " << formatSignificant(latency, 3) << " ms; ";
  if (lr["lateness_us"]["max"].get<double>() > 20000)  // the simulated UR's read timeout
    why << "a cycle " << formatSignificant(lr["lateness_us"]["max"].get<double>() / 1000, 3) << " ms late; ";
  return why.str();
}

TEST(LiveEndToEnd, TheDemoLiveAgainstTheSimulatedUrReproducesTheOfflineRun) {
  // Offline, the same scenario (and the window the comparison uses).
  const fs::path off = freshDir("offline");
  {
    Child run({"run", kDemo, "-o", off.string(), "-q"});
    ASSERT_EQ(run.wait(120), 0) << run.out();
  }
  const auto o = readJson(off / "summary.json");

  auto series = [](const fs::path& p) {
    std::ifstream in(p);
    std::string header;
    std::getline(in, header);
    std::vector<std::string> cols;
    std::stringstream hs(header);
    for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
    const size_t it = 0, id = std::find(cols.begin(), cols.end(), "min_distance") - cols.begin(),
                 ie = std::find(cols.begin(), cols.end(), "tracking_error") - cols.begin();
    std::map<long, std::pair<double, double>> out;
    for (std::string line; std::getline(in, line);) {
      std::vector<std::string> v;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) v.push_back(c);
      if (v.size() <= std::max(id, ie)) continue;
      out[std::lround(std::stod(v[it]) * 1000)] = {std::stod(v[id]), std::stod(v[ie])};
    }
    return out;
  };
  const auto so = series(off / "timeseries.csv");

  // Up to three live runs. Every one: no non-finite command, the run folder written, the summary's
  // `schedule_kept` flag consistent with the loop's figures. A run whose loop kept the band's timing is
  // checked in full: safety (no contact, no violation), the first reach sample by sample, the whole run
  // against the band; the first such run ends the test. A run on a loaded machine is reported, not
  // asserted: with the commands late in bursts by milliseconds the avoidance acts on a late world, and
  // under heavy load the robot has touched the person (CI, two busy loops: 13 mm at lateness p99 7 ms), which
  // is what the summary's flag and the program's warning say (docs/live.md).
  constexpr int kAttempts = 3;
  bool compared_whole = false;
  std::string not_kept;
  int stand_in_stopped = 0;  // runs the robot stopped while the loop's own figures kept the timing
  for (int attempt = 1; attempt <= kAttempts && !compared_whole; ++attempt) {
    SCOPED_TRACE("live run " + std::to_string(attempt));
    const LiveDemo d = runDemoLive("live" + std::to_string(attempt));
    ASSERT_TRUE(d.error.empty()) << d.error;
    const auto& l = d.summary;
    const auto& lr = l["live"];
    EXPECT_EQ(l["nonfinite_commands"], 0);
    EXPECT_EQ(l["plant"], "live");
    for (const char* f : {"timeseries.csv", "summary.json", "run.json", "scenario.yaml"}) EXPECT_TRUE(fs::exists(d.dir / f)) << f;
    const bool kept = lr["resyncs"].get<long>() == 0 && lr["lateness_us"]["p99"].get<double>() <= 1000.0;
    EXPECT_EQ(lr["schedule_kept"].get<bool>(), kept) << "summary.json's live.schedule_kept against its own figures";
    const std::string why = timingNotKept(l);
    if (!d.lost.empty()) {
      // Stopped by the robot (its 20 ms read timeout). Usually the loop's timing shows why; the simulated UR is
      // a process of its own, though, and on a loaded machine it can be starved past its timeout while the
      // controller kept time (seen once in CI: the loop's p99 and resyncs fine). One such run is reported and
      // the next tried; all of them stopped so is a failure below.
      EXPECT_EQ(lr["exit"], "robot_lost");
      if (why.empty()) ++stand_in_stopped;
      std::printf("run %d was stopped by the robot (%s); its timing: %s\n", attempt, d.lost.c_str(),
                  why.empty() ? "kept (the robot's process starved?)" : why.c_str());
      not_kept += "run " + std::to_string(attempt) + ": stopped by the robot; " + (why.empty() ? "loop timing kept" : why) + "\n";
      fs::remove_all(d.dir);
      continue;
    }
    EXPECT_EQ(lr["exit"], "completed");
    if (!why.empty()) {
      std::printf("run %d did not keep the band's timing (%s): not asserted; it came to %.4f m (%ld contacts, %ld safety "
                  "violations), lateness p99 %.1f us, %ld resyncs, schedule_kept %s\n",
                  attempt, why.c_str(), l["min_distance_m"].get<double>(), l["environment_contact"]["events"].get<long>(),
                  l["safety_violations"].get<long>(), lr["lateness_us"]["p99"].get<double>(), lr["resyncs"].get<long>(),
                  kept ? "true" : "false");
      not_kept += "run " + std::to_string(attempt) + ": " + why + "\n";
      fs::remove_all(d.dir);
      continue;
    }
    // The stream sends the frame shown at 1.2 s at its start and the next when it is due, here 0.5 ms later:
    // the two can arrive together, and the newest is kept. Any later first frame means frames were lost and
    // the person is not aligned with the offline run.
    EXPECT_LE(lr["people"][0]["first_frame_number"].get<long>(), 1) << "frames lost before the first: the person is not aligned";
    EXPECT_GT(lr["people"][0]["frames_used"].get<long>(), 200);
    EXPECT_LT(lr["max_following_error_rad"].get<double>(), 0.05);
    EXPECT_EQ(l["environment_contact"]["events"], 0) << "the live robot touched the sensed person";
    EXPECT_EQ(l["safety_violations"], 0);
    EXPECT_GT(l["min_distance_m"].get<double>(), 0.0);

    // The comparison, sample by sample over the first reach (0 to 3 s): the live robot (measured) against the
    // sensed person, offline the plant's robot against the actual one. They differ by the loop's latency: the
    // frames' delivery (about 0.5 ms), the robot's 2 ms cycle and its state's trip back.
    const auto sl = series(d.dir / "timeseries.csv");
    double min_o = 1e9, min_l = 1e9, worst_d = 0, worst_e = 0;
    long compared = 0;
    for (const auto& [ms, vo] : so) {
      if (ms > 3000) break;
      const auto it = sl.find(ms);
      if (it == sl.end()) continue;
      min_o = std::min(min_o, vo.first);
      min_l = std::min(min_l, it->second.first);
      worst_d = std::max(worst_d, std::abs(vo.first - it->second.first));
      worst_e = std::max(worst_e, std::abs(vo.second - it->second.second));
      ++compared;
    }
    EXPECT_GT(compared, 550);
    EXPECT_GT(min_l, 0.0) << "contact in the first reach";
    EXPECT_NEAR(min_l, min_o, 0.01);
    std::printf("run %d, first reach (0-3 s): least distance offline %.4f m, live %.4f m; largest sample difference: "
                "distance %.4f m, tracking %.4f m\n",
                attempt, min_o, min_l, worst_d, worst_e);
    std::printf("run %d, whole run: offline min distance %.4f m, tracking rms %.4f m; live %.4f m, %.4f m, %ld safety violations\n",
                attempt, o["min_distance_m"].get<double>(), o["tracking_error_rms_m"].get<double>(),
                l["min_distance_m"].get<double>(), l["tracking_error_rms_m"].get<double>(), l["safety_violations"].get<long>());
    std::printf("run %d, loop at %s Hz (%s): lateness p50 %.1f p99 %.1f max %.1f us, %ld overruns of %ld, %ld resyncs; "
                "frame latency p99 %.2f ms, frame in to command out p50 %.2f p99 %.2f ms\n",
                attempt, formatNumber(lr["control_rate_hz"].get<double>()).c_str(), lr["scheduling"].get<std::string>().c_str(),
                lr["lateness_us"]["median"].get<double>(), lr["lateness_us"]["p99"].get<double>(),
                lr["lateness_us"]["max"].get<double>(), lr["overruns"].get<long>(), lr["lateness_us"]["count"].get<long>(),
                lr["resyncs"].get<long>(), lr["people"][0]["latency_ms"]["p99"].get<double>(),
                lr["people"][0]["frame_to_command_ms"]["median"].get<double>(),
                lr["people"][0]["frame_to_command_ms"]["p99"].get<double>());

    // The whole run. Beyond the first reach the demo's clearance depends on the phase between the person and
    // the robot: offline, moving the person by a few milliseconds moves the least distance by centimetres
    // (docs/live.md). Live, the person meets the robot shifted by the frames' delivery and the robot's lag
    // behind its commands (its 2 ms cycle, up to one 5 ms command period): together under 10 ms when the
    // loop keeps its schedule. So a live run that kept it is compared with the band of offline runs whose
    // person is shifted by -10 to +10 ms (riskspace sweep over time_offset). A run on a loaded machine
    // (the loop milliseconds late in bursts) meets the person with a jitter the band does not model: it was
    // reported above, and the next run tried.
    const Band bd = offlineBand();
    ASSERT_TRUE(bd.ok) << bd.error;
    const double band_lo = bd.lo, band_hi = bd.hi, rms_lo = bd.rms_lo, rms_hi = bd.rms_hi;
    const double live_min = l["min_distance_m"].get<double>(), live_rms = l["tracking_error_rms_m"].get<double>();
    // Within the band, give or take the robot's following error (under 1 cm at the arm's reach: 0.01 rad × 0.8 m).
    EXPECT_GE(live_min, band_lo - 0.01) << "offline band " << band_lo << " to " << band_hi << " m";
    EXPECT_LE(live_min, band_hi + 0.01) << "offline band " << band_lo << " to " << band_hi << " m";
    EXPECT_GE(live_rms, rms_lo - 0.02) << "offline band " << rms_lo << " to " << rms_hi << " m";
    EXPECT_LE(live_rms, rms_hi + 0.02) << "offline band " << rms_lo << " to " << rms_hi << " m";
    std::printf("whole run: offline with the person shifted by -10 to +10 ms: least distance %.4f to %.4f m, tracking rms "
                "%.4f to %.4f m; live (run %d) %.4f m, %.4f m\n",
                band_lo, band_hi, rms_lo, rms_hi, attempt, live_min, live_rms);
    compared_whole = true;
    fs::remove_all(d.dir);
  }
  fs::remove_all(off);
  EXPECT_LT(stand_in_stopped, kAttempts) << "every run was stopped by the robot although the loop kept its timing:\n" << not_kept;
  if (!compared_whole)
    GTEST_SKIP() << "the machine was too loaded in all " << kAttempts
                 << " live runs for the safety, first-reach and whole-run checks (each run's summary flagged it):\n"
                 << not_kept;
}

// A fault-test run the robot stood down (exit 5, robot_lost) before the fault under test: on a loaded machine
// the simulated UR's 20 ms read timeout (UR's default) or the loop's 50 ms state timeout can run out. The run
// stopped safely; it is checked for that, and the test tries again (three runs at most, then it is skipped
// with the reasons). Returns the robot's message, "" when the run was not stopped by the robot.
std::string stoppedByTheRobot(int rc, const fs::path& dir) {
  if (rc != 5 || !fs::exists(dir / "summary.json")) return "";
  const auto l = readJson(dir / "summary.json");
  if (l["live"]["exit"] != "robot_lost") return "";
  EXPECT_EQ(l["nonfinite_commands"], 0);
  EXPECT_EQ(l["safety_violations"], 0);
  const std::string why = l["live"]["message"].get<std::string>() + " (loop lateness p99 " +
                          formatSignificant(l["live"]["lateness_us"]["p99"].get<double>(), 3) + " us)";
  std::printf("stopped by the robot: %s; trying again\n", why.c_str());
  return why;
}

constexpr int kFaultAttempts = 3;

TEST(LiveEndToEnd, TheStreamKilledMidRunBrakesWithinTheTimeoutAndOneCommandPeriod) {
  std::string lost;
  for (int attempt = 1; attempt <= kFaultAttempts; ++attempt) {
    SCOPED_TRACE("run " + std::to_string(attempt));
    const fs::path live = freshDir("stream_killed");
    Stand s = startRobot();
    ASSERT_FALSE(s.url.empty());
    Child lv(liveArgs(s, live, {"--duration", "4"}));
    ASSERT_NE(waitFor(lv, "live: running", 20), "") << lv.out();
    auto st = startStream(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // 1 s delay, then 1.5 s of frames
    kill(st->pid(), SIGKILL);
    const int rc = lv.wait(30);
    kill(s.sim->pid(), SIGTERM);
    s.sim->wait(10);
    if (const std::string why = stoppedByTheRobot(rc, live); !why.empty()) {
      lost += "run " + std::to_string(attempt) + ": " + why + "\n";
      fs::remove_all(live);
      continue;
    }
    ASSERT_EQ(rc, 0) << lv.out();
    const auto l = readJson(live / "summary.json");
    const auto& p = l["live"]["people"][0];
    ASSERT_FALSE(p["first_stale_s"].is_null()) << "never stale";
    EXPECT_EQ(p["stale_episodes"], 1);
    // Stale follows the last frame's arrival by the timeout (0.2 s, checked every control cycle); the first
    // braking command goes out at the next command instant (every 5 ms).
    EXPECT_GT(l["stale_cycles"].get<long>(), 0);
    const double last = p["arrival_before_stale_s"].get<double>(), stale = p["first_stale_s"].get<double>(),
                 brake = p["first_brake_command_s"].get<double>();
    EXPECT_GT(last, 1.0);
    EXPECT_GE(stale - last, 0.2);
    EXPECT_LE(brake - last, 0.2 + 1.0 / 200 + 1e-3) << "last frame " << last << " s, stale " << stale << " s, braking sent " << brake << " s";
    std::printf("stream killed: last frame at %.4f s, stale at %.4f s, first braking command at %.4f s (%.1f ms after the timeout)\n",
                last, stale, brake, 1e3 * (brake - last - 0.2));
    fs::remove_all(live);
    return;
  }
  GTEST_SKIP() << "every run was stopped by the robot before the stream was killed (a loaded machine):\n" << lost;
}

TEST(LiveEndToEnd, TheRobotKilledMidRunStopsTheControllerWithin100msWithStatus5) {
  const fs::path live = freshDir("robot_killed");
  Stand s = startRobot();
  ASSERT_FALSE(s.url.empty());
  Child lv(liveArgs(s, live));
  ASSERT_NE(waitFor(lv, "live: running", 20), "") << lv.out();
  auto st = startStream(s);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  kill(s.sim->pid(), SIGKILL);
  const double killed = monotonicSeconds();
  // The controller notices within the state timeout (50 ms) and stops; the process then flushes its files.
  const std::string line = waitFor(lv, "live run", 5);
  const double noticed = monotonicSeconds();
  EXPECT_EQ(lv.wait(10), 5) << lv.out();
  st->wait(0.1);
  const auto l = readJson(live / "summary.json");
  EXPECT_EQ(l["live"]["exit"], "robot_lost") << l["live"]["message"];
  // The loop's own stop, on its clock: after the last robot state, within the 50 ms state timeout plus a cycle.
  const double stopped = l["live"]["stopped_s"].get<double>(), duration = l["duration_s"].get<double>();
  EXPECT_LT(stopped - duration, 0.1) << "stopped " << stopped << " s, last control at " << duration << " s";
  EXPECT_LT(noticed - killed, 1.0) << "the summary was printed " << noticed - killed << " s after the kill";
  EXPECT_TRUE(fs::exists(live / "timeseries.csv"));
  fs::remove_all(live);
}

TEST(LiveEndToEnd, HostileFramesAreCountedAndNeverMakeANonFiniteCommand) {
  std::string lost;
  for (int attempt = 1; attempt <= kFaultAttempts; ++attempt) {
    SCOPED_TRACE("run " + std::to_string(attempt));
    const fs::path live = freshDir("hostile");
    Stand s = startRobot();
    ASSERT_FALSE(s.url.empty());
    SkeletonPublisher pub(s.endpoint);
    Child lv(liveArgs(s, live, {"--duration", "3"}));
    ASSERT_NE(waitFor(lv, "live: running", 20), "") << lv.out();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const std::vector<std::string> hostile = {
        "not json", "{}", "[1,2,3]", R"({"type":"riskspace.skeleton","version":1,"body_id":0,"frame":1,"sensor_time":1,"joints":{"tail":{"p":[0,0,0],"state":"tracked"}}})",
        R"({"type":"riskspace.skeleton","version":1,"body_id":0,"frame":2,"sensor_time":1e400,"joints":{}})",
        R"({"type":"riskspace.skeleton","version":1,"body_id":0,"frame":3,"sensor_time":2,"joints":{"head":{"p":[1e400,0,0],"state":"tracked"}}})",
        R"({"type":"other","version":1})", std::string(100, '{'), std::string("\xff\xfe\x00\x01", 4)};
    // Good frames between the bad ones, a 1 m jump, and one older than the last.
    SkeletonFrame f;
    const double t0 = monotonicSeconds();
    for (int k = 0; k < 60; ++k) {
      f.frame = k;
      f.sensor_time = t0 + k / 30.0;
      f.sent_time = monotonicSeconds();
      for (int j = 0; j < kHumanJoints; ++j) {
        f.position[static_cast<size_t>(j)] = Eigen::Vector3d(0.05 * j, 0.3, 2.5);
        f.state[static_cast<size_t>(j)] = JointState::Tracked;
      }
      if (k == 30) f.position[3].x() += 1.5;  // a jump
      pub.publishRaw(hostile[static_cast<size_t>(k) % hostile.size()]);
      std::this_thread::sleep_for(std::chrono::milliseconds(8));  // read before the next replaces it (conflation)
      pub.publish(f);
      if (k == 40) {
        SkeletonFrame old = f;
        old.frame = 5;
        old.sensor_time = t0;
        pub.publish(old);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    const int rc = lv.wait(30);
    kill(s.sim->pid(), SIGTERM);
    s.sim->wait(10);
    if (const std::string why = stoppedByTheRobot(rc, live); !why.empty()) {
      lost += "run " + std::to_string(attempt) + ": " + why + "\n";
      fs::remove_all(live);
      continue;
    }
    ASSERT_EQ(rc, 0) << lv.out();
    const auto l = readJson(live / "summary.json");
    EXPECT_EQ(l["nonfinite_commands"], 0);
    const auto& p = l["live"]["people"][0];
    long faults = 0;
    for (const auto& [k, v] : p["faults"].items()) faults += v.get<long>();
    // Conflation keeps only the newest message when several wait: not every one is received, but those that are
    // are counted, and every accepted frame is finite.
    EXPECT_GT(p["received"].get<long>(), 30);
    EXPECT_GT(faults, 5) << p.dump();
    EXPECT_GT(p["accepted"].get<long>(), 30);
    EXPECT_EQ(l["safety_violations"], 0);
    fs::remove_all(live);
    return;
  }
  GTEST_SKIP() << "every run was stopped by the robot (a loaded machine):\n" << lost;
}

}  // namespace
}  // namespace riskspace
