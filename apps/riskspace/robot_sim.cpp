// `riskspace robot-sim`: a simulated Universal Robots controller to test the robot port and the live loop
// against (ur_sim.hpp). A test stand-in, not a robot.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/timing.hpp"
#include "riskspace/ur_sim.hpp"

namespace riskspace::cli {
namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void onRobotSimSignal(int sig) { g_signal = sig; }

struct RobotSimOptions {
  std::string scenario;
  std::string plant = "kinematic";
  int rtde_port = ur::kRtdePort;
  int script_port = ur::kSecondaryPort;
  double duration = 0.0;
  int priority = 0;
  bool quiet = false;
};

const char* modeName(ur::ControlMode m) {
  switch (m) {
    case ur::ControlMode::Servoj: return "servoj";
    case ur::ControlMode::Speedj: return "speedj";
    case ur::ControlMode::Idle: return "idle";
    case ur::ControlMode::Uninitialized: return "waiting for the first command";
    default: return "no program";
  }
}

std::string counterLine(const UrSimCounters& c) {
  return std::to_string(c.programs) + " programs, " + std::to_string(c.messages) + " commands, " +
         std::to_string(c.missed_cycles) + " missed cycles, " + std::to_string(c.timeouts) + " read timeouts, " +
         std::to_string(c.stops) + " stops, " + std::to_string(c.disconnects) + " disconnects, " +
         std::to_string(c.rtde_clients) + " RTDE clients, " + std::to_string(c.data_packages) + " data packages";
}

void runRobotSim(const RobotSimOptions& o) {
  if (!(o.duration >= 0)) throw InputError("command line", 0, "--duration", formatNumber(o.duration), "expected a time >= 0 [s] (0: until SIGINT or SIGTERM)");
  const SimulationConfig c = loadScenario(o.scenario);
  if (c.model.dof() != 6)
    throw InputError(o.scenario, 0, "robot", c.model.name() + " (" + std::to_string(c.model.dof()) + " dofs)",
                     "robot-sim simulates a six-joint Universal Robots arm");
  std::unique_ptr<SimArm> arm;
  if (o.plant == "kinematic") {
    arm = std::make_unique<KinematicArm>(c.model, c.q0);
  } else if (o.plant == "mujoco") {
    arm = std::make_unique<MujocoArm>(c.model, c.urdf_text, c.urdf_source, c.q0);
  } else {
    throw InputError("command line", 0, "--plant", o.plant, "expected kinematic or mujoco");
  }

  struct sigaction sa {};
  sa.sa_handler = onRobotSimSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  UrSimOptions so;
  so.rtde_port = o.rtde_port;
  so.script_port = o.script_port;
  so.thread_priority = o.priority;
  UrSimServer sim(std::move(arm), so);

  std::string q0;
  for (int j = 0; j < c.q0.size(); ++j) q0 += (j ? ", " : "") + formatSignificant(c.q0[j], 4);
  std::printf(
      "riskspace robot-sim: a TEST STAND-IN for a Universal Robots controller. It is NOT a robot.\n"
      "  It speaks RTDE, the script port and the reverse interface the way a UR controller does, so that\n"
      "  riskspace's robot port can be tested; the compatibility test is a real UR (or UR's own URSim).\n"
      "  robot   %s from %s, %s arm, q0 = (%s) rad\n"
      "  RTDE    127.0.0.1:%d\n"
      "  script  127.0.0.1:%d\n"
      "  connect ur://127.0.0.1:%d?script_port=%d\n",
      c.model.name().c_str(), o.scenario.c_str(), o.plant.c_str(), q0.c_str(), sim.rtdePort(), sim.scriptPort(),
      sim.rtdePort(), sim.scriptPort());
  std::fflush(stdout);

  const double start = monotonicSeconds();
  double next_status = start + 1.0;
  while (g_signal == 0 && (o.duration == 0 || monotonicSeconds() - start < o.duration)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (!o.quiet && monotonicSeconds() >= next_status) {
      next_status += 1.0;
      std::fprintf(stderr, "t = %s s  %s  %s\n", formatFixed(sim.robotTime(), 1).c_str(), modeName(sim.controlMode()),
                   counterLine(sim.counters()).c_str());
    }
  }
  sim.stop();
  if (g_signal != 0) std::printf("robot-sim: %s received, stopped\n", g_signal == SIGINT ? "SIGINT" : "SIGTERM");
  std::printf("robot-sim: %s\n", counterLine(sim.counters()).c_str());
  std::fflush(stdout);
}

}  // namespace

void addRobotSimCommand(CLI::App& app) {
  auto o = std::make_shared<RobotSimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "robot-sim",
      "A simulated Universal Robots controller on 127.0.0.1 (RTDE, script port, reverse interface) to test the robot "
      "port against: a TEST STAND-IN, not a robot");
  cmd->add_option("scenario", o->scenario, "Scenario file (its robot, six joints, and its initial q)")->required();
  cmd->add_option("--plant", o->plant, "kinematic (the limits, exactly) or mujoco (computed torque on MuJoCo)")
      ->check(CLI::IsMember({"kinematic", "mujoco"}));
  cmd->add_option("--rtde-port", o->rtde_port, "RTDE port (0: any free one)")->check(CLI::Range(0, 65535));
  cmd->add_option("--script-port", o->script_port, "Port the program text is sent to (0: any free one)")->check(CLI::Range(0, 65535));
  cmd->add_option("--duration", o->duration, "Stop after this many seconds (0: until SIGINT or SIGTERM)");
  cmd->add_option("--priority", o->priority,
                  "SCHED_FIFO priority of the simulated controller's threads when permitted, as a robot's controller "
                  "runs in real time (0: plain scheduling)")
      ->check(CLI::Range(0, 99));
  cmd->add_flag("-q,--quiet", o->quiet, "No status line every second");
  addPackagePathOption(cmd);
  cmd->callback([o] { runRobotSim(*o); });
}

}  // namespace riskspace::cli
