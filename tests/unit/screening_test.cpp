// The screening for swapped values (Eq. M26a): a row whose distance and direction are swapped is
// set aside and the rest adjusted, under least squares and before snooping.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "leverarm/io/read_project.hpp"
#include "leverarm/solve_survey.hpp"

namespace leverarm {
namespace {

// One row with its distance and direction swapped: without the screening every estimator ends
// in exit 3. The screening (Eq. M26a) sets those two values aside, takes the zenith angle back,
// and the solution equals the least-squares adjustment of the survey without those two values.
TEST(Hardening, ASwappedDistanceAndDirectionIsSetAsideAndTheRestAdjusted) {
  std::string const path = std::string(LEVERARM_SOURCE_DIR) +
                           "/tests/regress/2026-12-22-distance-and-direction-swapped-lsq.exit1.yaml";
  Survey const survey = io::read_project(path);
  Result const r = solve_survey(survey);
  ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
  EXPECT_EQ(r.exit_code(), 1);  // set aside under least squares: the survey fails
  ASSERT_EQ(r.set_aside.size(), 2U);
  auto const& first = r.network.observations()[r.set_aside[0].observation];
  auto const& second = r.network.observations()[r.set_aside[1].observation];
  EXPECT_EQ(first.kind, model::ObservationKind::distance);
  EXPECT_EQ(second.kind, model::ObservationKind::direction);
  EXPECT_EQ(first.where.line, second.where.line);
  EXPECT_EQ(r.network.points()[first.point].name, "M5");
  // The distance was read as 144.136 m for 6.749 m: off by +137.39 m, to its sd (1 mm).
  EXPECT_NEAR(r.set_aside[0].estimate, 144.13589 - 6.7491, 0.01);
  // The same survey with those two values dropped by hand, adjusted without any screening.
  Survey without = survey;
  for (leverarm::Setup& st : without.stations)
    for (Pointing& p : st.pointings)
      if (st.name == "TS1" && p.target == "M5") p.distance_m.reset(), p.direction_rad.reset();
  Result const reference = solve_survey(without);
  ASSERT_TRUE(reference.usable());
  EXPECT_TRUE(reference.set_aside.empty());
  // Two adjustments of the same rows from different starts: equal to their convergence (1e-6 m
  // on the last step, quadratic convergence leaves far less).
  constexpr double kSameSolution_m = 1e-8;
  ASSERT_EQ(r.sensors.size(), reference.sensors.size());
  for (std::size_t k = 0; k < r.sensors.size(); ++k)
    EXPECT_LT((r.sensors[k].lever_arm_imu_m - reference.sensors[k].lever_arm_imu_m).norm(), kSameSolution_m)
        << r.sensors[k].name;
  EXPECT_EQ(r.adjustment.dof, reference.adjustment.dof);
}

// A swapped row to a target seen from two stations: snooping alone takes out the good rows around
// it and keeps the gross one, GNSS2 100 m off with exit 0. The screening before
// snooping scores the two placements (Eq. M26a) and sets the swapped values aside.
TEST(Hardening, ASwappedRowToATargetSeenFromTwoStationsIsSetAsideBeforeSnooping) {
  Result const r = solve_survey(io::read_project(
      std::string(LEVERARM_SOURCE_DIR) +
      "/tests/regress/2026-12-22-swapped-row-to-a-target-seen-from-two-stations.exit0.yaml"));
  ASSERT_TRUE(r.usable());
  ASSERT_EQ(r.set_aside.size(), 2U);
  for (SetAsideRow const& row : r.set_aside)
    EXPECT_EQ(r.network.points()[r.network.observations()[row.observation].point].name, "ANT2");
  // The truth the file was simulated from (1 mm, 1″ noise): within 1 mm.
  Eigen::Vector3d const truth(0.6241792356187514, 0.5249484616253439, -2.3165194569568333);
  auto const gnss2 =
      std::find_if(r.sensors.begin(), r.sensors.end(), [](auto const& s) { return s.name == "GNSS2"; });
  ASSERT_NE(gnss2, r.sensors.end());
  EXPECT_LT((gnss2->lever_arm_imu_m - truth).norm(), 1e-3);
}

}  // namespace
}  // namespace leverarm
