// `riskspace live`: a scenario against a real robot and live people (docs/live.md).
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/live.hpp"
#include "riskspace/run_folder.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/skeleton_stream.hpp"
#include "riskspace/ur_robot.hpp"

namespace riskspace::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) { g_stop.store(true); }

// A person's frames from a ZeroMQ subscriber, with its counts for the summary.
class SubscriberSource : public FrameSource {
 public:
  SubscriberSource(const std::string& endpoint, const SkeletonStreamOptions& o) : sub_(endpoint, o) { sub_.start(); }
  bool latest(SkeletonFrame& out) noexcept override { return sub_.latest(out); }
  void report(LivePersonReport& p) const override {
    const SkeletonFrameCounts c = sub_.counts();
    p.received = c.received;
    p.accepted = c.accepted;
    p.joints_dropped_by_jump = c.joints_dropped_by_jump;
    for (int f = 1; f < static_cast<int>(FrameFault::Count); ++f)
      p.faults.emplace_back(frameFaultName(static_cast<FrameFault>(f)), c.faults[static_cast<size_t>(f)]);
    const SkeletonArrivalStats a = sub_.arrivalStats();
    auto stats = [](const LatencyHistogram& h) {
      LoopStats s;
      s.count = h.count();
      s.median = 1e-3 * h.quantile(0.5);
      s.p99 = 1e-3 * h.quantile(0.99);
      s.max = 1e-3 * h.max();
      return s;
    };
    p.interarrival_ms = stats(a.interarrival_us);
    p.latency_ms = stats(a.latency_us);
  }
  SkeletonSubscriber& subscriber() { return sub_; }

 private:
  SkeletonSubscriber sub_;
};

// Run folder and a progress line.
class LiveWriter : public RunWriter {
 public:
  LiveWriter(const std::string& dir, const std::string& text, bool show) : RunWriter(dir, text), show_(show) {}
  void onProgress(double t, double duration) override {
    if (!show_) return;
    std::fprintf(stderr, "\rlive: t = %s of %s s", formatFixed(t, 1).c_str(), formatFixed(duration, 1).c_str());
    std::fflush(stderr);
  }
  void onFinish(const SimulationSummary& s) override {
    RunWriter::onFinish(s);
    if (show_) std::fprintf(stderr, "\r%60s\r", "");
  }

 private:
  bool show_;
};

void printLive(const LiveReport& l) {
  auto stats = [](const LoopStats& s, const char* unit) {
    return "median " + fmt(s.median, unit) + ", p99 " + fmt(s.p99, unit) + ", max " + fmt(s.max, unit);
  };
  std::printf("%-28s %s: %s\n", "live run", l.exit.c_str(), l.message.c_str());
  std::printf("%-28s %s\n", "robot", l.robot.c_str());
  std::printf("%-28s %s Hz, %s\n", "control loop", formatNumber(l.control_rate_hz).c_str(), l.scheduling.c_str());
  std::printf("%-28s %s\n", "cycle start lateness", stats(l.lateness_us, " us").c_str());
  std::printf("%-28s %s\n", "cycle compute", stats(l.compute_us, " us").c_str());
  std::printf("%-28s %ld of %ld cycles over the %s deadline (%ld restarts of the schedule)\n", "overruns", l.overruns,
              l.lateness_us.count, fmt(l.period_us, " us").c_str(), l.resyncs);
  std::printf("%-28s %ld (interval %s); following error up to %s; %ld commands sent\n", "robot states", l.robot_states,
              stats(l.robot_state_interval_ms, " ms").c_str(), fmt(l.max_following_error_rad, " rad").c_str(), l.commands_sent);
  for (const LivePersonReport& p : l.people) {
    long faults = 0;
    for (const auto& f : p.faults) faults += f.second;
    std::printf("%-28s %s: %ld received, %ld accepted, %ld faults, %ld used; %ld stale episode%s\n", ("person " + p.name).c_str(),
                p.endpoint.c_str(), p.received, p.accepted, faults, p.frames_used, p.stale_episodes, p.stale_episodes == 1 ? "" : "s");
    std::printf("%-28s arrivals %s; latency %s\n", "", stats(p.interarrival_ms, " ms").c_str(), stats(p.latency_ms, " ms").c_str());
    std::printf("%-28s %s\n", "frame in to command out", stats(p.frame_to_command_ms, " ms").c_str());
  }
  if (l.log_dropped > 0) std::printf("%-28s %ld log records dropped (queue full)\n", "warning", l.log_dropped);
  if (!l.scheduleKept())
    std::printf("%-28s the control loop did not keep its schedule (lateness p99 %s, %ld restarts): the commands came late in "
                "bursts and the avoidance acted on a late world; this run does not show the controller's behaviour "
                "(a loaded machine? docs/live.md)\n",
                "warning", fmt(l.lateness_us.p99, " us").c_str(), l.resyncs);
}

}  // namespace

