// The subcommands of the riskspace program.
#pragma once

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>
#include <utility>

#include "riskspace/simulator.hpp"

namespace riskspace::cli {

/// A run that completed with safety violations under --strict: exit status 4.
class SafetyFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `riskspace live SCENARIO -o DIR --robot ur://HOST [--person NAME=tcp://HOST:PORT ...]` (docs/live.md)
void addLiveCommand(CLI::App& app);

// Shared by the commands that run scenarios (run.cpp).
std::string readText(const std::string& path);
std::pair<std::string, std::string> splitSet(const std::string& s);  ///< "key=value"
std::string fmt(double v, const char* unit = "");                   ///< 4 significant digits and a unit
void printSummary(const SimulationSummary& s, const std::string& dir);
/// The scenario loader's warnings on stderr; under --strict the first is thrown (exit 2, before any run).
void loadWarnings(const SimulationConfig& config, bool strict);

/// A live run ended by a fault: exit status 5 (the robot: lost, not following, safety stop) or 6 (no person
/// came) (docs/live.md).
class LiveFault : public std::runtime_error {
 public:
  LiveFault(const std::string& what, int status) : std::runtime_error(what), status_(status) {}
  int status() const noexcept { return status_; }

 private:
  int status_;
};

/// `--package-path DIR[:DIR...]` for a command that loads robots: the folders where `package://NAME/` mesh
/// URIs are looked for, ahead of RISKSPACE_PACKAGE_PATH (it is put in front of that variable for this process).
void addPackagePathOption(CLI::App* cmd);

/// `riskspace info ROBOT [--q v1,...,vn] [--json] [--package-path DIRS] [--srdf FILE] [--fit-meshes] [--mesh-fit F]`
void addInfoCommand(CLI::App& app);
/// `riskspace run SCENARIO -o DIR [--set key=value ...]`
void addRunCommand(CLI::App& app);
/// `riskspace sweep SCENARIO --set key=v1,v2 ... -o DIR`
void addSweepCommand(CLI::App& app);
/// `riskspace plot DIR [DIR ...] [-o OUT] [--labels a,b]`
void addPlotCommand(CLI::App& app);
/// `riskspace recording FILE [--format F] [--rate HZ] [--scale M] [-o OUT.csv] [--json]`
void addRecordingCommand(CLI::App& app);
/// `riskspace report DIR [-o OUT.html]`
void addExportCommand(CLI::App& app);
void addReportCommand(CLI::App& app);
/// `riskspace stream RECORDING --to tcp://HOST:PORT [--speed S] [--loop] [--duration S] ...`
void addStreamCommand(CLI::App& app);
/// `riskspace robot-sim SCENARIO [--plant kinematic|mujoco] [--rtde-port P] [--script-port P] [--duration S] [-q]`
void addRobotSimCommand(CLI::App& app);

}  // namespace riskspace::cli
