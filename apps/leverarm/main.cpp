// leverarm: the command line. Dispatches to the subcommands (commands.hpp); no numerics here.
#include <fmt/format.h>
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>

#include "commands.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/version.hpp"

int main(int argc, char** argv) {
  using namespace leverarm::app;
  using leverarm::kExitBadInput, leverarm::kExitInternal, leverarm::kExitOk;
  // A closed pipe or a file-size limit is a write error reported with exit 2 (and no partial
  // file left), not a death by signal.
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  // Matrices of a megabyte and more go straight to the system and back when freed. glibc's
  // default raises that threshold after the first such free, and then keeps what each thread's
  // arena freed: a large survey's resident size would far exceed its heap's peak
  // (docs/performance.md). The cost, page faults on each new large matrix, is not measurable.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
  // Fixing that threshold also fixes the trim threshold at its 128 kB default, which returns the
  // heap's top, to fault it in again, for every few hundred kB matrix (docs/performance.md). Up
  // to 8 MB of free top is kept instead.
  mallopt(M_TRIM_THRESHOLD, 8 << 20);
  CLI::App app{"leverarm: lever arms of aiding sensors in the IMU frame from total-station surveys"};
  app.set_version_flag("--version", std::string("leverarm ") + leverarm::kVersion);
  app.require_subcommand(1);
  SolveArgs solve_args;
  CLI::App* solve = add_solve_command(app, solve_args);
  SolveArgs plan_args;
  plan_args.plan = true;
  CLI::App* plan = add_plan_command(app, plan_args);
  SimulateArgs simulate_args;
  CLI::App* simulate = add_simulate_command(app, simulate_args);
  ExportArgs export_args;
  CLI::App* export_cmd = add_export_command(app, export_args);
  ImportArgs import_args;
  CLI::App* import_cmd = add_import_command(app, import_args);
  try {
    app.parse(argc, argv);
  } catch (CLI::ParseError const& e) {
    int const code = app.exit(e);  // prints help/version (0) or the usage error
    return code == 0 ? kExitOk : kExitBadInput;
  }
  try {
    if (solve->parsed()) return run_solve(solve_args);
    if (plan->parsed()) return run_solve(plan_args);
    if (simulate->parsed()) return run_simulate(simulate_args);
    if (export_cmd->parsed()) return run_export(export_args);
    if (import_cmd->parsed()) return run_import(import_args);
  } catch (leverarm::InputError const& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (leverarm::InternalError const& e) {
    std::cerr << e.what() << "\n";
    return kExitInternal;
  } catch (leverarm::Error const& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (std::exception const& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
