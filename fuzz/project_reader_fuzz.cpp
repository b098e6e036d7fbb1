// libFuzzer target: the project-file reader, and the whole job on what it accepts.
// Any input must end in a refusal (InputError / Error: exit 2) or a result; an InternalError, any
// other exception, a crash, a sanitizer report, a leak or a hang is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include "leverarm/core/error.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/report/result_json.hpp"
#include "leverarm/report/text_report.hpp"
#include "leverarm/solve_survey.hpp"

namespace {
// Surveys larger than this are read but not solved: the fuzzer's time goes to the reader's paths,
// and the solver's scaling is the benchmarks' business.
constexpr std::size_t kMaxRowsSolved = 60;
// Likewise the Gauss-Newton iterations a file may ask for (up to 10 000) are held to the default:
// a survey that does not converge would spend them all, several milliseconds each here.
constexpr int kMaxIterationsSolved = 50;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(std::uint8_t const* data, std::size_t size) {
  std::string const text(reinterpret_cast<char const*>(data), size);
  leverarm::Survey survey;
  try {
    survey = leverarm::io::parse_project(text, "fuzz.yaml");
  } catch (leverarm::InternalError const&) {
    throw;
  } catch (leverarm::Error const&) {
    return 0;  // refused with a message: exit 2
  }
  std::size_t rows = 0;
  for (auto const& station : survey.stations) rows += station.pointings.size();
  if (rows > kMaxRowsSolved) return 0;
  survey.options.max_iterations = std::min(survey.options.max_iterations, kMaxIterationsSolved);
  try {
    leverarm::Result const result = leverarm::solve_survey(std::move(survey));
    (void)leverarm::report::text_report(result);
    (void)leverarm::report::result_to_json(result);
  } catch (leverarm::InternalError const&) {
    throw;
  } catch (leverarm::Error const&) {
    return 0;
  }
  return 0;
}
