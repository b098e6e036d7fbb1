// The project reader (io::read_project, io::parse_project): every key in SI units, and what it
// refuses, at the key's file:line with the accepted range or the fix: numbers out of range, unsafe
// names, duplicates, text that is not UTF-8, the angle-unit keys.
#include "leverarm/io/read_project.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "leverarm/solve_survey.hpp"
#include "support/base_project.hpp"

namespace leverarm {
namespace {

using test::kBase;

std::string const kMinimal = R"(format: leverarm/1
angle_unit: gon
instrument: {distance_mm: 2, distance_ppm: 1.5, direction_arcsec: 1, zenith_arcsec: 2, centering_mm: 0.5}
markers:
  A: [0, 0, 0]
  B: {xyz: [1, 0, 0], sigma_mm: 0.5}
  C: {xyz: [0, 1, 0], sigma_mm: [0.1, 0.2, 0.3]}
targets:
  R: ~
  Q: [0.5, 0.5, -1]
stations:
  - name: S1
    approx: [0, -10, -1]
    instrument: {direction_arcsec: 0.5}
    observations:
      - [A, 10.0, 100.0, 105.0]
      - [B, ~, 99.0, 105.0]
      - {target: R, distance: 10.2, direction: 300.0, zenith: 305.0, prism_constant_mm: -34.4, sigma_distance_mm: 1}
      - [C, 10.1, 101.0, 104.0]
)";

InputError parse_error(std::string const& text) {
  try {
    (void)io::parse_project(text, "test.yaml");
  } catch (InputError const& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return InputError({}, "none");
}

TEST(Reader, ReadsEveryKeyInSiUnits) {
  Survey const s = io::parse_project(kMinimal, "test.yaml");
  EXPECT_EQ(s.angle_unit, AngleUnit::gon);
  EXPECT_EQ(s.frame, MarkerFrame::FRD);
  EXPECT_DOUBLE_EQ(*s.instrument.distance_m, 0.002);
  EXPECT_DOUBLE_EQ(*s.instrument.distance_ppm, 1.5);
  EXPECT_DOUBLE_EQ(*s.instrument.direction_rad, 1.0 * kArcsecond_rad);
  EXPECT_DOUBLE_EQ(*s.instrument.centering_m, 0.0005);
  ASSERT_EQ(s.markers.size(), 3u);
  EXPECT_TRUE(s.markers[0].fixed());
  EXPECT_EQ(s.markers[1].sigma_m, Eigen::Vector3d::Constant(0.0005));
  EXPECT_DOUBLE_EQ(s.markers[2].sigma_m.z(), 0.0003);
  EXPECT_FALSE(s.targets[0].approx_m.has_value());
  EXPECT_EQ(*s.targets[1].approx_m, Eigen::Vector3d(0.5, 0.5, -1));
  ASSERT_EQ(s.stations.size(), 1u);
  leverarm::Setup const& st = s.stations[0];
  EXPECT_DOUBLE_EQ(*st.accuracy.direction_rad, 0.5 * kArcsecond_rad);
  EXPECT_FALSE(st.accuracy.distance_m.has_value());
  ASSERT_EQ(st.pointings.size(), 4u);
  EXPECT_DOUBLE_EQ(*st.pointings[0].direction_rad, kPi / 2);
  EXPECT_FALSE(st.pointings[1].distance_m.has_value());
  EXPECT_DOUBLE_EQ(*st.pointings[2].zenith_rad, to_rad(305.0, AngleUnit::gon));
  EXPECT_DOUBLE_EQ(st.pointings[2].prism_constant_m, -0.0344);
  EXPECT_DOUBLE_EQ(*st.pointings[2].sigma_distance_m, 0.001);
  EXPECT_EQ(st.pointings[2].where.line, 18);
}

// A title is one line of printable text, at most 200 characters.
TEST(Reader, TitleIsOneShortLineOfText) {
  std::string const long_title = "title: " + std::string(201, 'x') + "\n";
  InputError e = parse_error(long_title + kMinimal);
  EXPECT_EQ(e.where().line, 1);
  EXPECT_NE(e.message().find("title is 201 characters long; a title has at most 200"), std::string::npos)
      << e.message();
  e = parse_error("title: \"van\\e[2J\"\n" + kMinimal);
  EXPECT_NE(e.message().find("title holds a control character"), std::string::npos) << e.message();
  e = parse_error("title: [a, b]\n" + kMinimal);
  EXPECT_NE(e.message().find("title: expected one line of text"), std::string::npos) << e.message();
  EXPECT_EQ(io::parse_project("title: " + std::string(200, 'x') + "\n" + kMinimal, "t.yaml").title.size(),
            200U);
}

TEST(Reader, UnknownKeySuggestsTheRightOne) {
  std::string text = kMinimal;
  text.replace(text.find("stations:"), 9, "stattions:");
  InputError const e = parse_error(text);
  EXPECT_EQ(e.where().line, 11);
  EXPECT_EQ(e.where().column, 1);
  EXPECT_NE(e.message().find("did you mean 'stations'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("test.yaml:11:1"), std::string::npos) << e.what();
}

TEST(Reader, BadNumberNamesValueAndPlace) {
  std::string text = kMinimal;
  text.replace(text.find("10.1,"), 5, "10.x1,");
  InputError const e = parse_error(text);
  EXPECT_EQ(e.where().line, 19);
  EXPECT_NE(e.message().find("expected a number, got '10.x1'"), std::string::npos) << e.what();
}

TEST(Reader, OutOfRangeAnglesAreRejected) {
  std::string text = kMinimal;
  text.replace(text.find("100.0, 105.0"), 12, "100.0, 400.0");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("zenith angle 400.0 is outside [0, 400) gon"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().line, 16);
}

TEST(Reader, UnknownPointSuggestsNearName) {
  std::string text = kMinimal;
  text.replace(text.find("[C, 10.1"), 8, "[CC, 10.1");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("unknown point 'CC'; did you mean 'C'?"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().line, 19);
}

TEST(Reader, NameInMarkersAndTargetsIsRejected) {
  std::string text = kMinimal;
  text.replace(text.find("  R: ~"), 6, "  A: ~");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("both a marker and a target"), std::string::npos) << e.what();
}

TEST(Reader, RowWithThreeValuesExplainsTheShape) {
  std::string text = kMinimal;
  text.replace(text.find("[A, 10.0, 100.0, 105.0]"), 23, "[A, 10.0, 100.0]");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("[target, slant_distance, direction, zenith]"), std::string::npos) << e.what();
}

TEST(Reader, MissingAngleUnitSaysWhatToAdd) {
  std::string text = kMinimal;
  text.replace(text.find("angle_unit: gon\n"), 16, "");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("angle_unit: deg"), std::string::npos) << e.what();
}

TEST(Reader, YamlSyntaxErrorHasLine) {
  InputError const e = parse_error("format: leverarm/1\nmarkers: [\n  A: [0, 0");
  EXPECT_GT(e.where().line, 0);
  EXPECT_NE(e.message().find("YAML syntax error"), std::string::npos);
}

TEST(Reader, AllZeroInstrumentIsRejected) {
  std::string text = kMinimal;
  std::string const accuracy =
      "{distance_mm: 2, distance_ppm: 1.5, direction_arcsec: 1, zenith_arcsec: 2, centering_mm: 0.5}";
  text.replace(text.find(accuracy), accuracy.size(), "{distance_mm: 0}");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("at least one non-zero standard deviation"), std::string::npos) << e.what();
}

