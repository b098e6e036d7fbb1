#pragma once
/// @file
/// The result as JSON, `format: leverarm-result/1` (FORMAT.md). Lengths in metres; angles in the
/// project's angle_unit; residuals in the sense of the value as read (face two included). Every
/// field of the schema is written; fields beyond it (program, snooping, robust, variance
/// components, confidence regions, per-row details) extend it without changing its meaning.
/// Written by RapidJSON's streaming writer (no document is built: docs/performance.md); numbers
/// as the shortest text that reads back to the same double, non-finite numbers as null.

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "leverarm/report/model.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/suggest.hpp"

namespace leverarm::report {

/// The JSON text, indented by 2, with a final newline.
[[nodiscard]] std::string result_to_json(Result const& result);
/// `leverarm simulate`'s JSON (FORMAT.md): the truth's plan JSON with, per sensor, `coverage_95`,
/// `bias`, `sd_empirical`, and at the top `trials`, `seed`, `sigma0_quantiles`.
[[nodiscard]] std::string simulation_to_json(SimulationResult const& simulation);
/// Receives text in order, one piece at a time.
using TextSink = std::function<void(std::string_view)>;
/// The text of result_to_json, handed to `sink` in pieces of 64 KiB as it is formed: a large
/// survey's JSON (48 MB at 500 stations) is never held whole. With `suggestion`, `leverarm plan
/// --suggest`'s JSON: the plan JSON of the model's result (the file's stations, or the best
/// candidate's when the file has none) with `suggest` (docs/format.md).
/// Written in two parts: write_solution() needs only what a SolveInProgress's result has when it
/// is handed over (the residuals are most of the text), write_diagnostics() the variance
/// components and the findings, so it follows SolveInProgress::complete(). The model and the
/// sink must outlive the writer.
class ResultJsonWriter {
 public:
  ResultJsonWriter(ReportModel const& model, Suggestion const* suggestion, TextSink const& sink);
  ResultJsonWriter(ResultJsonWriter const&) = delete;
  ResultJsonWriter& operator=(ResultJsonWriter const&) = delete;
  ~ResultJsonWriter();
  /// Everything up to the residuals, snooping, set-aside rows, suspects and robust estimation;
  /// without a usable solution, the whole text but its last piece.
  void write_solution();
  /// The variance components, warnings, findings and suggestion; hands over the last piece.
  void write_diagnostics();

  class Impl;  ///< the writer's state (result_json.cpp)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace leverarm::report
