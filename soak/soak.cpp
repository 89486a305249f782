// riskspace_soak: the soak test (docs/soak.md). Runs segments of simulated time, each a scenario of the
// library (the robot's default task: scenarios/demo.yaml for the UR5e, scenarios/openpose_table_panda.yaml
// for the Panda) with 1 to 3 people drawn at random from the recordings in data/humans, placed at random
// around the robot, played at a random speed, offset, latency and prediction, entering late or leaving early,
// and with sensor faults injected into their frames (noise, dropouts, 1 m jumps, frozen stretches, NaN
// joints). Each segment is one simulate() call at the control rate; the program checks that no command is
// non-finite, that nothing throws, and that the resident memory stays flat, and reports the distances,
// contacts and statuses. A table on stdout; with --out DIR, DIR/soak.json.
//
// Exit status: 0 all checks passed, 1 a check failed (a non-finite command or state, a cycle braked on a
// status other than ok, an exception, memory growth beyond the bound), 2 bad arguments.
#include <CLI/CLI.hpp>
#include <malloc.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/human.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"

#ifndef RISKSPACE_SOURCE_DIR
#define RISKSPACE_SOURCE_DIR "."
#endif

namespace {

using namespace riskspace;
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- resident memory --------------------------------------------------------------------------------

/// VmRSS of this process [KiB] (0 where /proc is not there).
long residentKiB() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return 0;
}

double mib(long kib) { return static_cast<double>(kib) / 1024.0; }

// ---- the recordings ---------------------------------------------------------------------------------

/// A recording of data/humans and how the shipped scenarios place its sensor (axes, height).
struct Source {
  std::string label, file, format, axes;
  double frame_rate = 0;  // formats without timestamps
  double z = 0;           // sensor height [m] in the shipped scenarios
  Matrix3d axes_matrix = Matrix3d::Identity();  // columns: the world directions of the sensor's x, y, z
  Vector3d centre = Vector3d::Zero();  // mean of the tracked joints over all frames, axes applied
  double duration = 0;    // [s] recording time
};

Vector3d axis(const std::string& a) {
  const double s = a[0] == '-' ? -1.0 : 1.0;
  return s * (a[1] == 'x' ? Vector3d::UnitX() : a[1] == 'y' ? Vector3d::UnitY() : Vector3d::UnitZ());
}

std::vector<Source> loadSources(const fs::path& data) {
  std::vector<Source> out(3);
  out[0].label = "cmu_walk", out[0].file = "cmu_02_01_walk.bvh", out[0].format = "bvh", out[0].axes = "[-x, +z, +y]", out[0].z = 0.0;
  out[1].label = "kinect_reach", out[1].file = "kinect2_reach_toward_sensor.csv", out[1].format = "kinect2_csv",
  out[1].axes = "[+y, +z, +x]", out[1].z = 0.62;
  out[2].label = "openpose_table", out[2].file = "openpose_table_assembly.txt", out[2].format = "openpose3d",
  out[2].axes = "[-y, -z, +x]", out[2].z = 0.25, out[2].frame_rate = 30;
  for (Source& s : out) {
    const std::string a = s.axes.substr(1, s.axes.size() - 2);  // "-x, +z, +y"
    s.axes_matrix.col(0) = axis(a.substr(0, 2));
    s.axes_matrix.col(1) = axis(a.substr(4, 2));
    s.axes_matrix.col(2) = axis(a.substr(8, 2));
    RecordingOptions opt;
    opt.frame_rate_hz = s.frame_rate;
    const HumanRecording rec = readRecording((data / s.file).string(), opt);
    Vector3d sum = Vector3d::Zero();
    long n = 0;
    for (const HumanFrame& f : rec.frames)
      for (int j = 0; j < kHumanJoints; ++j)
        if (rec.has[static_cast<size_t>(j)] && f.state[static_cast<size_t>(j)] != JointState::Missing) {
          sum += f.position[static_cast<size_t>(j)];
          ++n;
        }
    s.centre = s.axes_matrix * (n ? Vector3d(sum / static_cast<double>(n)) : Vector3d::Zero());
    s.duration = rec.duration();
  }
  return out;
}

