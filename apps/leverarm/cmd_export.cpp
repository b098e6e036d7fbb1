// `leverarm export FILE --to FORMAT`: adjust, then print the lever arms in a target's syntax.
#include <fmt/format.h>

#include <cctype>
#include <iostream>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_file.hpp"
#include "leverarm/report/export.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/solve_survey.hpp"

namespace leverarm::app {

CLI::App* add_export_command(CLI::App& app, ExportArgs& args) {
  CLI::App* cmd =
      app.add_subcommand("export", "Adjust a survey and print its lever arms in an INS's or ROS's syntax");
  cmd->add_option("file", args.input, "Project file (format leverarm/1); - reads standard input")->required();
  std::string targets;
  for (report::ExportTarget t : report::kExportTargets)
    targets += (targets.empty() ? "" : ", ") + std::string(report::name(t));
  // Checked in run_export, where an unknown name gets a "did you mean".
  cmd->add_option("--to", args.target, "Target system: " + targets + " (docs/exports.md)")->required();
  cmd->add_option(
      "--sd-floor-mm", args.sd_floor_mm,
      "Write every standard deviation at least this large (mm): the survey's sd leaves out phase-centre "
      "variation and mounting play (docs/exports.md)");
  cmd->add_option(
      "--rotation-sd-deg", args.rotation_sd_deg,
      "Standard deviation written with NovAtel's RBV rotation (degrees, 0.25-45; default: SPAN's 3)");
  cmd->add_flag("-q,--quiet", args.quiet, "Do not print the notes (warnings stay)");
  return cmd;
}

int run_export(ExportArgs const& args) {
  constexpr double kMPerMm = 1e-3;
  report::ExportOptions options;
  if (args.sd_floor_mm) options.sd_floor_m = *args.sd_floor_mm * kMPerMm;
  if (args.rotation_sd_deg) options.rotation_sd_rad = to_rad(*args.rotation_sd_deg, AngleUnit::deg);
  if (std::vector<std::string> const bad = options.validate(); !bad.empty())
    throw Error(fmt::format("export: {} (nothing printed)", bad.front()));
  std::string lower = args.target;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::optional<report::ExportTarget> const target = report::parse_export_target(lower);
  if (!target) {
    std::vector<std::string> names;
    for (report::ExportTarget t : report::kExportTargets) names.emplace_back(report::name(t));
    std::string const hint = io::did_you_mean(lower, names);
    std::string list;
    for (std::string const& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(fmt::format("export --to: unknown target '{}'{} (targets: {})", printable(args.target, 40),
                            hint.empty() ? "" : fmt::format("; did you mean '{}'?", hint), list));
  }
  io::InputText const input = io::read_input(args.input);
  Result const result = solve_survey(io::parse_project(input.text, input.name));
  if (!result.usable()) {
    for (std::string const& problem : report::describe(result.problems, result.network))
      std::cerr << "  - " << problem << "\n";
    std::cerr << fmt::format("leverarm: no usable solution (exit {}); run `leverarm solve` for the report\n",
                             kExitNoSolution);
    return result.exit_code();
  }
  report::Exported const out = report::export_lever_arms(result, *target, options);
  if (!args.quiet)
    for (std::string const& n : out.notes) std::cerr << "note: " << n << "\n";
  for (std::string const& w : out.warnings) std::cerr << "warning: " << w << "\n";
  if (result.exit_code() == kExitTestFailed)
    std::cerr << fmt::format(
        "warning: the global test or an outlier test failed (exit {}); run `leverarm solve` for the "
        "report before using these lever arms\n",
        kExitTestFailed);
  std::cout << out.text << std::flush;
  if (!std::cout) throw Error("standard output: writing the export failed (disk full, or closed?)");
  return result.exit_code();
}

}  // namespace leverarm::app
