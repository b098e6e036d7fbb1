// The seed paper, Simav & Akdogan (2022): its transcription error, its vertical, its data file.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "leverarm/io/read_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/independent_solver.hpp"

namespace leverarm {
namespace {

std::string const kExamples = std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/";

std::string slurp(std::string const& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SeedPaper, BundledAsPrintedCopyIsTheSharedFile) {
  std::string const shared = slurp(std::string(LEVERARM_SHARED_DIR) + "/data/simav2022/project.yaml");
  if (shared.empty()) GTEST_SKIP() << "shared/ is not beside this checkout";
  EXPECT_EQ(slurp(kExamples + "as_printed.yaml"), shared);
}

TEST(SeedPaper, CorrectedFileChangesOnlyL11) {
  Survey const printed = io::read_project(kExamples + "as_printed.yaml");
  Survey const corrected = io::read_project(kExamples + "corrected.yaml");
  ASSERT_EQ(printed.markers.size(), corrected.markers.size());
  for (std::size_t m = 0; m < printed.markers.size(); ++m) {
    Eigen::Vector3d const diff = corrected.markers[m].xyz_m - printed.markers[m].xyz_m;
    if (printed.markers[m].name == "L-11") {
      EXPECT_EQ(diff, Eigen::Vector3d(0.0, 0.0, -0.1820 + 0.0130));
    } else {
      EXPECT_EQ(diff, Eigen::Vector3d::Zero()) << printed.markers[m].name;
    }
  }
  ASSERT_EQ(printed.stations.size(), corrected.stations.size());
  for (std::size_t i = 0; i < printed.stations[0].pointings.size(); ++i) {
    EXPECT_EQ(printed.stations[0].pointings[i].zenith_rad, corrected.stations[0].pointings[i].zenith_rad);
    EXPECT_EQ(printed.stations[0].pointings[i].direction_rad,
              corrected.stations[0].pointings[i].direction_rad);
    EXPECT_EQ(printed.stations[0].pointings[i].distance_m, corrected.stations[0].pointings[i].distance_m);
  }
}

TEST(SeedPaper, OutlierTestExposesTheTranscriptionError) {
  Result const r = solve_survey(io::read_project(kExamples + "as_printed.yaml"));
  ASSERT_TRUE(r.usable());
  std::size_t worst = 0, second = 0;
  for (std::size_t i = 0; i < r.tests.size(); ++i) {
    if (!r.tests[i].w) continue;
    double const w = std::abs(*r.tests[i].w);
    if (w > std::abs(r.tests[worst].w.value_or(0.0))) {
      second = worst;
      worst = i;
    } else if (w > std::abs(r.tests[second].w.value_or(0.0))) {
      second = i;
    }
  }
  auto const& o = r.network.observations()[worst];
  EXPECT_EQ(r.network.points()[o.point].name, "L-11");
  EXPECT_EQ(o.kind, model::ObservationKind::zenith);
  EXPECT_TRUE(r.tests[worst].outlier);
  // It stands out by an order of magnitude: a blunder, not the model's general misfit.
  EXPECT_GT(std::abs(*r.tests[worst].w), 10.0 * std::abs(*r.tests[second].w));
  EXPECT_EQ(r.exit_code(), 1);
}

TEST(SeedPaper, CorrectionBringsSigma0DownByAnOrderOfMagnitude) {
  Survey const printed_survey = io::read_project(kExamples + "as_printed.yaml");
  Survey const corrected_survey = io::read_project(kExamples + "corrected.yaml");
  Result const printed = solve_survey(printed_survey);
  Result const corrected = solve_survey(corrected_survey);
  ASSERT_TRUE(printed.usable() && corrected.usable());
  EXPECT_EQ(corrected.adjustment.dof, 50);
  // σ̂0 against the independent solver's minimum (its vᵀPv / 50); the adjustments converge to
  // 1e-6 m here, which moves vᵀPv by far less than 1e-6 relative.
  for (auto const& [result, survey] :
       {std::pair{&printed, &printed_survey}, std::pair{&corrected, &corrected_survey}}) {
    double const independent = std::sqrt(test::independent_adjustment(*survey).vtpv / 50.0);
    EXPECT_NEAR(*result->sigma0, independent, 1e-6 * independent);
  }
  // The one correction removes almost all of the misfit: σ̂0 falls by more than a factor of 10.
  EXPECT_GT(*printed.sigma0, 10.0 * *corrected.sigma0);
}

// The vertical, by hand: every marker's zenith angle and distance give the station's height,
// z_s = z_m + D·cos(zenith) (z down); the reflector's own zenith then puts it at z_s − D·cos(zenith).
TEST(SeedPaper, VerticalFollowsFromZenithAnglesNotTable4) {
  Survey const survey = io::read_project(kExamples + "corrected.yaml");
  double sum = 0.0;
  int count = 0;
  Pointing reflector;
  for (Pointing const& p : survey.stations[0].pointings) {
    if (p.target == "Reflector") {
      reflector = p;
      continue;
    }
    for (Marker const& m : survey.markers) {
      if (m.name == p.target) sum += m.xyz_m.z() + *p.distance_m * std::cos(*p.zenith_rad), ++count;
    }
  }
  double const station_z = sum / count;
  double const reflector_z = station_z - *reflector.distance_m * std::cos(*reflector.zenith_rad);
  EXPECT_NEAR(station_z, -1.192, 0.001);
  EXPECT_NEAR(reflector_z, -1.592, 0.001);
  Result const r = solve_survey(survey);
  ASSERT_TRUE(r.usable());
  double const adjusted_z = r.network.point_position(r.adjustment.x, *r.network.find_point("Reflector")).z();
  // The adjustment agrees with the hand computation to its own σ_z (~0.2 mm a priori) ...
  EXPECT_NEAR(adjusted_z, reflector_z, 1e-3);
  // ... and Table 4's −1.551 m is 40 mm (≈ 20 σ a posteriori) away: it is not what the data say.
  EXPECT_GT(std::abs(adjusted_z - (-1.551)), 0.035);
}

// docs/validation.md §6.3: with the tilt free, the pitch (a trend along the casing, which spans
// 0.38 m in x) is well determined, the roll (about x; the markers nearly fill one plane facing
// the instrument) is not. Structural facts of the geometry, not numbers copied from a run.
TEST(SeedPaper, FreeTiltDeterminesPitchButHardlyRoll) {
  Survey s = io::read_project(kExamples + "corrected.yaml");
  s.tilt.mode = Tilt::Mode::free;
  Result const r = solve_survey(s);
  ASSERT_TRUE(r.usable());
  Eigen::Matrix2d const Q_tilt = r.adjustment.Q(*r.network.tilt_parameter(), 2);
  double const roll_sd = std::sqrt(Q_tilt(0, 0)), pitch_sd = std::sqrt(Q_tilt(1, 1));
  EXPECT_GT(roll_sd, 3.0 * pitch_sd);
  // The tilt explains a large part of the misfit: the global test statistic falls by half or more.
  Result const level = solve_survey(io::read_project(kExamples + "corrected.yaml"));
  EXPECT_LT(r.adjustment.vtpv, 0.5 * level.adjustment.vtpv);
}

Eigen::Vector3d reflector(Result const& r) {
  return r.network.point_position(r.adjustment.x, *r.network.find_point("Reflector"));
}

Result solve_with(std::string const& file, Estimator estimator) {
  Survey s = io::read_project(kExamples + file);
  s.options.estimator = estimator;
  return solve_survey(s);
}

TEST(SeedPaper, TheTranscriptionErrorIsSetAsideBeforeDataSnooping) {
  Result const r = solve_with("as_printed.yaml", Estimator::snooping);
  ASSERT_TRUE(r.usable());
  // 0.9° at 10 m is gross (Eq. M26a): the screening before snooping sets it aside, alone (L-11's
  // distance and direction go back to snooping's judgement).
  ASSERT_EQ(r.set_aside.size(), 1U);
  auto const& o = r.network.observations()[r.set_aside.front().observation];
  EXPECT_EQ(r.network.points()[o.point].name, "L-11");
  EXPECT_EQ(o.kind, model::ObservationKind::zenith);
  EXPECT_GT(std::abs(r.set_aside.front().w), 1000.0);
  // Removing just that observation lands within 0.6 mm of the corrected file's solution.
  Survey without = io::read_project(kExamples + "as_printed.yaml");
  for (Pointing& p : without.stations[0].pointings) {
    if (p.target == "L-11") p.zenith_rad.reset();
  }
  Result const corrected = solve_survey(io::read_project(kExamples + "corrected.yaml"));
  EXPECT_LT((reflector(solve_survey(without)) - reflector(corrected)).cwiseAbs().maxCoeff(), 0.6e-3);
}

// Robust estimation makes the transcription error irrelevant: on the file as printed, Huber and
// the Danish method weight L-11's zenith angle to (almost) nothing and give the lever arm they
// give on the corrected file, within 1 mm. They do not reproduce the corrected file's *least-
// squares* solution to 2 mm: both also down-weight T-1's and T-2's angles (66–100″ misfits,
// docs/validation.md §6.4), and the Danish result equals least squares without those angles.
TEST(SeedPaper, RobustEstimatorsNeutraliseTheTranscriptionError) {
  for (Estimator e : {Estimator::huber, Estimator::danish}) {
    Result const printed = solve_with("as_printed.yaml", e);
    Result const corrected = solve_with("corrected.yaml", e);
    ASSERT_TRUE(printed.usable() && corrected.usable());
    std::size_t l11_zenith = 0;
    for (std::size_t i = 0; i < printed.network.observations().size(); ++i) {
      auto const& o = printed.network.observations()[i];
      if (printed.network.points()[o.point].name == "L-11" && o.kind == model::ObservationKind::zenith)
        l11_zenith = i;
    }
    // Huber's weight k·s/|ū| never reaches 0 (here ≈ 0.012); the Danish weight falls exponentially.
    double const bound = e == Estimator::huber ? 0.02 : 1e-3;
    EXPECT_LT(printed.adjustment.factor[static_cast<Eigen::Index>(l11_zenith)], bound) << name(e);
    EXPECT_TRUE(printed.tests[l11_zenith].outlier) << name(e);  // flagged, not just down-weighted
    EXPECT_LT((reflector(printed) - reflector(corrected)).cwiseAbs().maxCoeff(), 1e-3) << name(e);
  }
  Survey no_t = io::read_project(kExamples + "corrected.yaml");
  for (Pointing& p : no_t.stations[0].pointings) {
    if (p.target == "T-1" || p.target == "T-2") p.direction_rad.reset(), p.zenith_rad.reset();
  }
  EXPECT_LT((reflector(solve_with("as_printed.yaml", Estimator::danish)) - reflector(solve_survey(no_t)))
                .cwiseAbs()
                .maxCoeff(),
            1e-3);
}

}  // namespace
}  // namespace leverarm
