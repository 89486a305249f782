// riskspace: command line program. Each subcommand lives in its own file.
#include <iostream>

#include "commands.hpp"
#include "riskspace/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"riskspace: reactive collision avoidance by virtual impedance control in the risk space"};
  app.require_subcommand(1);
  riskspace::cli::addInfoCommand(app);
  riskspace::cli::addRunCommand(app);
  riskspace::cli::addSweepCommand(app);
  riskspace::cli::addPlotCommand(app);
  riskspace::cli::addRecordingCommand(app);
  riskspace::cli::addReportCommand(app);
  riskspace::cli::addExportCommand(app);
  riskspace::cli::addLiveCommand(app);
  riskspace::cli::addStreamCommand(app);
  riskspace::cli::addRobotSimCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const riskspace::cli::SafetyFailure& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  } catch (const riskspace::cli::LiveFault& e) {
    std::cerr << "error: " << e.what() << "\n";
    return e.status();
  } catch (const riskspace::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
