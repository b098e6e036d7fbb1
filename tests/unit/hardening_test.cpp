// Issue 8: what cannot be trusted is refused at the reader, with the key's file:line:column and
// the accepted range or the fix; names and text are checked; nothing crashes or says exit 4.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "leverarm/core/limits.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/report/text_report.hpp"
#include "leverarm/solve_survey.hpp"
#include "solve/normal_equations.hpp"
#include "support/synthetic_network.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Lines 1–20; every case below edits one of them.
std::string const kBase = R"(format: leverarm/1
angle_unit: deg
instrument: {distance_mm: 1, direction_arcsec: 1, zenith_arcsec: 1}
markers:
  A: [0, 0, 0]
  B: {xyz: [1, 0, 0], sigma_mm: 0.5}
  C: [0, 1, 0]
targets:
  R: ~
stations:
  - name: S1
    approx: [0, -10, -1]
    observations:
      - [A, 10.0, 0.0, 95.0]
      - [B, 10.05, 5.7, 95.0]
      - {target: R, distance: 10.2, direction: 3.0, zenith: 80.0, prism_constant_mm: -17.5}
      - [C, 11.0, 0.1, 95.0]
tilt: {roll: 0.1, pitch: -0.2, sigma: 0.01}
imu: {rpy: [0, 0, 180]}
options: {alpha: 0.001, power: 0.8}
)";

struct Refusal {
  int line = 0;
  std::string message;
};

// Replaces `from` by `to` in kBase and returns where and why the reader refused it.
Refusal refusal(std::string const& from, std::string const& to) {
  std::string text = kBase;
  auto const at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  try {
    (void)io::parse_project(text, "edge.yaml");
  } catch (InputError const& e) {
    EXPECT_EQ(e.where().file.str(), "edge.yaml");
    return {e.where().line, e.message()};
  }
  ADD_FAILURE() << "accepted: " << to;
  return {};
}

TEST(Hardening, TheBaseFileIsAccepted) { EXPECT_NO_THROW((void)io::parse_project(kBase, "edge.yaml")); }

TEST(Hardening, EveryNumberIsRangeCheckedWhereItIs) {
  struct Case {
    std::string from, to;
    int line;
    std::string words;
  };
  std::vector<Case> const cases = {
      {"alpha: 0.001", "alpha: 1e-17", 20,
       "options alpha: 1e-17 is outside the accepted range: from 1e-09 to 0.5"},
      {"alpha: 0.001", "alpha: 1e-300", 20, "options alpha: 1e-300 is outside"},
      {"power: 0.8", "power: 0.0005", 20, "options power 0.0005 must exceed alpha 0.001"},
      {"distance_mm: 1,", "distance_mm: 1e-300,", 3,
       "instrument.distance_mm: 1e-300 is outside the accepted range: 0, or from 0.001 to 1000 mm"},
      {"direction_arcsec: 1,", "direction_arcsec: 1e300,", 3,
       "instrument.direction_arcsec: 1e300 is outside"},
      {"sigma_mm: 0.5", "sigma_mm: 1e300", 6, "marker B sigma_mm: 1e300 is outside"},
      {"sigma: 0.01", "sigma: 1e-300", 18, "tilt sigma: 1e-300 is outside"},
      {"roll: 0.1", "roll: 120", 18, "tilt roll: 120 is outside the accepted range: from -90 to 90 deg"},
      {"rpy: [0, 0, 180]", "rpy: [0, 0, 1e20]", 19,
       "imu rpy: 1e20 is outside the accepted range: from -720 to 720 deg"},
      // A denormal is a number, and too small for a standard deviation.
      {"prism_constant_mm: -17.5}", "prism_constant_mm: -17.5, sigma_distance_mm: 1e-310}", 16,
       "sigma_distance_mm: 1e-310 is outside the accepted range: from 0.001 to 1000 mm"},
      {"prism_constant_mm: -17.5}", "prism_constant_mm: -17.5, sigma_distance_mm: 1e400}", 16,
       "sigma_distance_mm: 1e400 is too large to be a number here"},
      {"prism_constant_mm: -17.5", "prism_constant_mm: -7000", 16, "prism_constant_mm: -7000 is outside"},
      // A constant that makes the distance negative (was a crash once: a dangling reference).
      {"distance: 10.2,", "distance: 0.01,", 16,
       "prism constant -17.5 mm makes the distance 0.01 m negative"},
      {"distance: 10.2, ", "", 16, "`prism_constant_mm` is given but the row has no `distance`"},
      {"prism_constant_mm: -17.5}", "sigma_zenith_arcsec: 2}", -1, ""},  // accepted: the row has a zenith
  };
  for (Case const& c : cases) {
    if (c.line < 0) {
      std::string text = kBase;
      text.replace(text.find(c.from), c.from.size(), c.to);
      EXPECT_NO_THROW((void)io::parse_project(text, "edge.yaml")) << c.to;
      continue;
    }
    Refusal const r = refusal(c.from, c.to);
    EXPECT_EQ(r.line, c.line) << c.to << ": " << r.message;
    EXPECT_NE(r.message.find(c.words), std::string::npos) << c.to << ": " << r.message;
  }
}

