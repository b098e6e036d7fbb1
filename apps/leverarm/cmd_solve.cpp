// `leverarm solve`, `plan` and `simulate`: read, adjust (or simulate), test, write the reports.
#include <fmt/format.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <future>
#include <iostream>
#include <optional>
#include <vector>

#include "commands.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/io/digest.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_file.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/report/html_report.hpp"
#include "leverarm/report/result_json.hpp"
#include "leverarm/report/text_report.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/suggest.hpp"

namespace leverarm::app {

namespace {

// Now, or SOURCE_DATE_EPOCH when it is set (reproducible builds' convention: the same input gives
// the same page), as ISO 8601 UTC.
std::string report_date() {
  std::time_t t = std::time(nullptr);
  if (char const* epoch = std::getenv("SOURCE_DATE_EPOCH")) {
    char* end = nullptr;
    long long const v = std::strtoll(epoch, &end, 10);
    if (end != epoch && *end == '\0') t = static_cast<std::time_t>(v);
  }
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

}  // namespace

CLI::App* add_solve_command(CLI::App& app, SolveArgs& args) {
  CLI::App* cmd = app.add_subcommand("solve", "Adjust a survey, test it and report the lever arms");
  cmd->add_option("file", args.input, "Project file (format leverarm/1); - reads standard input")->required();
  cmd->add_option("--json", args.json, "Also write the result as JSON to this file ('-' = standard output)");
  cmd->add_option("--estimator", args.estimator, "Override options.estimator")->check(CLI::IsMember([] {
    std::vector<std::string> names;
    for (Estimator e : kEstimators) names.emplace_back(name(e));
    return names;
  }()));
  cmd->add_option("--report", args.report, "Also write a self-contained HTML report to this file");
  cmd->add_flag("-q,--quiet", args.quiet, "Do not print the report");
  return cmd;
}

CLI::App* add_plan_command(CLI::App& app, SolveArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Pre-analysis: predicted sds, ellipsoids and reliability of every lever arm from the planned geometry");
  cmd->add_option(
         "file", args.input,
         "Project file with planning rows (a target name only), stations at `approx`, planned coordinates")
      ->required();
  cmd->add_option("--json", args.json, "Also write the plan as JSON to this file ('-' = standard output)");
  cmd->add_option("--report", args.report, "Also write a self-contained HTML report to this file");
  cmd->add_flag("--suggest", args.suggest,
                "Also rank the file's `candidates` (station positions) and say what a second station, "
                "a second face or one more marker would gain");
  cmd->add_flag("-q,--quiet", args.quiet, "Do not print the report");
  return cmd;
}

CLI::App* add_simulate_command(CLI::App& app, SimulateArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Monte Carlo: how often the reported ellipsoids hold the truth, bias, empirical sd, sigma0");
  cmd->add_option("file", args.input, "Project file: a plan, or a survey whose adjustment is the truth")
      ->required();
  cmd->add_option("--trials", args.trials, "Number of trials")->required()->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", args.seed, "Seed: the same seed gives the same numbers on any thread count")
      ->required();
  cmd->add_option("--threads", args.threads, "Threads (default: all cores)")->check(CLI::Range(0, 1024));
  cmd->add_option("--blunder", args.blunder_mdb,
                  "Put one blunder of this many MDBs in each trial, on a controlled observation drawn at "
                  "random, and report how often the tests find it (1: the planned power)")
      ->check(CLI::Validator(
          [](std::string& text) {
            char* end = nullptr;
            double const v = std::strtod(text.c_str(), &end);
            bool const ok = end != text.c_str() && *end == '\0' && v > 0.0 && v <= 100.0;
            return ok ? std::string()
                      : "'" + text +
                            "' is not a blunder size in MDBs (a number above 0, at most 100; 1 is the MDB)";
          },
          "MDBs", "blunder size"));
  cmd->add_option("--json", args.json, "Also write the result as JSON to this file ('-' = standard output)");
  cmd->add_option("--report", args.report, "Also write a self-contained HTML report to this file");
  cmd->add_flag("-q,--quiet", args.quiet, "Do not print the summary, nor the progress bar");
  return cmd;
}

namespace {

// A progress bar on standard error, only when it is a terminal (a log file gets no bar).
class ProgressBar {
 public:
  ProgressBar(int total, bool wanted) : total_(total), on_(wanted && isatty(STDERR_FILENO) != 0) {}
  ProgressBar(ProgressBar const&) = delete;
  ProgressBar& operator=(ProgressBar const&) = delete;
  ~ProgressBar() {
    if (on_ && drawn_) std::cerr << "\r\033[K" << std::flush;  // leave the line clean
  }
  [[nodiscard]] std::function<void(int)> callback() {
    if (!on_) return {};
    return [this](int done) {
      constexpr int kWidth = 40;
      int const filled = static_cast<int>(static_cast<long long>(kWidth) * done / std::max(1, total_));
      std::cerr << fmt::format("\rsimulate [{:<{}}] {}/{} trials",
                               std::string(static_cast<std::size_t>(filled), '#'), kWidth, done, total_)
                << std::flush;
      drawn_ = true;
    };
  }

