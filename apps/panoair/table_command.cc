// panoair table: the benchmark tables of several `panoair run` folders (issue 5: five runs per
// flight for success rate and spread), measured against their sequences' ground truth.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/panoair/commands.h"
#include "core/error.h"
#include "eval/run_table.h"

namespace panoair::app {
namespace {

struct TableArgs {
  std::vector<std::filesystem::path> runs;
  std::filesystem::path gt;
  double aim_fraction = 0.001;
  std::filesystem::path json;
};

void RunTable(const TableArgs& args) {
  std::vector<eval::RunMeasurement> runs;
  for (const std::filesystem::path& folder : args.runs) {
    runs.push_back(eval::MeasureRun(folder, args.gt));
  }
  const std::vector<eval::RunGroup> groups = eval::GroupRuns(runs);
  std::cout << eval::FormatRunTables(groups, args.aim_fraction);
  if (!args.json.empty()) {
    std::ofstream out(args.json);
    out << eval::RunTablesJson(groups, args.aim_fraction).dump(2) << "\n";
    if (!out) throw core::InputError(args.json, 0, "cannot write");
  }
}

}  // namespace

void AddTableCommand(CLI::App& root) {
  CLI::App* sub = root.add_subcommand(
      "table",
      "Benchmark tables of `panoair run` output folders: per run and per flight (runs of one "
      "sequence with one sensor, mode and stride), the ATE (SE3-aligned for visual-inertial "
      "runs, Sim3 for monocular ones), the success rate (one map and a pose for at least 95 % "
      "of the frames from the map's start), the runs under the aim, the map's size error, the "
      "time to metric, frames/s, per-module times and peak memory, as Markdown.");
  auto args = std::make_shared<TableArgs>();
  sub->add_option("runs", args->runs, "output folders of `panoair run` (each with stats.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--gt", args->gt,
                  "sequence folder for every run (default: the one each stats.json names)")
      ->check(CLI::ExistingDirectory);
  sub->add_option("--aim", args->aim_fraction,
                  "ATE aim as a fraction of the path length (issue 5: 0.001, i.e. 0.1 %)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sub->add_option("--json", args->json, "also write the tables as JSON");
  sub->callback([args] { RunTable(*args); });
}

}  // namespace panoair::app