void addLiveCommand(CLI::App& app) {
  struct Options {
    std::string scenario, out, robot, mode = "velocity";
    std::vector<std::string> sets, people;
    double duration = 0, connect_timeout = 5.0, state_timeout = 0.05, tolerance = 0.1;
    bool quiet = false, strict = false, no_realtime = false;
    double wait_for_people = 0;
    int cpu = -1, priority = 80;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("live", "Run a scenario live: a real robot, people from live trackers (docs/live.md)");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML)")->required();
  cmd->add_option("-o,--output", o->out, "Run folder to write (as riskspace run's)")->required();
  cmd->add_option("--robot", o->robot, "The robot: ur://HOST[:RTDE_PORT][?reverse_port=P&...] (docs/ur.md)")->required();
  cmd->add_option("--person", o->people, "NAME=tcp://HOST:PORT: this person of the scenario comes live from a skeleton stream");
  cmd->add_option("--duration", o->duration, "Seconds to run (default: the scenario's duration)");
  cmd->add_option("--set", o->sets, "Override a scenario value (key=value)");
  cmd->add_option("--mode", o->mode, "Command the robot's joint velocity (speedj) or position (servoj)")
      ->check(CLI::IsMember({"velocity", "position"}));
  cmd->add_option("--connect-timeout", o->connect_timeout, "Seconds to reach the robot");
  cmd->add_option("--state-timeout", o->state_timeout, "Seconds without a robot state before the run stops");
  cmd->add_option("--following-tolerance", o->tolerance, "Largest joint error [rad] between command and robot");
  cmd->add_option("--wait-for-people", o->wait_for_people,
                  "Start the run when every live person's first frame has come, waiting at most this many seconds");
  cmd->add_flag("--no-realtime", o->no_realtime, "Plain scheduling (no SCHED_FIFO, memory lock or CPU pin)");
  cmd->add_option("--cpu", o->cpu, "CPU for the control thread (default: the last)");
  cmd->add_option("--priority", o->priority, "SCHED_FIFO priority of the control thread")->check(CLI::Range(1, 99));
  cmd->add_flag("--strict", o->strict, "The scenario's warnings are errors (exit 2, nothing is run); exit 4 when the run has safety violations");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  addPackagePathOption(cmd);
  cmd->callback([o] {
    ScenarioOverrides sets;
    for (const auto& s : o->sets) sets.push_back(splitSet(s));
    LiveSources live;
    for (const auto& p : o->people) {
      const size_t eq = p.find('=');
      if (eq == std::string::npos || eq == 0) throw InputError("command line", 0, "--person", p, "expected NAME=tcp://HOST:PORT");
      live.emplace_back(p.substr(0, eq), p.substr(eq + 1));
    }
    const std::string text = readText(o->scenario);
    SimulationConfig cfg = loadScenario(o->scenario, sets, live);
    loadWarnings(cfg, o->strict);
    LiveOptions lo;
    lo.duration = o->duration > 0 ? o->duration : cfg.duration;
    lo.connect_timeout = o->connect_timeout;
    lo.state_timeout = o->state_timeout;
    lo.following_tolerance = o->tolerance;
    lo.realtime = !o->no_realtime;
    if (o->wait_for_people < 0) throw InputError("command line", 0, "--wait-for-people", formatNumber(o->wait_for_people), "must be >= 0 [s]");
    lo.wait_for_people = o->wait_for_people > 0;
    if (lo.wait_for_people) lo.people_timeout = o->wait_for_people;
    lo.cpu = o->cpu;
    lo.priority = o->priority;
    lo.command_mode = o->mode == "position" ? PortCommandMode::Position : PortCommandMode::Velocity;
    cfg.duration = lo.duration;

    if (o->robot.rfind("ur://", 0) != 0)
      throw InputError("command line", 0, "--robot", o->robot, "unknown robot interface (riskspace speaks ur://HOST: docs/live.md)");
    UrRobotOptions uo = parseUrAddress(o->robot);
    uo.command_mode = lo.command_mode;
    uo.state_timeout_s = o->state_timeout;
    UrRobotPort robot(uo);

    std::vector<std::unique_ptr<SubscriberSource>> subs;
    std::vector<FrameSource*> sources;
    for (const HumanBodies& h : cfg.humans)
      if (h.live) {
        SkeletonStreamOptions so;
        subs.push_back(std::make_unique<SubscriberSource>(h.endpoint, so));
        sources.push_back(subs.back().get());
      }

    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);

    std::printf("live: connecting to %s\n", robot.describe().c_str());
    std::fflush(stdout);
    try {
      robot.connect(o->connect_timeout);
    } catch (const ConnectionError& e) {
      throw LiveFault(e.what(), 5);  // the robot cannot be reached (docs/live.md)
    }
    std::printf("live: running %s for %s s (Ctrl-C brakes, stops the robot and ends the run)\n", cfg.name.c_str(),
                formatSignificant(lo.duration, 4).c_str());
    std::fflush(stdout);
    LiveWriter writer(o->out, resolvedScenarioText(text, o->scenario, sets, live), !o->quiet);
    SimulationSummary s;
    try {
      s = runLive(cfg, robot, sources, lo, &writer, &g_stop);
    } catch (const ConnectionError& e) {
      throw LiveFault(e.what(), 5);  // no first state from the robot
    }
    robot.close();
    printSummary(s, o->out);
    printLive(*s.live);
    std::fflush(stdout);
    const LiveExit exit = enumFromName<LiveExit>(s.live->exit).value_or(LiveExit::RobotLost);
    if (liveExitStatus(exit) != 0) throw LiveFault("the live run stopped: " + s.live->message, liveExitStatus(exit));
    if (o->strict && s.safety_violations > 0)
      throw SafetyFailure(std::to_string(s.safety_violations) + " safety violation(s) in the live run (--strict)");
  });
}

}  // namespace riskspace::cli