// ---- one segment's draw -----------------------------------------------------------------------------

struct Options {
  double duration = 3600, segment = 60, rate = 20000, log_rate = 50;
  unsigned long long seed = 1;
  std::string robot = "ur5e", plant = "kinematic", out, data_dir;
  int max_people = 3;
  double band_near = 0.5, band_far = 1.3;  // [m] the people's centres from the robot's base (horizontal)
  bool faults = true;
  double rss_bound_mib = 4.0;
  int only = -1;                  // >= 0: run this segment alone (its draw is the same as in the whole run)
  std::vector<std::string> sets;  // KEY=VALUE scenario overrides for every segment
};

struct Person {
  std::string name, label;
  double distance = 0, bearing = 0, yaw = 0;  // placement: centre at `distance` [m] in direction `bearing`, sensor yawed
  double time_scale = 1, time_offset = 0, latency = 0;
  std::string end, prediction, inferred;
  // Sensor faults injected into its frames.
  double noise = 0;  // [m] σ of the Gaussian noise on every tracked joint
  int gaps = 0, jumps = 0, freezes = 0, nan_joints = 0;
  bool unmodified = false;  // the faults and the early leave would have changed the body model: not applied
  double leave_at = 1;  // < 1: the recording ends (vanish) at this fraction of its frames
  double start_s = 0, end_s = 0;  // when its track starts and its first pass ends (scenario time)
};

struct Draw {
  std::vector<Person> people;
  std::string environment;  // the scenario's `environment:` as YAML
};

double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
int uniformInt(std::mt19937_64& rng, int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); }
template <class T, size_t N>
T pick(std::mt19937_64& rng, const std::array<T, N>& items) {
  return items[static_cast<size_t>(uniformInt(rng, 0, static_cast<int>(N) - 1))];
}

Draw drawSegment(std::mt19937_64& rng, const std::vector<Source>& sources, const Options& o) {
  Draw d;
  const int count = uniformInt(rng, 1, o.max_people);
  std::ostringstream env;
  env << "[";
  for (int i = 0; i < count; ++i) {
    const Source& s = sources[static_cast<size_t>(uniformInt(rng, 0, static_cast<int>(sources.size()) - 1))];
    Person p;
    p.name = "p" + std::to_string(i);
    p.label = s.label;
    p.distance = uniform(rng, o.band_near, o.band_far);
    p.bearing = uniform(rng, -M_PI, M_PI);
    p.yaw = uniform(rng, -M_PI, M_PI);
    p.time_scale = uniform(rng, 0.5, 1.5);
    // Start anywhere from well into the recording to half a segment late (the person enters late).
    p.time_offset = uniform(rng, -0.8 * s.duration / p.time_scale, 0.5 * o.segment);
    p.latency = uniform(rng, 0.0, 0.1);
    p.end = pick(rng, std::array<const char*, 4>{"loop", "loop", "vanish", "hold"});
    if (p.end == "vanish" && uniform(rng, 0, 1) < 0.5) p.leave_at = uniform(rng, 0.2, 0.9);  // leaves early
    p.prediction = pick(rng, std::array<const char*, 3>{"hold", "constant_velocity", "smoothed"});
    p.inferred = pick(rng, std::array<const char*, 4>{"inflate", "hold", "drop", "use"});
    // The sensor: world = xyz + Rz(yaw) A p; the recording's centre lands at the drawn place.
    const Vector3d target(p.distance * std::cos(p.bearing), p.distance * std::sin(p.bearing), 0.0);
    const Vector3d c = Eigen::AngleAxisd(p.yaw, Vector3d::UnitZ()) * s.centre;
    const Vector3d xyz(target.x() - c.x(), target.y() - c.y(), s.z);
    // Drawn whether or not they are injected, so that --no-faults keeps the same people.
    p.noise = uniform(rng, 0.0, 0.01);
    p.gaps = uniformInt(rng, 0, 3);
    p.jumps = uniformInt(rng, 0, 2);
    p.freezes = uniformInt(rng, 0, 1);
    p.nan_joints = uniformInt(rng, 0, 2);
    if (!o.faults) {
      p.noise = 0;
      p.gaps = p.jumps = p.freezes = p.nan_joints = 0;
    }
    env << (i ? ", " : "") << "{name: " << p.name << ", human: {file: ../data/humans/" << s.file << ", format: " << s.format;
    if (s.frame_rate > 0) env << ", frame_rate: " << formatNumber(s.frame_rate);
    env << ", sensor: {xyz: [" << formatNumber(xyz.x()) << ", " << formatNumber(xyz.y()) << ", " << formatNumber(xyz.z())
        << "], rpy: [0, 0, " << formatNumber(p.yaw) << "], axes: " << s.axes << "}"
        << ", time_offset: " << formatNumber(p.time_offset) << ", time_scale: " << formatNumber(p.time_scale)
        << ", end: " << p.end << ", prediction: " << p.prediction << ", latency: " << formatNumber(p.latency)
        << ", inferred: " << p.inferred << ", timeout: 0.2}}";
    d.people.push_back(p);
  }
  env << "]";
  d.environment = env.str();
  return d;
}

