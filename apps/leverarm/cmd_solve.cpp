// `leverarm solve FILE [--json OUT]`: read, adjust, test, report.
#include <fmt/format.h>

#include <iostream>

#include "commands.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_file.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/report/result_json.hpp"
#include "leverarm/report/text_report.hpp"
#include "leverarm/solve_survey.hpp"

namespace leverarm::app {

CLI::App* add_solve_command(CLI::App& app, SolveArgs& args) {
  CLI::App* cmd = app.add_subcommand("solve", "Adjust a survey, test it and report the lever arms");
  cmd->add_option("file", args.input, "Project file (format leverarm/1)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--json", args.json, "Also write the result as JSON to this file ('-' = standard output)");
  cmd->add_option("--estimator", args.estimator, "Override options.estimator")->check(CLI::IsMember([] {
    std::vector<std::string> names;
    for (Estimator e : kEstimators) names.emplace_back(name(e));
    return names;
  }()));
  cmd->add_flag("-q,--quiet", args.quiet, "Do not print the report");
  return cmd;
}

int run_solve(SolveArgs const& args) {
  Survey survey = io::read_project(args.input);
  if (args.estimator) {
    survey.options.estimator = *parse_estimator(*args.estimator);  // CLI11 checked the name
  }
  Result const result = solve_survey(std::move(survey));

  std::string const report = report::text_report(result);
  bool const json_to_stdout = args.json == "-";
  if (!args.json.empty()) {
    std::string const json = report::result_to_json(result);
    if (json_to_stdout) {
      std::cout << json;
    } else {
      io::write_file_atomically(args.json, json);
    }
  }
  if (!args.quiet) (json_to_stdout ? std::cerr : std::cout) << report;
  if (!result.usable()) {
    if (args.quiet) {
      for (std::string const& problem : report::describe(result.problems, result.network))
        std::cerr << "  - " << problem << "\n";
    }
    std::cerr << "leverarm: no usable solution (exit 3)" << (args.quiet ? "" : "; see the report above")
              << "\n";
  }
  return result.exit_code();
}

}  // namespace leverarm::app
