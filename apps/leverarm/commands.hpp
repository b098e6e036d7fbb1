#pragma once
// The subcommands of the leverarm tool. Each parses its options, calls the library, writes.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "leverarm/core/exit_code.hpp"  // FORMAT.md's exit codes, kExitOk ... kExitInternal

namespace leverarm::app {

struct SolveArgs {
  std::string input;
  std::optional<std::string> json;       // "-": standard output
  std::optional<std::string> estimator;  // overrides options.estimator
  std::optional<std::string> report;     // the HTML report's file
  bool quiet = false;
  bool plan = false;     // `leverarm plan`: the same outputs from the planned geometry
  bool suggest = false;  // `plan --suggest`: rank the file's candidate set-ups
};
CLI::App* add_solve_command(CLI::App& app, SolveArgs& args);
CLI::App* add_plan_command(CLI::App& app, SolveArgs& args);
int run_solve(SolveArgs const& args);

struct SimulateArgs {
  std::string input;
  int trials = 1000;
  std::string seed;  // checked in run_simulate: a whole number in [0, 2^64 − 1]
  int threads = 0;   // 0: all cores
  std::optional<double> blunder_mdb;
  std::optional<std::string> json;
  std::optional<std::string> report;
  bool quiet = false;
};
CLI::App* add_simulate_command(CLI::App& app, SimulateArgs& args);
int run_simulate(SimulateArgs const& args);

struct ExportArgs {
  std::string input;
  std::string target;  // a report::ExportTarget name
  std::optional<double> sd_floor_mm;
  std::optional<double> rotation_sd_deg;
  bool quiet = false;  // -q: no notes (warnings stay)
};
CLI::App* add_export_command(CLI::App& app, ExportArgs& args);
int run_export(ExportArgs const& args);

struct ImportArgs {
  std::string format;  // gsi, csv, landxml or jobxml
  std::vector<std::string> raw;
  std::optional<std::string> into;    // BASE.yaml
  std::optional<std::string> output;  // -o; standard output without
  bool quiet = false;                 // -q: no notes and no summary line (errors stay)
};
CLI::App* add_import_command(CLI::App& app, ImportArgs& args);
int run_import(ImportArgs const& args);

}  // namespace leverarm::app