/// The sensor faults of `p` injected into a recording (its sensor frame): noise on every tracked joint,
/// `gaps` dropouts of 0.1 to 1 s (frames removed: the stream goes quiet, the person goes stale after the
/// timeout), `jumps` single frames displaced by 1 m, `freezes` stretches of 0.2 to 2 s repeating one frame,
/// `nan_joints` frames with one joint's coordinates NaN (its state left as the tracker gave it, tracked
/// mostly: the readers mark a NaN missing, this comes past them). A person who leaves early (`leave_at` < 1)
/// loses the frames after that fraction of the recording.
HumanRecording modifyRecording(HumanRecording rec, const Person& p, std::mt19937_64& rng) {
  auto& fr = rec.frames;
  if (fr.size() < 10) return rec;
  if (p.leave_at < 1) fr.resize(std::max<size_t>(10, static_cast<size_t>(p.leave_at * static_cast<double>(fr.size()))));
  const size_t n = fr.size();
  std::normal_distribution<double> gauss(0.0, 1.0);
  if (p.noise > 0)
    for (HumanFrame& f : fr)
      for (int j = 0; j < kHumanJoints; ++j)
        if (f.state[static_cast<size_t>(j)] != JointState::Missing)
          f.position[static_cast<size_t>(j)] += p.noise * Vector3d(gauss(rng), gauss(rng), gauss(rng));
  auto frameAt = [&](double t) {
    return static_cast<size_t>(std::lower_bound(fr.begin(), fr.end(), t, [](const HumanFrame& f, double v) { return f.t < v; }) - fr.begin());
  };
  const double t0 = fr.front().t, t1 = fr.back().t;
  for (int i = 0; i < p.jumps; ++i) {
    const size_t k = static_cast<size_t>(uniformInt(rng, 1, static_cast<int>(n) - 2));
    const Vector3d dir = Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
    for (Vector3d& x : fr[k].position) x += dir;  // 1 m
  }
  for (int i = 0; i < p.freezes; ++i) {
    const double from = uniform(rng, t0, t1), len = uniform(rng, 0.2, 2.0);
    const size_t a = std::min(n - 1, frameAt(from)), b = std::min(n - 1, frameAt(from + len));
    for (size_t k = a + 1; k <= b; ++k) {
      fr[k].position = fr[a].position;
      fr[k].state = fr[a].state;
    }
  }
  for (int i = 0; i < p.nan_joints; ++i) {
    HumanFrame& f = fr[static_cast<size_t>(uniformInt(rng, 0, static_cast<int>(n) - 1))];
    const size_t j = static_cast<size_t>(uniformInt(rng, 0, kHumanJoints - 1));
    f.position[j] = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // its state left as it was
  }
  // Dropouts last: they remove frames (keeping the first and the last, so the pass keeps its length).
  for (int i = 0; i < p.gaps; ++i) {
    const double from = uniform(rng, t0, t1), len = uniform(rng, 0.1, 1.0);
    const size_t a = std::max<size_t>(1, frameAt(from)), b = std::min(fr.size() - 1, frameAt(from + len));
    if (a < b) fr.erase(fr.begin() + static_cast<long>(a), fr.begin() + static_cast<long>(b));
  }
  return rec;
}

