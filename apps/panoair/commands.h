#pragma once

#include <CLI/CLI.hpp>

namespace panoair::app {

// One function per subcommand, each in its own file (<name>_command.cc). Each adds its
// sub-app to `root` with its options and a callback that runs it. A callback reports bad
// input by throwing (core::InputError and friends); main prints "error: ..." and exits 1.
void AddEvalCommand(CLI::App& root);
void AddSimCommand(CLI::App& root);
void AddDeadReckonCommand(CLI::App& root);
void AddImuFitCommand(CLI::App& root);
void AddRunCommand(CLI::App& root);
void AddTruthBaCommand(CLI::App& root);
void AddTableCommand(CLI::App& root);

}  // namespace panoair::app