TEST(Hardening, NamesAreCheckedAndEchoedSafely) {
  Refusal const line_break = refusal("  R: ~", "  \"R\\nFAKE: all tests passed\": ~");
  EXPECT_EQ(line_break.line, 9);
  EXPECT_NE(line_break.message.find("target name 'R\\nFAKE: all tests passed' holds a control character"),
            std::string::npos)
      << line_break.message;
  EXPECT_EQ(line_break.message.find('\n'), std::string::npos);
  std::string const huge(100000, 'Q');
  Refusal const long_name = refusal("[C, 11.0", "[" + huge + ", 11.0");
  EXPECT_EQ(long_name.line, 17);
  EXPECT_NE(long_name.message.find("is 100000 characters long; names have at most 100"), std::string::npos);
  EXPECT_LT(long_name.message.size(), 300u) << "the name is cut in the message";
}

TEST(Hardening, DuplicatesAreNamedWithTheRightWords) {
  EXPECT_NE(refusal("  R: ~", "  R: ~\n  R: ~").message.find("target 'R' is defined twice (first at line 9)"),
            std::string::npos);
  EXPECT_NE(refusal("  R: ~", "  R: ~\n  A: ~").message.find("'A' is both a marker and a target"),
            std::string::npos);
  std::string const sensors = "sensors:\n  GNSS: {point: R}\n  GNSS: {point: A}\n";
  Refusal const twice = refusal("options:", sensors + "options:");
  EXPECT_EQ(twice.line, 22);
  EXPECT_NE(twice.message.find("sensor 'GNSS' is defined twice (first at line 21)"), std::string::npos)
      << twice.message;
  EXPECT_NE(refusal("options:", "---\noptions:").message.find("a second YAML document"), std::string::npos);
}

TEST(Hardening, TextAndSyntaxMessagesSayWhatIsInTheFile) {
  Refusal const tab = refusal("  C: [0, 1, 0]", "\tC: [0, 1, 0]");
  EXPECT_EQ(tab.line, 7);
  EXPECT_NE(tab.message.find("a tab indents this line"), std::string::npos) << tab.message;
  Refusal const latin1 = refusal("  C: [0, 1, 0]", "  C\xB0: [0, 1, 0]");
  EXPECT_EQ(latin1.line, 7);
  EXPECT_NE(latin1.message.find("byte 0xB0 is not UTF-8 text"), std::string::npos) << latin1.message;
  Refusal const gradian = refusal("angle_unit: deg", "angle_unit: gradiens");
  EXPECT_NE(gradian.message.find("not deg, gon (grad) or rad"), std::string::npos) << gradian.message;
  Refusal const empty = refusal("angle_unit: deg", "angle_unit:");
  EXPECT_EQ(empty.line, 2);
  EXPECT_NE(empty.message.find("got nothing"), std::string::npos) << empty.message;
}

TEST(Hardening, PerStationInstrumentNeedsNoTopLevelOne) {
  std::string const top = "instrument: {distance_mm: 1, direction_arcsec: 1, zenith_arcsec: 1}\n";
  std::string text = kBase;
  text.erase(text.find(top), top.size());
  text.insert(text.find("    approx:"), "    " + top);
  Survey const s = io::parse_project(text, "edge.yaml");
  EXPECT_FALSE(s.instrument.distance_m.has_value());
  EXPECT_TRUE(s.stations[0].accuracy.distance_m.has_value());
  EXPECT_TRUE(solve_survey(s).usable());
}