// ---- what a segment measured ------------------------------------------------------------------------

constexpr int kStatuses = static_cast<int>(EnumNames<ControlStatus>::table.size());

/// Watches the logged samples: non-finite robot state or command, statuses, people entering and leaving;
/// samples the resident memory while the segment runs.
class SoakObserver : public SimulationObserver {
 public:
  long samples = 0, nonfinite_samples = 0;
  std::array<long, kStatuses> statuses{};
  long appeared = 0, left = 0;
  long rss_max_kib = 0;
  std::vector<std::pair<double, ControlStatus>> nonok_samples;  // the first 20 logged samples with a status not ok

  void onStart(const SimulationConfig& c, const RiskSpace&) override {
    people_.clear();
    for (const HumanBodies& h : c.humans) people_.push_back(h.bodies);
    visible_.assign(c.humans.size(), false);
  }
  void onSample(const Sample& s) override {
    ++samples;
    if (!s.q.allFinite() || !s.qd.allFinite() || !s.qdd.allFinite()) ++nonfinite_samples;
    ++statuses[static_cast<size_t>(s.status)];
    if (s.status != ControlStatus::Ok && nonok_samples.size() < 20) nonok_samples.emplace_back(s.t, s.status);
    // A person is there when any of its segments is (the truth); one there at t = 0 did not enter.
    for (size_t h = 0; h < people_.size(); ++h) {
      bool v = false;
      for (int b : people_[h]) v |= s.body_visible[static_cast<size_t>(b)];
      if (s.t > 0) {
        appeared += v && !visible_[h];
        left += !v && visible_[h];
      }
      visible_[h] = v;
    }
  }
  void onProgress(double, double) override {
    if (++progress_ % 20 == 0) rss_max_kib = std::max(rss_max_kib, residentKiB());
  }

 private:
  std::vector<std::vector<int>> people_;
  std::vector<bool> visible_;
  long progress_ = 0;
};

struct SegmentResult {
  int index = 0;
  Draw draw;
  std::string error;  // an exception's message
  SimulationSummary summary;
  SoakObserver obs;
  long rss_after_kib = 0;
  double wall_s = 0;
};