TEST(Reader, WrongFormatIsRejected) {
  std::string text = kMinimal;
  text.replace(0, 18, "format: leverarm/9");
  InputError const e = parse_error(text);
  EXPECT_NE(e.message().find("expected leverarm/1"), std::string::npos) << e.what();
  EXPECT_EQ(e.where().line, 1);
}

TEST(Reader, OptionsAndTiltAndImu) {
  std::string const text = kMinimal + R"(tilt: {roll: 0.1, pitch: -0.2, sigma: 0.01}
imu: {origin: [0.1, 0.2, 0.3], rpy: [0, 0, 100]}
sensors:
  GNSS: {point: R, offset: [0, 0, -0.05]}
options: {estimator: huber, alpha: 0.01, alpha_global: 0.1, power: 0.9, convergence_mm: 0.5, max_iterations: 7}
)";
  Survey const s = io::parse_project(text, "t.yaml");
  EXPECT_EQ(s.tilt.mode, Tilt::Mode::observed);
  EXPECT_DOUBLE_EQ(s.tilt.pitch_rad, to_rad(-0.2, AngleUnit::gon));
  EXPECT_DOUBLE_EQ(s.imu.rpy_rad.z(), kPi / 2);
  EXPECT_EQ(s.sensors.at(0).offset_imu_m, Eigen::Vector3d(0, 0, -0.05));
  EXPECT_EQ(s.options.estimator, Estimator::huber);
  EXPECT_DOUBLE_EQ(s.options.convergence_m, 0.0005);
  EXPECT_EQ(s.options.max_iterations, 7);
  EXPECT_DOUBLE_EQ(s.options.power, 0.9);
}

