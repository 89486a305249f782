// `riskspace run` and `riskspace sweep`: simulate scenarios, write their run folders.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace::cli {

namespace fs = std::filesystem;

std::string readText(const std::string& path) { return readInputFile(path, "scenario", kMaxDescriptionBytes); }

// "key=value" into a pair; InputError naming the option otherwise.
std::pair<std::string, std::string> splitSet(const std::string& s) {
  const size_t eq = s.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("command line", 0, "--set", s, "expected key=value");
  return {s.substr(0, eq), s.substr(eq + 1)};
}

namespace {

// Values of a sweep: comma-separated, commas inside brackets kept.
std::vector<std::string> splitValues(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  for (char ch : s) {
    if (ch == '[' || ch == '{') ++depth;
    if (ch == ']' || ch == '}') --depth;
    if (ch == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

class ProgressBar : public RunWriter {
 public:
  ProgressBar(const std::string& dir, const std::string& text, bool show) : RunWriter(dir, text), show_(show) {}
  void onProgress(double t, double duration) override {
    if (!show_) return;
    const int width = 40;
    const double f = std::clamp(t / duration, 0.0, 1.0);
    const int filled = static_cast<int>(f * width);
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  t = %.2f / %.2f s", std::string(static_cast<size_t>(filled), '#').c_str(),
                 std::string(static_cast<size_t>(width - filled), ' ').c_str(), 100 * f, t, duration);
    std::fflush(stderr);
  }
  void onFinish(const SimulationSummary& s) override {
    RunWriter::onFinish(s);
    if (show_) std::fprintf(stderr, "\r%70s\r", "");
  }

 private:
  bool show_;
};

}  // namespace

std::string fmt(double v, const char* unit) { return formatSignificant(v, 4) + unit; }

namespace {

// One kind of safety violation, in words: "none", or "2 (first at 3.100 s, 0.045 s in all, 12 mm deep)".
std::string safetyText(const SafetyCount& c, bool length) {
  if (c.events == 0) return "none";
  const std::string worst = length ? formatFixed(1000.0 * c.worst, 1) + " mm deep" : formatSignificant(c.worst, 3) + " rad beyond";
  return std::to_string(c.events) + " (first at " + formatFixed(c.first_s, 3) + " s, " + formatFixed(c.time_s, 3) +
         " s in all, " + worst + ")";
}

std::string windowText(const MetricsWindow& w, double duration) {
  return formatSignificant(w.from, 4) + " to " + formatSignificant(std::min(w.to, duration), 4) + " s";
}

}  // namespace

void printSummary(const SimulationSummary& s, const std::string& dir) {
  // Safety first, where no one can miss it.
  if (s.safety_violations > 0) {
    std::printf("!! SAFETY: %ld VIOLATION%s (measured %s) !!\n", s.safety_violations, s.safety_violations == 1 ? "" : "S",
                windowText(s.metrics, s.duration_s).c_str());
  } else {
    std::printf("safety: no violations (robot-environment contact, self contact, joint limits; measured %s)\n",
                windowText(s.metrics, s.duration_s).c_str());
  }
  std::printf("%-28s %s\n", "robot-environment contact", safetyText(s.environment_contact, true).c_str());
  std::printf("%-28s %s\n", "self contact", safetyText(s.self_contact, true).c_str());
  std::printf("%-28s %s\n", "joint-limit violations", safetyText(s.joint_limit, false).c_str());
  std::printf("%-28s %s\n", "scenario", s.scenario.c_str());
  std::printf("%-28s %s (%s plant, %s)\n", "robot", s.robot.c_str(), s.plant.c_str(), s.controller.c_str());
  std::printf("%-28s %s\n", "duration", fmt(s.duration_s, " s").c_str());
  std::printf("%-28s %s (at t = %s s)\n", "min distance", fmt(s.min_distance_m, " m").c_str(), formatFixed(s.min_distance_time_s, 3).c_str());
  std::printf("%-28s %s\n", "min self distance", fmt(s.min_self_distance_m, " m").c_str());
  std::printf("%-28s %s\n", "min joint-limit margin", fmt(s.min_joint_limit_margin_rad, " rad").c_str());
  std::printf("%-28s %s\n", "max |r_+|", fmt(s.max_risk_norm).c_str());
  std::printf("%-28s rms %s, max %s\n", "tracking error", fmt(s.tracking_error_rms_m, " m").c_str(), fmt(s.tracking_error_max_m, " m").c_str());
  std::printf("%-28s S_P %s, S_B %s, S_O %s (%d transitions)\n", "time in region", fmt(s.time_in_region_s.protected_, " s").c_str(),
              fmt(s.time_in_region_s.boundary, " s").c_str(), fmt(s.time_in_region_s.outside, " s").c_str(), s.region_transitions);
  std::printf("%-28s %s\n", "time inside the buffer", fmt(s.time_in_buffer_s, " s").c_str());
  std::printf("%-28s %s\n", "max joint acceleration", fmt(s.max_joint_acc_rad_s2, " rad/s^2").c_str());
  if (!std::isnan(s.max_joint_torque_nm))
    std::printf("%-28s %s (asked up to %s of the limit; clipped in %ld cycles)\n", "max joint torque",
                fmt(s.max_joint_torque_nm, " N m").c_str(), formatSignificant(s.max_torque_ratio, 3).c_str(), s.torque_saturated_cycles);
  std::printf("%-28s %ld non-finite, %ld saturated of %ld\n", "commands", s.nonfinite_commands, s.saturated_cycles, s.control_cycles);
  std::printf("%-28s median %s, p99 %s, max %s\n", "cycle time", fmt(s.cycle_time_us_median, " us").c_str(),
              fmt(s.cycle_time_us_p99, " us").c_str(), fmt(s.cycle_time_us_max, " us").c_str());
  std::printf("%-28s %s simulated s per wall s (%s s wall)\n", "speed", fmt(s.realtime_factor).c_str(), formatFixed(s.wall_time_s, 2).c_str());
  std::printf("results in %s/ (timeseries.csv, pairs.csv, summary.json, run.json, scenario.yaml)\n", dir.c_str());
  if (s.safety_violations > 0)
    std::fprintf(stderr, "riskspace: %ld safety violation%s in this run (see the summary); with --strict this is an error (exit 4)\n",
                 s.safety_violations, s.safety_violations == 1 ? "" : "s");
}

void loadWarnings(const SimulationConfig& config, bool strict) {
  for (const InputError& w : config.warnings) std::fprintf(stderr, "riskspace: warning: %s\n", w.what());
  if (strict && !config.warnings.empty()) {
    std::fprintf(stderr, "riskspace: --strict: the scenario's warnings are errors; nothing was run\n");
    throw config.warnings.front();
  }
}

namespace {

struct RunOptions {
  std::string scenario, out;
  std::vector<std::string> sets;
  bool quiet = false, strict = false;
};

void runOne(const RunOptions& o) {
  ScenarioOverrides overrides;
  for (const auto& s : o.sets) overrides.push_back(splitSet(s));
  const SimulationConfig config = loadScenario(o.scenario, overrides);
  loadWarnings(config, o.strict);
  const std::string text = resolvedScenarioText(readText(o.scenario), o.scenario, overrides);
  ProgressBar writer(o.out, text, !o.quiet && isatty(STDERR_FILENO));
  SimulationSummary s;
  try {
    s = simulate(config, &writer);
  } catch (...) {
    writer.discard();  // no half-written run folder
    throw;
  }
  if (!o.quiet) printSummary(s, o.out);
  if (s.mujoco_warnings > 0)  // printed under -q too: the run is not what it claims to be
    std::fprintf(stderr, "warning: MuJoCo warned %ld time%s (%s); after a bad acceleration it resets its state, so the run is not "
                         "physical from the first warning on (summary.json mujoco_warnings)\n",
                 s.mujoco_warnings, s.mujoco_warnings == 1 ? "" : "s", s.mujoco_warning_text.c_str());
  if (o.strict && s.safety_violations > 0)
    throw SafetyFailure(std::to_string(s.safety_violations) + " safety violation" + (s.safety_violations == 1 ? "" : "s") +
                        " (robot-environment contact " + std::to_string(s.environment_contact.events) + ", self contact " +
                        std::to_string(s.self_contact.events) + ", joint limits " + std::to_string(s.joint_limit.events) +
                        "); the run folder is complete: " + o.out);
}

// A CSV field's text inside double quotes: quotes doubled.
std::string csvEscaped(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out;
}

struct SweepOptions {
  std::string scenario, out;
  std::vector<std::string> sets;
  int jobs = 0;
};

void runSweep(const SweepOptions& o) {
  // The grid: every combination of the --set values.
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  for (const auto& s : o.sets) {
    auto [k, v] = splitSet(s);
    axes.emplace_back(k, splitValues(v));
  }
  if (axes.empty()) throw InputError("command line", 0, "--set", "", "a sweep needs at least one --set key=v1,v2,...");
  std::vector<ScenarioOverrides> grid{{}};
  for (const auto& [key, values] : axes) {
    std::vector<ScenarioOverrides> next;
    for (const auto& g : grid)
      for (const auto& v : values) {
        auto h = g;
        h.emplace_back(key, v);
        next.push_back(h);
      }
    grid = next;
  }
  const std::string text = readText(o.scenario);
  // Validate every point before running any.
  for (size_t i = 0; i < grid.size(); ++i) {
    const SimulationConfig config = loadScenario(o.scenario, grid[i]);
    if (i == 0) loadWarnings(config, false);  // the first point's warnings (riskspace run SCENARIO checks one point)
  }
  {
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec))
      throw InputError(o.out, 0, "--output", o.out, "exists and is not a folder");
    fs::create_directories(o.out, ec);
    if (ec) throw InputError(o.out, 0, "--output", o.out, "cannot create the folder: " + ec.message());
  }
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  std::vector<SimulationSummary> results(grid.size());
  std::vector<std::string> errors(grid.size());
  std::atomic<size_t> next{0};
  std::mutex print;
  auto worker = [&] {
    for (size_t i; (i = next++) < grid.size();) {
      char name[32];
      std::snprintf(name, sizeof name, "run_%03zu", i);
      try {
        const SimulationConfig config = loadScenario(o.scenario, grid[i]);
        RunWriter writer(o.out + "/" + name, resolvedScenarioText(text, o.scenario, grid[i]));
        try {
          results[i] = simulate(config, &writer);
        } catch (...) {
          writer.discard();
          throw;
        }
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
      std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "sweep: %s done (%zu of %zu)%s\n", name, i + 1, grid.size(), errors[i].empty() ? "" : " FAILED");
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(grid.size())); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  // The grid's table: one column per summary value (docs/scenarios.md), the same list for the file and the
  // empty cells of a run that failed.
  struct Column {
    const char* name;
    std::function<double(const SimulationSummary&)> value;
  };
  const std::vector<Column> columns = {
      {"safety_violations", [](const SimulationSummary& r) { return static_cast<double>(r.safety_violations); }},
      {"environment_contacts", [](const SimulationSummary& r) { return static_cast<double>(r.environment_contact.events); }},
      {"environment_contact_time_s", [](const SimulationSummary& r) { return r.environment_contact.time_s; }},
      {"max_penetration_m", [](const SimulationSummary& r) { return r.environment_contact.worst; }},
      {"self_contacts", [](const SimulationSummary& r) { return static_cast<double>(r.self_contact.events); }},
      {"self_contact_time_s", [](const SimulationSummary& r) { return r.self_contact.time_s; }},
      {"max_self_penetration_m", [](const SimulationSummary& r) { return r.self_contact.worst; }},
      {"joint_limit_violations", [](const SimulationSummary& r) { return static_cast<double>(r.joint_limit.events); }},
      {"joint_limit_time_s", [](const SimulationSummary& r) { return r.joint_limit.time_s; }},
      {"max_joint_limit_excess", [](const SimulationSummary& r) { return r.joint_limit.worst; }},
      {"min_distance_m", [](const SimulationSummary& r) { return r.min_distance_m; }},
      {"min_self_distance_m", [](const SimulationSummary& r) { return r.min_self_distance_m; }},
      {"min_joint_limit_margin_rad", [](const SimulationSummary& r) { return r.min_joint_limit_margin_rad; }},
      {"max_risk_norm", [](const SimulationSummary& r) { return r.max_risk_norm; }},
      {"tracking_error_rms_m", [](const SimulationSummary& r) { return r.tracking_error_rms_m; }},
      {"tracking_error_max_m", [](const SimulationSummary& r) { return r.tracking_error_max_m; }},
      {"time_S_P_s", [](const SimulationSummary& r) { return r.time_in_region_s.protected_; }},
      {"time_S_B_s", [](const SimulationSummary& r) { return r.time_in_region_s.boundary; }},
      {"time_S_O_s", [](const SimulationSummary& r) { return r.time_in_region_s.outside; }},
      {"region_transitions", [](const SimulationSummary& r) { return static_cast<double>(r.region_transitions); }},
      {"max_joint_acc_rad_s2", [](const SimulationSummary& r) { return r.max_joint_acc_rad_s2; }},
      {"ssm_least_margin_m", [](const SimulationSummary& r) { return r.ssm_least_margin_m; }},
      {"ssm_violations", [](const SimulationSummary& r) { return static_cast<double>(r.ssm_violation.events); }},
      {"ssm_violation_time_s", [](const SimulationSummary& r) { return r.ssm_violation.time_s; }},
      {"ssm_max_shortfall_m", [](const SimulationSummary& r) { return r.ssm_violation.worst; }},
      {"task_slowed_s", [](const SimulationSummary& r) { return r.task_slowed_s; }},
      {"task_stopped_s", [](const SimulationSummary& r) { return r.task_stopped_s; }},
      {"task_delay_s", [](const SimulationSummary& r) { return r.task_delay_s; }},
      {"max_joint_torque_nm", [](const SimulationSummary& r) { return r.max_joint_torque_nm; }},
      {"max_torque_ratio", [](const SimulationSummary& r) { return r.max_torque_ratio; }},
      {"torque_saturated_cycles", [](const SimulationSummary& r) { return static_cast<double>(r.torque_saturated_cycles); }},
      {"saturated_cycles", [](const SimulationSummary& r) { return static_cast<double>(r.saturated_cycles); }},
      {"stale_cycles", [](const SimulationSummary& r) { return static_cast<double>(r.stale_cycles); }},
      {"nonfinite_commands", [](const SimulationSummary& r) { return static_cast<double>(r.nonfinite_commands); }},
      {"cycle_time_us_median", [](const SimulationSummary& r) { return r.cycle_time_us_median; }},
  };
  std::ofstream csv(o.out + "/sweep.csv");
  csv.precision(17);
  csv << "run";
  for (const auto& [k, v] : axes) csv << ',' << k;
  for (const Column& c : columns) csv << ',' << c.name;
  csv << ",error\n";
  std::printf("%-8s", "run");
  for (const auto& [k, v] : axes) std::printf(" %-22s", k.c_str());
  std::printf(" %7s %12s %12s %12s %10s %12s\n", "safety", "min dist [m]", "min self [m]", "margin [rad]", "track rms", "peak q''");
  for (size_t i = 0; i < grid.size(); ++i) {
    const auto& r = results[i];
    char name[32];
    std::snprintf(name, sizeof name, "run_%03zu", i);
    csv << name;
    for (const auto& [k, v] : grid[i]) csv << ',' << '"' << v << '"';
    std::printf("%-8s", name);
    for (const auto& [k, v] : grid[i]) std::printf(" %-22s", v.c_str());
    if (!errors[i].empty()) {  // no numbers for a run that failed: empty cells, not zeros
      for (size_t c = 0; c < columns.size(); ++c) csv << ',';
      csv << ",\"" << csvEscaped(errors[i]) << "\"\n";
      std::printf(" error: %s\n", errors[i].c_str());
      continue;
    }
    for (const Column& c : columns) csv << ',' << c.value(r);
    csv << ",\"\"\n";
    std::printf(" %7s %12s %12s %12s %10s %12s\n", r.safety_violations ? ("!! " + std::to_string(r.safety_violations)).c_str() : "0",
                formatFixed(r.min_distance_m, 4).c_str(), formatFixed(r.min_self_distance_m, 4).c_str(),
                formatFixed(r.min_joint_limit_margin_rad, 4).c_str(), formatFixed(r.tracking_error_rms_m, 4).c_str(),
                formatSignificant(r.max_joint_acc_rad_s2, 4).c_str());
  }
  std::printf("sweep of %zu runs in %s/ (sweep.csv, run_*/)\n", grid.size(), o.out.c_str());
  for (const auto& e : errors)
    if (!e.empty()) throw Error("some runs of the sweep failed");
}

}  // namespace

void addRunCommand(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Simulate a scenario and write its run folder");
  cmd->add_option("scenario", o->scenario, "scenario file (YAML, see docs/scenarios.md)")->required();
  cmd->add_option("-o,--output", o->out, "run folder to write")->required();
  cmd->add_option("--set", o->sets, "override a scenario value: key=value (dotted keys, e.g. controller.sigma_threshold=0.001)");
  cmd->add_flag("-q,--quiet", o->quiet, "no progress bar and no summary table");
  cmd->add_flag("--strict", o->strict,
                "the scenario's warnings (a recorded person's placement checks) are errors (exit 2, nothing is run), and a "
                "run with a safety violation (contact, self contact, joint limit) exits with status 4");
  addPackagePathOption(cmd);
  cmd->callback([o] { runOne(*o); });
}

void addSweepCommand(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand("sweep", "Run a grid of variations of a scenario across all cores");
  cmd->add_option("scenario", o->scenario, "scenario file")->required();
  cmd->add_option("--set", o->sets, "key=v1,v2,...: one axis of the grid (repeat for more axes)")->required();
  cmd->add_option("-o,--output", o->out, "folder for the runs and sweep.csv")->required();
  cmd->add_option("-j,--jobs", o->jobs, "parallel runs (default: all cores)");
  addPackagePathOption(cmd);
  cmd->callback([o] { runSweep(*o); });
}

}  // namespace riskspace::cli