SegmentResult runSegment(int index, const std::vector<Source>& sources, const Options& o, const fs::path& scenario) {
  SegmentResult r;
  r.index = index;
  std::mt19937_64 rng(o.seed * 1000003ULL + static_cast<unsigned long long>(index));
  r.draw = drawSegment(rng, sources, o);
  const auto w0 = std::chrono::steady_clock::now();
  try {
    ScenarioOverrides set = {{"name", "soak_" + std::to_string(index)},
                             {"duration", formatNumber(o.segment)},
                             {"rates.control", formatNumber(o.rate)},
                             {"rates.log", formatNumber(o.log_rate)},
                             {"plant.type", o.plant},
                             {"environment", r.draw.environment}};
    for (const std::string& kv : o.sets) set.emplace_back(kv.substr(0, kv.find('=')), kv.substr(kv.find('=') + 1));
    SimulationConfig cfg = loadScenario(scenario.string(), set);
    cfg.record_pairs = false;
    for (size_t h = 0; h < cfg.humans.size(); ++h) {
      HumanBodies& hb = cfg.humans[h];
      Person& p = r.draw.people[h];
      if (o.faults || p.leave_at < 1) {
        auto track = std::make_shared<const HumanTrack>(modifyRecording(hb.track->recording(), p, rng), hb.track->options(), hb.name);
        bool same = track->segments().size() == hb.track->segments().size();
        for (size_t i = 0; same && i < track->segments().size(); ++i)
          same = track->segments()[i].segment == hb.track->segments()[i].segment;
        // A joint seen only in the frames removed would change the body model: then the person is played
        // as recorded (and counted).
        if (same) hb.track = track;
        else p.unmodified = true;
      }
      p.start_s = hb.track->startTime();
      p.end_s = hb.track->endTime();
    }
    r.summary = simulate(cfg, &r.obs);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  malloc_trim(0);  // what is still allocated, not what the allocator keeps for later
  r.rss_after_kib = residentKiB();
  r.obs.rss_max_kib = std::max(r.obs.rss_max_kib, r.rss_after_kib);
  return r;
}

// ---- output ------------------------------------------------------------------------------------------

json orNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json statusesJson(const std::array<long, kStatuses>& counts) {
  json out = json::object();
  for (int i = 0; i < kStatuses; ++i) out[EnumNames<ControlStatus>::table[static_cast<size_t>(i)].name] = counts[static_cast<size_t>(i)];
  return out;
}

json nonokJson(const std::vector<std::pair<double, ControlStatus>>& v) {
  json out = json::array();
  for (const auto& [t, st] : v) out.push_back({{"t", t}, {"status", enumName(st)}});
  return out;
}

json segmentJson(const SegmentResult& r) {
  const SimulationSummary& s = r.summary;
  json people = json::array();
  for (const Person& p : r.draw.people)
    people.push_back({{"name", p.name}, {"recording", p.label}, {"distance_m", p.distance}, {"bearing_rad", p.bearing},
                      {"yaw_rad", p.yaw}, {"time_scale", p.time_scale}, {"time_offset_s", p.time_offset},
                      {"latency_s", p.latency}, {"end", p.end}, {"leave_at", p.leave_at}, {"unmodified", p.unmodified}, {"prediction", p.prediction}, {"inferred", p.inferred},
                      {"track_start_s", p.start_s}, {"track_end_s", p.end_s},
                      {"faults", {{"noise_m", p.noise}, {"dropouts", p.gaps}, {"jumps_1m", p.jumps}, {"freezes", p.freezes}, {"nan_joints", p.nan_joints}}}});
  return {{"segment", r.index},
          {"environment", r.draw.environment},
          {"error", r.error.empty() ? json(nullptr) : json(r.error)},
          {"people", people},
          {"control_cycles", s.control_cycles},
          {"nonok_cycles", s.nonfinite_commands},
          {"nonfinite_logged_samples", r.obs.nonfinite_samples},
          {"logged_samples", r.obs.samples},
          {"logged_statuses", statusesJson(r.obs.statuses)},
          {"nonok_logged", nonokJson(r.obs.nonok_samples)},
          {"min_distance_m", orNull(s.min_distance_m)},
          {"min_distance_time_s", s.min_distance_time_s},
          {"time_in_buffer_s", s.time_in_buffer_s},
          {"environment_contacts", s.environment_contact.events},
          {"environment_contact_s", s.environment_contact.time_s},
          {"deepest_contact_m", s.environment_contact.worst},
          {"self_contacts", s.self_contact.events},
          {"deepest_self_contact_m", s.self_contact.worst},
          {"min_self_distance_m", orNull(s.min_self_distance_m)},
          {"joint_limit_violations", s.joint_limit.events},
          {"safety_violations", s.safety_violations},
          {"stale_cycles", s.stale_cycles},
          {"human_hidden_cycles", s.human_hidden_cycles},
          {"human_frames_used", s.human_frames_used},
          {"people_appeared", r.obs.appeared},
          {"people_left", r.obs.left},
          {"saturated_cycles", s.saturated_cycles},
          {"cycle_us_median", s.cycle_time_us_median},
          {"cycle_us_p99", s.cycle_time_us_p99},
          {"wall_s", r.wall_s},
          {"rss_after_kib", r.rss_after_kib},
          {"rss_max_kib", r.obs.rss_max_kib}};
}

std::string pad(const std::string& s, size_t w) { return s.size() >= w ? s : std::string(w - s.size(), ' ') + s; }

void printHeader() {
  std::cout << pad("seg", 4) << pad("people", 7) << pad("cycles", 10) << pad("braked", 9) << pad("NaN", 5) << pad("min d [m]", 11)
            << pad("contacts", 9) << pad("deepest [mm]", 13) << pad("stale", 9) << pad("in/out", 8) << pad("wall [s]", 9)
            << pad("RSS [MiB]", 10) << "\n";
}

void printRow(const SegmentResult& r) {
  const SimulationSummary& s = r.summary;
  std::cout << pad(std::to_string(r.index), 4) << pad(std::to_string(r.draw.people.size()), 7);
  if (!r.error.empty()) {
    std::cout << "  error: " << r.error << "\n" << std::flush;
    return;
  }
  std::cout << pad(std::to_string(s.control_cycles), 10) << pad(std::to_string(s.nonfinite_commands), 9)
            << pad(std::to_string(r.obs.nonfinite_samples), 5) << pad(formatSignificant(s.min_distance_m, 3), 11)
            << pad(std::to_string(s.environment_contact.events), 9) << pad(formatSignificant(1000 * s.environment_contact.worst, 3), 13)
            << pad(std::to_string(s.stale_cycles), 9) << pad(std::to_string(r.obs.appeared) + "/" + std::to_string(r.obs.left), 8)
            << pad(formatFixed(r.wall_s, 1), 9) << pad(formatFixed(mib(r.rss_after_kib), 1), 10) << "\n"
            << std::flush;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"riskspace_soak: random people around the robot for a long simulated time (docs/soak.md)"};
  app.add_option("--duration", o.duration, "simulated seconds in all")->check(CLI::PositiveNumber);
  app.add_option("--segment", o.segment, "simulated seconds per segment (one scenario, one draw of people)")->check(CLI::PositiveNumber);
  app.add_option("--seed", o.seed, "random seed (segment i draws from seed and i)");
  app.add_option("--robot", o.robot, "ur5e (the demo's triangle) or panda (the table scenario's task)")->check(CLI::IsMember({"ur5e", "panda"}));
  app.add_option("--plant", o.plant, "kinematic or mujoco")->check(CLI::IsMember({"kinematic", "mujoco"}));
  app.add_option("--rate", o.rate, "control rate [Hz]")->check(CLI::PositiveNumber);
  app.add_option("--log-rate", o.log_rate, "rate of the samples the soak checks [Hz]")->check(CLI::PositiveNumber);
  app.add_option("--max-people", o.max_people, "people per segment: 1 to this")->check(CLI::Range(1, 3));
  app.add_flag("!--no-faults", o.faults, "inject no sensor faults (noise, dropouts, jumps, freezes, NaN joints)");
  app.add_option("--rss-bound", o.rss_bound_mib, "allowed growth of the resident memory over the second half [MiB]");
  app.add_option("--only", o.only, "run segment N alone (the same draw as in the whole run: to reproduce it)")->check(CLI::NonNegativeNumber);
  app.add_option("--set", o.sets, "KEY=VALUE: a scenario override for every segment (riskspace run's --set)")
      ->check([](const std::string& kv) { return kv.find('=') == std::string::npos ? std::string("expected KEY=VALUE") : std::string(); });
  app.add_option("--out", o.out, "folder for soak.json");
  app.add_option("--data", o.data_dir, "the source tree (scenarios/, data/humans/); default: the one built from");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const fs::path root = o.data_dir.empty() ? fs::path(RISKSPACE_SOURCE_DIR) : fs::path(o.data_dir);
  const fs::path scenario = root / "scenarios" / (o.robot == "panda" ? "openpose_table_panda.yaml" : "demo.yaml");
  const int segments = std::max(1, static_cast<int>(std::ceil(o.duration / o.segment - 1e-9)));
  if (o.only >= segments) {
    std::cerr << "error: --only " << o.only << ": the run has segments 0 to " << segments - 1 << "\n";
    return 2;
  }
  const int first = o.only >= 0 ? o.only : 0, end = o.only >= 0 ? o.only + 1 : segments, count = end - first;

  std::vector<Source> sources;
  try {
    sources = loadSources(root / "data" / "humans");
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  std::cout << "riskspace soak: " << (o.only >= 0 ? "segment " + std::to_string(o.only) + " of " : std::string()) << segments
            << " segments of " << formatNumber(o.segment) << " s (" << formatNumber(count * o.segment) << " s simulated), robot " << o.robot << ", plant " << o.plant << ", control " << formatNumber(o.rate) << " Hz, seed " << o.seed
            << (o.faults ? ", sensor faults injected" : ", no sensor faults") << "\n";
  printHeader();

  // The per-segment rows go to DIR/segments.jsonl as they come (kept in memory they would be the growth
  // measured); soak.json gathers them at the end.
  std::ofstream rows_out;
  if (!o.out.empty()) {
    fs::create_directories(o.out);
    rows_out.open(fs::path(o.out) / "segments.jsonl");
  }
  std::vector<long> rss_after;
  rss_after.reserve(static_cast<size_t>(count));
  const long rss_first = residentKiB();
  long cycles = 0, nonok = 0, nan = 0, contacts = 0, violations = 0, stale = 0, appeared = 0, left = 0, errors = 0, rss_max = rss_first;
  long segments_in_buffer = 0;
  double min_d = kInf, deepest = 0, buffer_s = 0;
  std::array<long, kStatuses> statuses{};
  long faults[5] = {0, 0, 0, 0, 0};
  const auto w0 = std::chrono::steady_clock::now();
  for (int i = first; i < end; ++i) {
    const SegmentResult r = runSegment(i, sources, o, scenario);
    printRow(r);
    if (rows_out) rows_out << segmentJson(r).dump() << "\n" << std::flush;
    rss_after.push_back(r.rss_after_kib);
    rss_max = std::max(rss_max, r.obs.rss_max_kib);
    if (!r.error.empty()) {
      ++errors;
      continue;
    }
    const SimulationSummary& s = r.summary;
    cycles += s.control_cycles;
    nonok += s.nonfinite_commands;
    nan += r.obs.nonfinite_samples;
    contacts += s.environment_contact.events;
    violations += s.safety_violations;
    stale += s.stale_cycles;
    appeared += r.obs.appeared;
    left += r.obs.left;
    min_d = std::min(min_d, s.min_distance_m);
    deepest = std::max(deepest, s.environment_contact.worst);
    buffer_s += s.time_in_buffer_s;
    segments_in_buffer += s.time_in_buffer_s > 0;
    for (int k = 0; k < kStatuses; ++k) statuses[static_cast<size_t>(k)] += r.obs.statuses[static_cast<size_t>(k)];
    for (const Person& p : r.draw.people) {
      faults[0] += p.gaps;
      faults[1] += p.jumps;
      faults[2] += p.freezes;
      faults[3] += p.nan_joints;
      faults[4] += p.noise > 0;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  // Flat memory: the resident size after the last segment against that after the middle one (the first
  // segments warm the allocator and the caches up). Fewer than 3 segments: not measured.
  const bool rss_measured = o.only < 0 && segments >= 3;
  const size_t ref = rss_measured ? static_cast<size_t>(std::max(1, (segments - 1) / 2)) : 0;
  const long growth = rss_measured ? rss_after.back() - rss_after[ref] : 0;
  const bool rss_ok = !rss_measured || mib(growth) <= o.rss_bound_mib;
  // A status other than ok: the injected faults are all ones the sensing model absorbs (hidden joints,
  // stale data), so it is the risk space's or the law's own failure, caught by the safe command.
  const bool ok = nan == 0 && errors == 0 && nonok == 0 && rss_ok;
  const double simulated = count * o.segment;

  std::cout << "\nsimulated " << formatNumber(simulated) << " s in " << formatFixed(wall, 1) << " s wall ("
            << formatSignificant(simulated / wall, 3) << "x real time), " << cycles << " control cycles\n";
  std::cout << "non-finite commands or states (logged samples): " << nan << "; exceptions: " << errors << "\n";
  std::cout << "cycles braked on a non-ok status: " << nonok << "; on stale data: " << stale << "\n";
  std::cout << "logged statuses:";
  for (int k = 0; k < kStatuses; ++k) std::cout << " " << EnumNames<ControlStatus>::table[static_cast<size_t>(k)].name << " " << statuses[static_cast<size_t>(k)];
  std::cout << "\nleast distance robot-person " << formatSignificant(min_d, 4) << " m; time in the buffer " << formatSignificant(buffer_s, 4)
            << " s (" << segments_in_buffer << " of " << count << " segments); contacts " << contacts << " (deepest "
            << formatSignificant(1000 * deepest, 3) << " mm); safety violations " << violations << "\n";
  std::cout << "people entered " << appeared << ", left " << left << "; injected: " << faults[0] << " dropouts, " << faults[1] << " 1 m jumps, "
            << faults[2] << " freezes, " << faults[3] << " NaN joints, noise on " << faults[4] << " people\n";
  std::cout << "resident memory [MiB]: first " << formatFixed(mib(rss_first), 1) << ", max " << formatFixed(mib(rss_max), 1) << ", last "
            << formatFixed(mib(rss_after.back()), 1);
  if (rss_measured)
    std::cout << ", growth after segment " << ref << " " << formatFixed(mib(growth), 2) << " (bound " << formatNumber(o.rss_bound_mib) << ")";
  std::cout << "\n" << (ok ? "PASS" : "FAIL") << "\n";

  if (!o.out.empty()) {
    rows_out.close();
    json rows = json::array();
    std::ifstream in(fs::path(o.out) / "segments.jsonl");
    for (std::string line; std::getline(in, line);) rows.push_back(json::parse(line));
    const json doc = {{"ok", ok},
                      {"seed", o.seed},
                      {"robot", o.robot},
                      {"plant", o.plant},
                      {"control_rate_hz", o.rate},
                      {"log_rate_hz", o.log_rate},
                      {"segment_s", o.segment},
                      {"simulated_s", simulated},
                      {"wall_s", wall},
                      {"control_cycles", cycles},
                      {"nonfinite", nan},
                      {"exceptions", errors},
                      {"nonok_cycles", nonok},
                      {"stale_cycles", stale},
                      {"logged_statuses", statusesJson(statuses)},
                      {"min_distance_m", orNull(min_d)},
                      {"time_in_buffer_s", buffer_s},
                      {"segments_in_buffer", segments_in_buffer},
                      {"environment_contacts", contacts},
                      {"deepest_contact_m", deepest},
                      {"safety_violations", violations},
                      {"people_appeared", appeared},
                      {"people_left", left},
                      {"injected", {{"dropouts", faults[0]}, {"jumps_1m", faults[1]}, {"freezes", faults[2]}, {"nan_joints", faults[3]}, {"noisy_people", faults[4]}}},
                      {"rss", {{"first_kib", rss_first}, {"max_kib", rss_max}, {"last_kib", rss_after.back()}, {"measured", rss_measured},
                               {"reference_segment", rss_measured ? json(ref) : json(nullptr)}, {"growth_kib", growth},
                               {"bound_kib", o.rss_bound_mib * 1024}, {"ok", rss_ok}}},
                      {"segments", rows}};
    std::ofstream(fs::path(o.out) / "soak.json") << doc.dump(1) << "\n";
    std::cout << "results: " << (fs::path(o.out) / "soak.json").string() << "\n";
  }
  return ok ? 0 : 1;
}
