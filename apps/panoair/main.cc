// panoair: panoramic visual-inertial SLAM. One binary, one subcommand per job.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>

#include "apps/panoair/commands.h"
#include "core/logging.h"

int main(int argc, char** argv) {
  CLI::App root{"panoair: panoramic visual-inertial SLAM, simulator and evaluator"};
  root.require_subcommand(1);
  root.set_version_flag("--version", "panoair 0.1.0");
  std::string log_level = "info";
  root.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
  root.parse_complete_callback([&log_level] { panoair::core::SetupLogging(log_level); });

  panoair::app::AddEvalCommand(root);
  panoair::app::AddSimCommand(root);
  panoair::app::AddDeadReckonCommand(root);
  panoair::app::AddImuFitCommand(root);
  panoair::app::AddTruthBaCommand(root);
  panoair::app::AddRunCommand(root);
  panoair::app::AddTableCommand(root);

  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0 in CLI11.
    if (e.get_exit_code() != 0) {
      std::cerr << "error: " << e.what() << "\n";
      std::cerr << "run '" << argv[0] << " --help' for usage\n";
      return e.get_exit_code();
    }
    return root.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