TEST(Hardening, MarkersOnAVerticalLineAreNamedSo) {
  std::string const text = R"(format: leverarm/1
angle_unit: deg
instrument: {distance_mm: 1, direction_arcsec: 1, zenith_arcsec: 1}
markers:
  A: [0, 0, 0]
  B: [0, 0, -0.5]
  C: [0, 0, -1.0]
targets:
  T: ~
stations:
  - name: S
    observations:
      - [A, 5.0, 10, 90]
      - [B, 5.02, 10, 84.3]
      - [C, 5.1, 10, 78.7]
      - [T, 5.5, 20, 80]
)";
  Result const r = solve_survey(io::parse_project(text, "vertical.yaml"));
  ASSERT_FALSE(r.usable());
  EXPECT_EQ(r.exit_code(), 3);
  std::string all;
  for (std::string const& line : report::describe(r.problems, r.network)) all += line + "\n";
  EXPECT_NE(all.find("its markers lie on one vertical line, and the station can turn about it"),
            std::string::npos)
      << all;
}

TEST(Text, Utf8ControlCharactersAndCutting) {
  EXPECT_FALSE(invalid_utf8("plain, é, µ, ° and 漢字").has_value());
  EXPECT_EQ(invalid_utf8("ab\xE9"), 2u);            // Latin-1
  EXPECT_EQ(invalid_utf8("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(invalid_utf8("x\xED\xA0\x80"), 1u);     // a surrogate
  EXPECT_EQ(invalid_utf8("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(control_character("a\tb", true), std::nullopt);
  EXPECT_EQ(control_character("a\tb", false), 1u);
  EXPECT_EQ(control_character("a\xC2\x85", false), 1u);  // U+0085, next line
  EXPECT_EQ(printable("a\nb\x1b[31m"), "a\\nb\\x1B[31m");
  EXPECT_EQ(printable("\xFFok"), "\\xFFok");
  EXPECT_EQ(printable(std::string(100, 'x'), 10), "xxxxxxxxxx… (100 bytes in all)");
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

TEST(Hardening, AReducedSystemBeyondTheMemoryLimitIsRefusedBeforeNumerics) {
  // 1 500 stations that all share points: a dense reduced system of order 6 000, 1.4 GB at its
  // peak (it took 135 s and 1.5 GB before this limit).
  test::NetworkSize size;
  size.stations = 1500;
  size.fixed = 200;
  size.unknown = 100;
  size.k = 4;
  size.m = 20;
  size.side_m = 100.0;
  Result const r = solve_survey(test::make_synthetic_network(size));
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::too_large);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_EQ(r.problems[0].kind, FindingKind::too_large);
  EXPECT_NE(r.problems[0].message.find("reduced system of 6000 unknowns"), std::string::npos)
      << r.problems[0].message;
  EXPECT_NE(r.problems[0].message.find("more than leverarm's limit of 1 GB"), std::string::npos);
}

// One row with its distance and direction swapped (issue 26, item 17): it drove every estimator
// to exit 3. The screening (Eq. M26a) sets those two values aside, takes the zenith angle back,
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

// A swapped row to a target seen from two stations (a new-user trial): snooping took out the good
// rows around it and kept the gross one, GNSS2 100 m off with exit 0. The screening before
// snooping scores the two placements (Eq. M26a) and sets the swapped values aside.
TEST(Hardening, ASwappedRowToATargetSeenFromTwoStationsIsSetAsideBeforeSnooping) {
  Result const r = solve_survey(io::read_project(
      std::string(LEVERARM_SOURCE_DIR) +
      "/tests/regress/2026-12-22-swapped-row-to-a-target-seen-from-two-stations.exit1.yaml"));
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

// A failed adjustment's reason is printed once: the headline, not again as a problem below it.
TEST(Hardening, ANotConvergedMessageIsPrintedOnce) {
  std::string text = kBase;
  text.replace(text.find("options: {alpha: 0.001, power: 0.8}"), 35, "options: {max_iterations: 1}");
  Result const r = solve_survey(io::parse_project(text, "once.yaml"));
  ASSERT_EQ(r.exit_code(), 3);
  std::string const report = report::failure_report(r);
  std::string const message = r.adjustment.summary.message;
  ASSERT_NE(report.find(message), std::string::npos) << report;
  EXPECT_EQ(report.find(message, report.find(message) + 1), std::string::npos) << report;
}

// 5 000 stations sharing one target (issue 26, item 4): the target's elimination couples every
// station to every other, 12.5 million couplings. The count of one clique already exceeds the
// limit, so the refusal comes before the couplings are stored or ordered (it took 9.7 s and
// 1.56 GB, or bad_alloc, when they were).
TEST(Hardening, StationsAllSharingOneTargetAreRefusedByCountingTheClique) {
  test::NetworkSize size;
  size.stations = 5000;
  size.fixed = 12;
  size.unknown = 1;
  size.k = 4;
  size.m = 1;
  size.side_m = 30.0;
  model::Network const net = model::Network::from_survey(test::make_synthetic_network(size));
  solve::Elimination const e = solve::Elimination::of(net);
  EXPECT_EQ(e.reduced_dim, 20000u);
  // The refusal's pattern: dense, nothing ordered, and over the limit.
  EXPECT_FALSE(e.pattern->sparse);
  EXPECT_TRUE(e.pattern->position.empty());
  EXPECT_EQ(e.pattern->sparse_flops, 0.0);  // never ordered
  EXPECT_GT(solve::reduced_bytes(*e.pattern), solve::kMaxReducedBytes);
  Result const r = solve_survey(test::make_synthetic_network(size));
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::too_large);
}

// A survey beyond limits::kMaxObservations is refused where the count passes it, before the
// model is built: 10 000 stations of 13 pointings (390 000 observations) took 3.8 s and 640 MB.
TEST(Hardening, ASurveyBeyondTheObservationLimitIsRefusedAtTheRowThatPassesIt) {
  Survey s = io::parse_project(kBase, "big.yaml");
  Pointing const row = s.stations[0].pointings[0];  // three values
  // 3 values per row, plus the tilt's 2 and marker B's 3: the row that passes the limit.
  std::size_t const rows = (limits::kMaxObservations - 5) / 3 + 1;
  s.stations[0].pointings.assign(rows, row);
  s.stations[0].pointings.back().where.line = 99;
  try {
    (void)model::Network::from_survey(s);
    ADD_FAILURE() << "accepted " << rows << " rows";
  } catch (InputError const& e) {
    EXPECT_EQ(e.where().line, 99);
    EXPECT_NE(e.message().find("more than 200000 observations"), std::string::npos) << e.message();
  }
  s.stations[0].pointings.pop_back();  // at the limit exactly: accepted
  EXPECT_NO_THROW((void)model::Network::from_survey(s));
}
}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

// Issue 10's unit traps: `grad` is gon, and instruments graduated in gon give mgon.
TEST(Hardening, GradIsGonAndMilligonKeysAreArcsecondsTimes324) {
  std::string text = kBase;
  text.replace(text.find("angle_unit: deg"), 15, "angle_unit: grad");
  EXPECT_EQ(io::parse_project(text, "g.yaml").angle_unit, AngleUnit::gon);
  text = kBase;
  text.replace(text.find("direction_arcsec: 1, zenith_arcsec: 1"), 37, "direction_mgon: 0.3, zenith_mgon: 1");
  Survey const s = io::parse_project(text, "m.yaml");
  // 1 mgon = 2π/400 000 rad, worked out without the 3.24 factor.
  EXPECT_NEAR(*s.instrument.direction_rad, 0.3 * 2.0 * kPi / 400000.0, 1e-18);
  EXPECT_NEAR(*s.instrument.zenith_rad, 2.0 * kPi / 400000.0, 1e-18);
  Refusal const both = refusal("direction_arcsec: 1,", "direction_arcsec: 1, direction_mgon: 0.3,");
  EXPECT_NE(both.message.find("not both"), std::string::npos) << both.message;
  Refusal const range = refusal("direction_arcsec: 1,", "direction_mgon: 5000,");
  EXPECT_NE(range.message.find("mgon"), std::string::npos) << range.message;
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

// A declared target that no station observes and no sensor needs is left out with a finding
// naming it; the survey still solves (issue 26, item 18). A sensor on it keeps it: exit 3.
TEST(Hardening, AnUnobservedTargetIsLeftOutUnlessASensorNeedsIt) {
  test::SyntheticOptions opt;
  opt.seed = 11;
  Survey s = test::make_synthetic_survey(opt).survey;
  ASSERT_FALSE(s.sensors.empty());
  s.targets.push_back({"NEVER", std::nullopt, {}});
  Result const r = solve_survey(s);
  ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
  bool said = false;
  for (Finding const& f : r.findings)
    said = said || (f.kind == FindingKind::left_out && f.message.find("target NEVER") != std::string::npos);
  EXPECT_TRUE(said);
  s.sensors.push_back({"ON_IT", "NEVER", Eigen::Vector3d::Zero(), {}, SensorType::other, std::nullopt});
  EXPECT_FALSE(solve_survey(s).usable());
}

}  // namespace
}  // namespace leverarm
