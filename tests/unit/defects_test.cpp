// Geometry defects are outcomes (exit 3) naming what is undetermined in plain words, found from
// the rank of the normal matrix (docs/method.md Eq. M19), not from counts.
#include <gtest/gtest.h>

#include "leverarm/report/findings.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

std::string all_problems(Result const& r) {
  std::string text;
  for (auto const& p : report::describe(r.problems, r.network)) text += p + "\n";
  return text;
}

void expect_defect(Survey const& survey, std::string const& expected) {
  Result const r = solve_survey(survey);
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::rank_deficient);
  EXPECT_NE(all_problems(r).find(expected), std::string::npos) << "expected: " << expected << "\ngot:\n"
                                                               << all_problems(r);
}

test::SyntheticSurvey base(std::uint32_t seed, int stations = 1) {
  test::SyntheticOptions opt;
  opt.seed = seed;
  opt.stations = stations;
  opt.approximations = false;
  return test::make_synthetic_survey(opt);
}

TEST(Defects, TargetWithTooFewObservations) {
  test::SyntheticSurvey syn = base(41);
  for (Pointing& p : syn.survey.stations[0].pointings) {
    if (p.target == "S1") p.distance_m.reset(), p.zenith_rad.reset();
  }
  expect_defect(syn.survey, "point S1: its position is not determined");
  expect_defect(syn.survey,
                "is not determined: it has 1 direction, 0 zenith angles and 0 distances from 1 station");
}

TEST(Defects, StationThatSeesOneMarker) {
  test::SyntheticSurvey syn = base(42, 2);
  auto& rows = syn.survey.stations[1].pointings;
  rows.erase(rows.begin() + 1, rows.end());  // TS2 keeps marker M1 only: it can turn about it
  expect_defect(syn.survey, "station TS2: its");
  expect_defect(syn.survey, "not determined: it sees one marker");
}

TEST(Defects, CoincidentMarkers) {
  test::SyntheticSurvey syn = base(43);
  // The station sees M1 and M2 only, and the drawing gives them the same coordinates.
  syn.survey.markers[1].xyz_m = syn.survey.markers[0].xyz_m;
  auto& rows = syn.survey.stations[0].pointings;
  rows.erase(rows.begin() + 2, rows.end() - 1);
  rows[1] = rows[0];
  rows[1].target = "M2";
  expect_defect(syn.survey, "station TS1: its");
  expect_defect(syn.survey, "(or several at the same place)");
}

TEST(Defects, StationThatSeesNoMarker) {
  test::SyntheticSurvey syn = base(44, 2);
  auto& rows = syn.survey.stations[1].pointings;
  rows.erase(rows.begin(), rows.end() - 1);  // TS2 sees only the sensor
  expect_defect(syn.survey, "station TS2: its position");
  expect_defect(syn.survey, "it sees no marker with a direction");
}

TEST(Defects, FreeTiltWithMarkersInOneLine) {
  test::SyntheticOptions opt;
  opt.seed = 45;
  opt.tilt = Tilt::Mode::free;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  // Every marker on the x axis: a roll about x changes no observation.
  syn.survey.markers.resize(4);
  for (std::size_t m = 0; m < 4; ++m) {
    syn.survey.markers[m].xyz_m = Eigen::Vector3d(-0.3 + 0.2 * static_cast<double>(m), 0.0, 0.0);
  }
  auto& rows = syn.survey.stations[0].pointings;
  std::vector<Pointing> kept;
  for (Pointing const& p : rows) {
    if (p.target == "S1") {
      kept.push_back(p);
      continue;
    }
    for (std::size_t m = 0; m < 4; ++m) {
      if (p.target != syn.survey.markers[m].name) continue;
      Eigen::Vector3d const polar = test::exact_polar(MarkerFrame::FRD, 0.0, 0.0, syn.station_truth[0],
                                                      syn.orientation_truth[0], syn.survey.markers[m].xyz_m);
      Pointing q = p;
      q.distance_m = polar[0], q.direction_rad = polar[1], q.zenith_rad = polar[2];
      kept.push_back(q);
    }
  }
  rows = kept;
  expect_defect(syn.survey, "tilt: the marker frame's roll is not determined by the markers");
}

}  // namespace
}  // namespace leverarm