 private:
  int total_;
  bool on_;
  bool drawn_ = false;
};

// "--json -q" would otherwise write a file named "-q" and drop the flag.
void check_output_name(char const* option, std::optional<std::string> const& name) {
  if (name && name->size() > 1 && name->front() == '-')
    throw Error(
        fmt::format("{0} {1}: a file name that starts with '-' looks like an option; give the file name "
                    "after {0} (write ./{1} if that is the name you mean)",
                    option, printable(*name, 40)));
}

void check_output_names(std::optional<std::string> const& json, std::optional<std::string> const& report) {
  check_output_name("--json", json);
  check_output_name("--report", report);
}

// The --json and --report files of a command, checked before any work: a refused output costs
// nothing, and no output can replace an input, the project or a file it names (docs/format.md,
// "Files").
struct Outputs {
  std::optional<io::OutputFile> json;
  std::optional<io::OutputFile> html;
  // Whether one of them is standard output (the text report then goes to standard error).
  [[nodiscard]] bool standard_output() const {
    return (json && json->standard_output()) || (html && html->standard_output());
  }
};

Outputs open_outputs(std::optional<std::string> const& json, std::optional<std::string> const& report,
                     std::vector<io::FileIdentity> const& inputs) {
  check_output_names(json, report);
  Outputs outputs;
  if (json) outputs.json = io::OutputFile::check(*json, inputs);
  if (report) {
    if (*report == "-" && outputs.json && outputs.json->standard_output())
      throw Error("--report - and --json -: only one of them can go to standard output");
    outputs.html = io::OutputFile::check(*report, inputs, "report.html");
    if (outputs.json && outputs.json->same_file_as(*outputs.html))
      throw Error(fmt::format("--json {} and --report {} are one file: each output needs its own",
                              printable(*json, 40), printable(*report, 40)));
  }
  return outputs;
}

// Every file this command reads: the project, and the ANTEX files it names.
std::vector<io::FileIdentity> input_files(io::InputText const& input, Survey const& survey) {
  std::vector<io::FileIdentity> inputs;
  if (input.identity) inputs.push_back(*input.identity);
  for (Sensor const& s : survey.sensors) {
    if (!s.antenna || s.antenna->atx_path.empty()) continue;
    if (auto const id =
            io::identity_of_path(s.antenna->atx_path, "an input (an ANTEX file the project reads)"))
      inputs.push_back(*id);
  }
  return inputs;
}

}  // namespace

int run_simulate(SimulateArgs const& args) {
  // The seed whole or refused: strtoull would take "-1" and 99999999999999999999 as 2^64 − 1.
  std::uint64_t seed = 0;
  auto const [end, error] = std::from_chars(args.seed.data(), args.seed.data() + args.seed.size(), seed);
  if (args.seed.empty() || error != std::errc() || end != args.seed.data() + args.seed.size())
    throw Error(fmt::format("--seed {}: a seed is a whole number from 0 to 18446744073709551615",
                            printable(args.seed, 40)));
  check_output_names(args.json, args.report);
  io::InputText const input = io::read_input(args.input);
  Survey survey = io::parse_project(input.text, input.name);
  Outputs const outputs = open_outputs(args.json, args.report, input_files(input, survey));
  SimulationResult sim;
  {
    ProgressBar bar(args.trials, !args.quiet);
    SimulateOptions options;
    options.trials = args.trials;
    options.seed = seed;
    options.threads = args.threads;
    options.blunder_mdb = args.blunder_mdb;
    options.progress = bar.callback();
    sim = simulate(std::move(survey), options);
  }
  // Both outputs or neither: each is staged, then both are put in place.
  io::StagedOutput json_staged, html_staged;
  if (outputs.json) json_staged = outputs.json->stage(report::simulation_to_json(sim));
  if (outputs.html)
    html_staged = outputs.html->stage(
        report::html_report(sim, {input.name, io::sha256_hex(input.text), report_date()}));
  json_staged.commit();
  html_staged.commit();
  if (!args.quiet) {
    std::ostream& out = outputs.standard_output() ? std::cerr : std::cout;
    out << report::simulation_report(sim) << std::flush;
  }
  return kExitOk;
}

namespace {

// `plan --suggest`: the candidates ranked. A file without stations is planned at its best
// candidate; false when no candidate can be a set-up (the ranking, printed, says why).
bool suggest(SolveArgs const& args, Survey& survey, std::optional<Suggestion>& suggestion) {
  suggestion = suggest_stations(survey);
  if (!survey.stations.empty()) return true;
  if (!suggestion->best_survey) {
    if (!args.quiet) std::cout << report::suggestion_report(*suggestion) << std::flush;
    std::cerr << fmt::format("leverarm: no candidate can be a set-up of its own (exit {})\n",
                             kExitNoSolution);
    return false;
  }
  survey = *suggestion->best_survey;  // the plan printed is the best candidate's
  return true;
}

// Writes the JSON and HTML outputs and returns the text report. The result is modelled as soon
// as the solve hands it over; the residual sections of the text and the JSON, most of a large
// survey's output, are formed while the variance components may still be estimated on a second
// core, then the rest once `solving` is complete. The text report is formed on its own thread
// while the JSON is written (both only read the result).
std::string write_reports(SolveInProgress& solving, Outputs const& outputs, io::InputText const& input,
                          Suggestion const* suggestion) {
  report::ReportModel const model = report::build_report_model(solving.result());
  std::future<std::string> text = std::async(std::launch::async, [&] {
    std::string const residuals = report::text_residuals(model);
    solving.complete();
    std::string out = report::text_report(model, residuals);
    if (suggestion) out += report::suggestion_report(*suggestion);
    return out;
  });
  // Both outputs or neither: each is staged (a regular file in its temporary file), then both
  // are put in place; a failure in either leaves the other unchanged.
  io::StagedOutput json_staged, html_staged;
  if (outputs.json) {
    // Written as it is formed: a large survey's JSON is never held whole (docs/performance.md).
    json_staged = outputs.json->stage([&](report::TextSink const& sink) {
      report::ResultJsonWriter json(model, suggestion, sink);
      json.write_solution();
      solving.complete();
      json.write_diagnostics();
    });
  }
  solving.complete();
  if (outputs.html)
    html_staged = outputs.html->stage(
        report::html_report(model, {input.name, io::sha256_hex(input.text), report_date()}, suggestion));
  json_staged.commit();
  html_staged.commit();
  return text.get();
}

void print_report(std::string const& report, bool to_standard_error) {
  std::ostream& out = to_standard_error ? std::cerr : std::cout;
  out << report << std::flush;
  if (!out)
    throw Error(to_standard_error ? "standard error: writing the report failed"
                                  : "standard output: writing the report failed (disk full, or closed?)");
}

// What the exit code means, on standard error, where the report does not say it.
void explain_exit(Result const& result, bool quiet) {
  if (!result.usable()) {
    if (quiet) {
      for (std::string const& problem : report::describe(result.problems, result.network))
        std::cerr << "  - " << problem << "\n";
    }
    std::cerr << fmt::format("leverarm: no usable solution (exit {})", kExitNoSolution)
              << (quiet ? "" : "; see the report above") << "\n";
  } else if (quiet && result.exit_code() == kExitTestFailed) {
    // The report is left out, not the verdict: exit 1 alone would not say what failed.
    std::cerr << (result.set_aside.empty()
                      ? fmt::format(
                            "leverarm: done, but the global test or an outlier test failed (exit {}); "
                            "run without -q for the report\n",
                            kExitTestFailed)
                      : fmt::format("leverarm: done, but observations were set aside as gross errors, or a "
                                    "test failed (exit {}); run without -q for the report\n",
                                    kExitTestFailed));
  }
}

}  // namespace

int run_solve(SolveArgs const& args) {
  // Inputs are read and outputs checked before any work.
  io::InputText const input = io::read_input(args.input);
  Survey survey = io::parse_project(input.text, input.name);
  Outputs const outputs = open_outputs(args.json, args.report, input_files(input, survey));
  if (args.estimator) survey.options.estimator = *parse_estimator(*args.estimator);  // CLI11 checked it
  std::optional<Suggestion> suggestion;
  if (args.suggest && !suggest(args, survey, suggestion)) return kExitNoSolution;
  survey.candidates.reset();
  SolveInProgress solving = args.plan ? start_plan(std::move(survey)) : start_solve(std::move(survey));
  std::string const report = write_reports(solving, outputs, input, suggestion ? &*suggestion : nullptr);
  Result const& result = solving.result();
  if (!args.quiet) print_report(report, outputs.json && outputs.json->standard_output());
  explain_exit(result, args.quiet);
  return result.exit_code();
}

}  // namespace leverarm::app