// The decision rule (Eq. M36a): family by default; a file that sizes each test (`alpha`) asks for
// the single rule; `decision: family` beside `alpha` is refused where alpha stands.
TEST(Reader, DecisionFollowsAlphaUnlessNamed) {
  EXPECT_EQ(io::parse_project(kMinimal, "t.yaml").options.decision, Decision::family);
  Survey const single = io::parse_project(kMinimal + "options: {alpha: 0.001}\n", "t.yaml");
  EXPECT_EQ(single.options.decision, Decision::single);
  EXPECT_DOUBLE_EQ(single.options.alpha, 0.001);
  EXPECT_EQ(io::parse_project(kMinimal + "options: {decision: single}\n", "t.yaml").options.decision,
            Decision::single);
  InputError const both = parse_error(kMinimal + "options: {decision: family,\n  alpha: 0.001}\n");
  EXPECT_NE(both.message().find("drop alpha, or write `decision: single`"), std::string::npos) << both.what();
  EXPECT_EQ(both.where().line, static_cast<int>(std::count(kMinimal.begin(), kMinimal.end(), '\n')) + 2);
  InputError const typo = parse_error(kMinimal + "options: {decision: familywise}\n");
  EXPECT_NE(typo.message().find("'familywise' is not family or single"), std::string::npos) << typo.what();
}

TEST(Reader, DidYouMeanIgnoresFarWords) {
  EXPECT_EQ(io::did_you_mean("markrs", {"markers", "targets"}), "markers");
  EXPECT_EQ(io::did_you_mean("zzzzzz", {"markers", "targets"}), "");
}

// Regression (2026-12-14): a mapping row without one of its values crashed the reader with
// yaml-cpp's "invalid node" (a missing key cannot be rebound into a Node).
TEST(Reader, MappingRowMayLeaveValuesOut) {
  std::string text = kMinimal;
  text.replace(text.find("[C, 10.1, 101.0, 104.0]"), 23, "{target: C, distance: 10.1, direction: 101.0}");
  Survey const s = io::parse_project(text, "t.yaml");
  Pointing const& p = s.stations[0].pointings[3];
  EXPECT_TRUE(p.distance_m && p.direction_rad);
  EXPECT_FALSE(p.zenith_rad.has_value());
}

TEST(Model, PlanningRowIsRefusedBySolveWithAPointer) {
  std::string text = kMinimal;
  text.replace(text.find("[C, 10.1, 101.0, 104.0]"), 23, "[C]");
  Survey const s = io::parse_project(text, "plan.yaml");  // a valid planning file ...
  try {
    (void)solve_survey(s);  // ... but nothing to adjust
    ADD_FAILURE() << "expected an InputError";
  } catch (InputError const& e) {
    EXPECT_EQ(e.where().line, 19);
    EXPECT_NE(e.message().find("measures nothing"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("leverarm plan"), std::string::npos) << e.what();
  }
}

TEST(Reader, SensorTypeHdistDhAndOneDocument) {
  std::string text = kMinimal + "sensors:\n  GNSS: {point: R, type: gnss}\n  CAM: {point: Q}\n";
  text.replace(text.find("- [C, 10.1, 101.0, 104.0]"), 25,
               "- {target: C, direction: 101.0, hdist: 10.05, dh: -0.6, sigma_hdist_mm: 2, sigma_dh_mm: 3}");
  Survey const s = io::parse_project(text, "test.yaml");
  ASSERT_EQ(s.sensors.size(), 2u);
  EXPECT_EQ(s.sensors[0].type, SensorType::gnss);
  EXPECT_EQ(s.sensors[1].type, SensorType::other);
  Pointing const& row = s.stations[0].pointings[3];
  EXPECT_EQ(row.hdist_m, 10.05);
  EXPECT_EQ(row.dh_m, -0.6);
  EXPECT_DOUBLE_EQ(*row.sigma_hdist_m, 2e-3);
  EXPECT_DOUBLE_EQ(*row.sigma_dh_m, 3e-3);
  EXPECT_FALSE(row.distance_m.has_value());

  std::string bad = text;
  bad.replace(bad.find("type: gnss"), 10, "type: gps");
  InputError const e = parse_error(bad);
  EXPECT_NE(e.message().find("'gps' is not gnss, odometer, lidar, camera or other"), std::string::npos)
      << e.what();

  InputError const second = parse_error(text + "---\nformat: leverarm/1\n");
  EXPECT_EQ(second.where().line, std::count(text.begin(), text.end(), '\n') + 1);  // the `---` line
  EXPECT_NE(second.message().find("a second YAML document"), std::string::npos) << second.what();
}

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
      // A constant that makes the distance negative.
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

// Two unit traps: `grad` is gon, and instruments graduated in gon give mgon.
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
