// `leverarm plan --suggest` (Eq. M56): candidates ranked by the plan of each, checked against
// plans built here by hand from the same geometry, and against a hand-placed station.
#include "leverarm/suggest.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "leverarm/core/error.hpp"
#include "leverarm/io/read_project.hpp"

namespace leverarm {
namespace {

Survey car() {
  return io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/plan/car_suggest.yaml");
}

// The worst a priori sd of any lever arm, computed here from a plan's covariances.
double worst_sd(Result const& plan) {
  double worst = 0.0;
  for (SensorResult const& s : plan.sensors)
    worst = std::max(worst, std::sqrt(s.cov_apriori_imu.diagonal().maxCoeff()));
  return worst;
}

// The test's own visibility rule (docs/format.md, "Candidates"): at least min_sight away, and
// within max_incidence of the face normal where one is given.
bool visible(Survey const& s, Eigen::Vector3d const& station, std::string const& name,
             Eigen::Vector3d const& xyz) {
  Eigen::Vector3d const d = station - xyz;
  if (d.norm() < s.candidates->min_sight_m) return false;
  for (auto const& n : s.candidates->normals) {
    if (n.point == name) return std::acos(n.direction.dot(d) / d.norm()) <= s.candidates->max_incidence_rad;
  }
  return true;
}

TEST(Suggest, EachCandidateIsRankedByItsOwnPlan) {
  Survey const survey = car();
  Suggestion const sug = suggest_stations(survey);
  ASSERT_EQ(sug.candidates.size(), 16U);  // the ring's count
  ASSERT_FALSE(sug.ranking.empty());
  for (CandidateResult const& c : sug.candidates) {
    // The same set-up written by hand: a planning row to every point it can see.
    Survey s = survey;
    s.candidates.reset();
    leverarm::Setup setup;
    setup.name = c.name;
    setup.approx_m = c.xyz_m;
    std::size_t seen = 0;
    for (Marker const& m : survey.markers) {
      if (!visible(survey, c.xyz_m, m.name, m.xyz_m)) continue;
      Pointing p;
      p.target = m.name;
      setup.pointings.push_back(p);
      ++seen;
    }
    EXPECT_EQ(seen, c.markers_seen.size()) << c.name;
    for (Target const& t : survey.targets) {
      Pointing p;
      p.target = t.name;
      setup.pointings.push_back(p);
    }
    s.stations = {setup};
    Result const plan = plan_survey(s);
    ASSERT_EQ(plan.usable(), c.quality.usable) << c.name;
    if (!plan.usable()) continue;
    // The same computation on the same numbers: equal to rounding.
    EXPECT_NEAR(c.quality.worst_sd_m, worst_sd(plan), 1e-12) << c.name;
  }
  for (std::size_t r = 1; r < sug.ranking.size(); ++r)
    EXPECT_LE(sug.candidates[sug.ranking[r - 1]].quality.worst_sd_m,
              sug.candidates[sug.ranking[r]].quality.worst_sd_m);
}

TEST(Suggest, BestCandidateIsNoWorseThanTheHandPlacedStation) {
  Suggestion const sug = suggest_stations(car());
  ASSERT_TRUE(sug.file_stations.has_value());
  ASSERT_TRUE(sug.file_stations->usable);
  EXPECT_LE(sug.candidates[sug.ranking.front()].quality.worst_sd_m, sug.file_stations->worst_sd_m);
}

TEST(Suggest, SecondStationAndSecondFaceHelpTheBest) {
  Suggestion const sug = suggest_stations(car());
  PlannedQuality const& best = sug.candidates[sug.ranking.front()].quality;
  ASSERT_GT(best.uncontrolled, 0);  // the targets, seen once from one station
  for (Gain const& g : sug.gains) {
    ASSERT_TRUE(g.after.usable) << g.change;
    // More observations never make a least-squares sd worse.
    EXPECT_LE(g.after.worst_sd_m, best.worst_sd_m * (1.0 + 1e-12)) << g.change;
    if (g.change != "one more marker") {
      EXPECT_EQ(g.after.uncontrolled, 0) << g.change;  // each target is checked now
    }
  }
  EXPECT_TRUE(std::any_of(sug.gains.begin(), sug.gains.end(),
                          [](Gain const& g) { return g.change == "second face"; }));
}

// "One more marker" ranks the hidden markers by a rank-3 update of the best set-up's plan (Eq.
// M56a): here each is planned whole instead, and the best of those must be the one suggested,
// with the same worst sd.
TEST(Suggest, OneMoreMarkerIsTheBestOfEachHiddenMarkerPlannedWhole) {
  Survey const survey = car();
  Suggestion const sug = suggest_stations(survey);
  ASSERT_TRUE(sug.best_survey.has_value());
  auto const gain = std::find_if(sug.gains.begin(), sug.gains.end(),
                                 [](Gain const& g) { return g.change == "one more marker"; });
  ASSERT_NE(gain, sug.gains.end());
  leverarm::Setup const& best = sug.best_survey->stations.front();
  double smallest = 0.0;
  std::string argmin;
  int hidden = 0;
  for (Marker const& m : survey.markers) {
    if (std::any_of(best.pointings.begin(), best.pointings.end(),
                    [&](Pointing const& p) { return p.target == m.name; }))
      continue;
    ++hidden;
    Survey s = *sug.best_survey;
    Pointing p;
    p.target = m.name;
    s.stations.front().pointings.push_back(p);
    Result const plan = plan_survey(s);
    ASSERT_TRUE(plan.usable()) << m.name;
    double const sd = worst_sd(plan);
    if (argmin.empty() || sd < smallest) smallest = sd, argmin = m.name;
  }
  ASSERT_GT(hidden, 1);
  EXPECT_EQ(gain->what, argmin);
  // The same figure by two computations (an update, a whole plan): equal to rounding.
  EXPECT_NEAR(gain->after.worst_sd_m, smallest, 1e-12);
}

TEST(Suggest, ExplicitListsAndErrorsNameTheLine) {
  std::string const base =
      "format: leverarm/1\nangle_unit: deg\ninstrument: {distance_mm: 1, direction_arcsec: 1, zenith_arcsec: "
      "1}\n"
      "markers:\n  A: [0, 0, 0]\n  B: [0.3, 0, 0]\n  C: [0, 0.3, 0]\ntargets:\n  T: [0.2, 0.2, -0.5]\n";
  Survey const s =
      io::parse_project(base + "candidates:\n  at:\n    P: {xyz: [3, 1, -1], sees: [A, B, T]}\n", "x.yaml");
  Suggestion const sug = suggest_stations(s);
  ASSERT_EQ(sug.candidates.size(), 1U);
  EXPECT_EQ(sug.candidates[0].markers_seen, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(sug.candidates[0].targets_seen, (std::vector<std::string>{"T"}));
  // A grid of 5 × 5 around the casing, its middle 3 × 3 kept out (the vehicle): 16 positions,
  // named by their place in the full grid.
  Survey const g = io::parse_project(base +
                                         "candidates:\n  grid: {x: [-2, 2], y: [-2, 2], spacing: 1, z: -1}\n "
                                         " keep_out: {x: [-1.5, 1.5], y: [-1.5, 1.5]}\n",
                                     "g.yaml");
  ASSERT_EQ(g.candidates->positions.size(), 16U);
  EXPECT_EQ(g.candidates->positions[5].name, "G006");
  EXPECT_EQ(g.candidates->positions[6].name, "G010");
  auto message = [&](std::string const& tail) {
    try {
      static_cast<void>(io::parse_project(base + tail, "x.yaml"));
    } catch (InputError const& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("candidates:\n  ring: {count: 8, z: -1}\n").find("x.yaml:11"), std::string::npos);
  EXPECT_NE(
      message("candidates:\n  ring: {radius: 3, z: -1}\n  normals:\n    D: [1, 0, 0]\n").find("did you mean"),
      std::string::npos);
  EXPECT_NE(message("candidates:\n  at:\n    P: {xyz: [3, 1, -1], sees: [A, X]}\n").find("unknown point 'X'"),
            std::string::npos);
  EXPECT_NE(message("candidates: {}\n").find("no position"), std::string::npos);
  // Coordinates held to 10 000 km, and named positions to 2 500, as a grid (issue 26, item 16).
  std::string e = message("candidates:\n  grid: {x: [-1e300, 1e300], y: [0, 1], spacing: 1, z: -1}\n");
  EXPECT_NE(e.find("candidates grid x: a coordinate beyond 10 000 km"), std::string::npos) << e;
  e = message("candidates:\n  ring: {radius: 3, z: -1, centre: [1e12, 0]}\n");
  EXPECT_NE(e.find("candidates ring centre x: a coordinate beyond 10 000 km"), std::string::npos) << e;
  e = message("candidates:\n  ring: {radius: 3, z: 1e9}\n");
  EXPECT_NE(e.find("candidates ring z: a coordinate beyond"), std::string::npos) << e;
  std::string many = "candidates:\n  at:\n";
  for (int k = 0; k < 2501; ++k) many += fmt::format("    P{}: [{}, 3, -1]\n", k, 3 + k * 0.01);
  e = message(many);
  EXPECT_NE(e.find("candidates at: 2501 positions; at most 2500"), std::string::npos) << e;
}

}  // namespace
}  // namespace leverarm
