// Importing instruments' raw files (io/import_raw.hpp): Leica GSI, CSV, LandXML and Trimble JobXML.
// Every number is checked against an independent reading (the fixture's own text, the vendors'
// documented syntax), never against the code's earlier output.
#include "leverarm/io/import_raw.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/files.hpp"
#include "support/synthetic_survey.hpp"

namespace {

using namespace leverarm;

using test::error_of;
using test::numbers;
using test::slurp;

// Imported angles and distances against the values the GSI words were made from: GSI-16 holds
// 1e-5 gon (1.6e-7 rad) and 0.01 mm; the generator writes exactly representable integers, so
// only the unit conversions' rounding (~1e-15 relative) remains.
constexpr double kImported_rad = 1e-12, kImported_m = 1e-12;

// Lever arms of the imported project against the same survey written by hand: the same
// observations to 1e-12, so the adjustment's own convergence limit (1e-6 m) bounds nothing
// here; agreement to 1e-9 m shows the two projects are the same.
constexpr double kSameSolution_m = 1e-9;

TEST(Gsi, DecodesTheSpecificationsExamples) {
  // FORMATS.md §1.1: GSI-16, M01 in face I then face II (gon, 0.1 mm); GSI-8 in DMS and mm.
  std::string const text =
      "*110001+0000000000000M01 21.322+0000000012345670 22.322+0000000009876540 31...6+0000000000054321 "
      "51....+000000000000+000 87...6+0000000000000000\n"
      "*110002+0000000000000M01 21.322+0000000032345690 22.322+0000000030123480 31...6+0000000000054322 "
      "51....+000000000000+000 87...6+0000000000000000\n"
      "110003+00000M02 21.104+04530120 22.104+08812340 31..00+00005432 51..1.+0000+000 87..10+00000000\n";
  io::RawImport const r = io::import_gsi(text, "spec.gsi", "TS");
  ASSERT_EQ(r.setups.size(), 1U);
  EXPECT_EQ(r.setups[0].name, "TS");
  auto const& p = r.setups[0].pointings;
  ASSERT_EQ(p.size(), 3U);
  EXPECT_EQ(p[0].target, "M01");
  EXPECT_NEAR(*p[0].direction_rad, to_rad(123.45670, AngleUnit::gon), kImported_rad);
  EXPECT_NEAR(*p[0].zenith_rad, to_rad(98.76540, AngleUnit::gon), kImported_rad);
  EXPECT_NEAR(*p[0].distance_m, 5.4321, kImported_m);
  // Face II stays a separate pointing, as measured.
  EXPECT_NEAR(*p[1].direction_rad, to_rad(323.45690, AngleUnit::gon), kImported_rad);
  EXPECT_NEAR(*p[1].zenith_rad, to_rad(301.23480, AngleUnit::gon), kImported_rad);
  EXPECT_NEAR(*p[1].distance_m, 5.4322, kImported_m);
  EXPECT_EQ(p[2].target, "M02");
  EXPECT_NEAR(*p[2].direction_rad, to_rad(45.0 + 30.0 / 60 + 12.0 / 3600, AngleUnit::deg), kImported_rad);
  EXPECT_NEAR(*p[2].zenith_rad, to_rad(88.0 + 12.0 / 60 + 34.0 / 3600, AngleUnit::deg), kImported_rad);
  EXPECT_NEAR(*p[2].distance_m, 5.432, kImported_m);
  EXPECT_EQ(p[2].where.line, 3);
}

TEST(Gsi, DecodesEveryUnitCode) {
  // One block per unit: angles 2 gon, 3 deg, 4 DMS, 5 mil; lengths 0 mm, 1 ft/1000, 6 0.1 mm,
  // 7 ft/10000, 8 0.01 mm. The expected values are worked out from the words by hand.
  std::string const text =
      "*110001+00000000000000P1 21.322+0000000010000000 31...0+0000000000001234\n"
      "*110002+00000000000000P2 21.323+0000000009000000 31...1+0000000000001234\n"
      "*110003+00000000000000P3 21.324+0000000001030305 31...6+0000000000012345\n"
      "*110004+00000000000000P4 21.325+0000000016000000 31...7+0000000000012345\n"
      "*110005+00000000000000P5 22.322+0000000010000000 31...8+0000000000123456\n";
  io::RawImport const r = io::import_gsi(text, "units.gsi", "TS");
  auto const& p = r.setups.at(0).pointings;
  ASSERT_EQ(p.size(), 5U);
  EXPECT_NEAR(*p[0].direction_rad, kPi / 2.0, kImported_rad);  // 100 gon
  EXPECT_NEAR(*p[1].direction_rad, kPi / 2.0, kImported_rad);  // 90.00000°
  EXPECT_NEAR(*p[2].direction_rad, to_rad(10.0 + 30.0 / 60 + 30.5 / 3600, AngleUnit::deg), kImported_rad);
  EXPECT_NEAR(*p[3].direction_rad, kPi / 2.0, kImported_rad);  // 1600 mil
  EXPECT_NEAR(*p[4].zenith_rad, kPi / 2.0, kImported_rad);
  EXPECT_NEAR(*p[0].distance_m, 1.234, kImported_m);
  EXPECT_NEAR(*p[1].distance_m, 1.234 * 0.3048, kImported_m);
  EXPECT_NEAR(*p[2].distance_m, 1.2345, kImported_m);
  EXPECT_NEAR(*p[3].distance_m, 1.2345 * 0.3048, kImported_m);
  EXPECT_NEAR(*p[4].distance_m, 1.23456, kImported_m);
}

TEST(Gsi, ReportsTheCorrectionsTheInstrumentApplied) {
  // Both layouts of WI51 (GSI-8 ppm/mm; GSI-16 with the second sign embedded), WI58 and WI59.
  std::string const text =
      "110001+000000M1 21.102+10000000 31..00+00001234 51..1.+0012+034\n"
      "*110002+00000000000000M2 21.322+0000000010000000 31...0+0000000000001234 51....+00000008+0000000\n"
      "*110003+00000000000000M3 21.322+0000000010000000 31...0+0000000000001234 58..16+0000000000000020 "
      "59..16+0000000002200000\n";
  io::RawImport const r = io::import_gsi(text, "c.gsi", "TS");
  std::string all;
  for (auto const& n : r.notes) all += n + "\n";
  EXPECT_NE(all.find("applied neither again"), std::string::npos) << all;
  EXPECT_NE(all.find("34 mm"), std::string::npos) << all;
  EXPECT_NE(all.find("2 mm"), std::string::npos) << all;     // WI58: 20 × 0.1 mm
  EXPECT_NE(all.find("12 ppm"), std::string::npos) << all;   // GSI-8 WI51
  EXPECT_NE(all.find("8 ppm"), std::string::npos) << all;    // GSI-16 WI51
  EXPECT_NE(all.find("220 ppm"), std::string::npos) << all;  // WI59
  EXPECT_NE(all.find("Leica - 34.4 mm"), std::string::npos) << all;
}

// Real instruments' shapes: set-ups in WI41 code 21 blocks (MS60), blocks
// ended by CR alone, a pointing whose WI31 is 0 (no distance measured).
TEST(Gsi, SetupBlocksOfCode21LoneCarriageReturnsAndZeroDistances) {
  std::string const text =
      "*410001+0000000000000021 42....+00000000000000A1 43...8+0000000000150000\r"
      "*110002+00000000000000M1 21.322+0000000010000000 22.322+0000000010000000 31...8+0000000000500000\r"
      "*110003+00000000000000M2 21.322+0000000011000000 22.322+0000000010100000 31...8+0000000000000000\r"
      "*410004+0000000000000021 42....+00000000000000A2\r"
      "*110005+00000000000000M1 21.322+0000000020000000 22.322+0000000010000000 31...8+0000000000600000\r"
      "*410006+0000000000000007 42....+000000000000note\r";
  io::RawImport const r = io::import_gsi(text, "ms60.gsi", "TS");
  ASSERT_EQ(r.setups.size(), 2U);
  EXPECT_EQ(r.setups[0].name, "A1");
  EXPECT_EQ(r.setups[1].name, "A2");
  ASSERT_EQ(r.setups[0].pointings.size(), 2U);
  EXPECT_NEAR(*r.setups[0].pointings[0].distance_m, 5.0, kImported_m);
  EXPECT_FALSE(r.setups[0].pointings[1].distance_m.has_value());  // WI31 = 0: angles only
  EXPECT_TRUE(r.setups[0].pointings[1].direction_rad.has_value());
  EXPECT_EQ(r.setups[0].pointings[1].where.line, 3);
  std::string all;
  for (auto const& n : r.notes) all += n + "\n";
  EXPECT_NE(all.find("1 pointing with WI31 = 0 (no distance measured) kept as angles only"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("code blocks (WI41) with code 7 were left out"), std::string::npos) << all;
}

// What an importer reads is held to the project's ranges at the raw file's own line:
// a GSI distance of 1e13 m, a CSV distance of −5, a JobXML ppm of −1e6.
TEST(Gsi, ImportedValuesAreRangeCheckedAtTheRawLine) {
  io::RawImport const far = io::import_gsi(
      "*110001+00000000000000M1 21.322+0000000010000000 31...0+1000000000000000\n", "far.gsi", "TS");
  std::string e = error_of([&] { (void)io::merge_into(Survey{}, far.setups); });
  EXPECT_NE(e.find("far.gsi:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("slope distance to M1"), std::string::npos) << e;
  EXPECT_NE(e.find("outside (0, 100 km]"), std::string::npos) << e;
  e = error_of([] {
    io::RawImport const neg = io::import_csv("target,distance_m\nM1,1.5\nM2,-5\n", "c.csv", "S");
    (void)io::merge_into(Survey{}, neg.setups);
  });
  EXPECT_NE(e.find("c.csv:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("slope distance to M2: -5 m"), std::string::npos) << e;
  std::string job = slurp(std::string(LEVERARM_SOURCE_DIR) + "/tests/data/raw/spec_jobxml.jxl");
  auto const at = job.find("<PPM>");
  ASSERT_NE(at, std::string::npos) << "the fixture has an atmosphere record";
  job.replace(at, job.find("</PPM>") - at, "<PPM>-1e6");
  e = error_of([&] { (void)io::import_jobxml(job, "j.jxl"); });
  EXPECT_NE(e.find("PPM -1e+06 is outside ±1000 ppm"), std::string::npos) << e;
}

// A station block repeated unchanged is the same set-up; one with a new orientation (WI25) is a
// set-up of its own; a station coming twice from the raw files is blamed on them, not on a BASE.
TEST(Gsi, RepeatedStationBlocks) {
  std::string const m1 =
      "*110002+00000000000000M1 21.322+0000000010000000 22.322+0000000010000000 31...8+0000000000500000\n";
  std::string const m2 =
      "*110004+00000000000000M2 21.322+0000000011000000 22.322+0000000010000000 31...8+0000000000500000\n";
  std::string const code = "*410001+0000000000000002 42....+00000000000000A1\n";
  io::RawImport r = io::import_gsi(code + m1 + code + m2, "rep.gsi", "TS");
  ASSERT_EQ(r.setups.size(), 1U);
  EXPECT_EQ(r.setups[0].pointings.size(), 2U);
  std::string const oriented = "*110001+00000000000000A1 84...8+0000000000100000 25.322+0000000005000000\n";
  r = io::import_gsi(oriented + m1 + oriented + m2, "wi25.gsi", "TS");
  ASSERT_EQ(r.setups.size(), 2U);
  EXPECT_EQ(r.setups[0].name, "A1");
  EXPECT_EQ(r.setups[1].name, "A1#2");
  io::RawImport const again = io::import_gsi(code + m1, "again.gsi", "TS");
  std::string const e = error_of([&] {
    std::vector<leverarm::Setup> both = again.setups;
    both.insert(both.end(), again.setups.begin(), again.setups.end());
    (void)io::merge_into(Survey{}, both);
  });
  EXPECT_NE(e.find("station 'A1' comes twice from the raw files (first at again.gsi:1:1)"), std::string::npos)
      << e;
  EXPECT_EQ(e.find("BASE"), std::string::npos) << e;
}

// A digital level's file and a file of coordinates only are refused, saying what they are.
TEST(Gsi, LevellingAndCoordinateFilesAreRefusedForWhatTheyAre) {
  std::string e = error_of([] {
    (void)io::import_gsi("*110001+00000000000000A1 32...8+0000000002512345 331.08+0000000001234567\n",
                         "dna.gsi", "TS");
  });
  EXPECT_NE(e.find("dna.gsi:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("a digital level's block"), std::string::npos) << e;
  e = error_of([] {
    (void)io::import_gsi(
        "*110001+00000000000000S1 84...8+0000000000100000 85...8+0000000000200000\n"
        "*110002+00000000000000P1 81...8+0000000000100000 82...8+0000000000200000\n",
        "xyz.gsi", "TS");
  });
  EXPECT_NE(e.find("it holds coordinates only (1 block of WI81-83), not observations"), std::string::npos)
      << e;
}

// One note per reflector height, not per pointing; WI88 inside a measurement block is noted.
TEST(Gsi, NotesAreAggregated) {
  std::string text;
  for (int k = 0; k < 300; ++k)
    text += fmt::format(
        "*11{:04d}+00000000000000M1 21.322+0000000010000000 31...8+0000000000500000 "
        "87...8+0000000000142100 88...8+0000000000155000\n",
        k + 1);
  io::RawImport const r = io::import_gsi(text, "many.gsi", "TS");
  std::size_t reflector = 0;
  std::string all;
  for (auto const& n : r.notes) {
    reflector += n.find("reflector height") != std::string::npos;
    all += n + "\n";
  }
  EXPECT_EQ(reflector, 1U) << all;
  EXPECT_NE(all.find("reflector height 1.4210 m on 300 pointings (the first at line 1)"), std::string::npos)
      << all;
  EXPECT_NE(all.find("instrument heights (WI88) in 300 measurement blocks not used"), std::string::npos)
      << all;
}

TEST(Gsi, MalformedWordsNameTheLineAndWhatWasExpected) {
  auto e =
      error_of([] { (void)io::import_gsi("*110001+0000000000000M01 21.322+00000000123\n", "b.gsi", "TS"); });
  EXPECT_NE(e.find("b.gsi:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("8 or 16 data characters"), std::string::npos) << e;
  e = error_of([] {
    (void)io::import_gsi("*110001+0000000000000M01\n*110002+0000000000000M01 21.329+0000000012345670\n",
                         "b.gsi", "TS");
  });
  EXPECT_NE(e.find("b.gsi:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("not an angle unit"), std::string::npos) << e;
  e = error_of(
      [] { (void)io::import_gsi("*110001+0000000000000M01 31...0+00000000000x1234\n", "b.gsi", "TS"); });
  EXPECT_NE(e.find("is not a number"), std::string::npos) << e;
  e = error_of([] { (void)io::import_gsi("hello world\n", "b.gsi", "TS"); });
  EXPECT_NE(e.find("b.gsi:1:"), std::string::npos) << e;
  e = error_of([] { (void)io::import_gsi("", "b.gsi", "TS"); });
  EXPECT_NE(e.find("no GSI measurement block"), std::string::npos) << e;
}

// A GSI-16 file of a survey's setups: a code block (41 code 2, 42 the name) per setup, then
// one measurement block per pointing in gon (unit 2) and 0.01 mm (unit 8). The survey's values
// are first rounded to those units, so that the file holds them exactly.
std::string word16(std::string const& head, std::int64_t value) {
  return fmt::format("{}{}{:016d}", head, value < 0 ? '-' : '+', std::llabs(value));
}
std::string id16(std::string const& head, std::string const& id) {
  return fmt::format("{}+{:0>16}", head, id);
}

std::string to_gsi16(Survey& s) {
  std::string out;
  int block = 0;
  for (leverarm::Setup& st : s.stations) {
    out += "*" + id16(fmt::format("41{:04d}", ++block), "2") + " " + id16("42....", st.name) + "\n";
    for (Pointing& p : st.pointings) {
      out += "*" + id16(fmt::format("11{:04d}", ++block), p.target);
      auto gon5 = [](double rad) { return std::llround(from_rad(rad, AngleUnit::gon) * 1e5); };
      if (p.direction_rad) {
        std::int64_t const v = gon5(*p.direction_rad);
        p.direction_rad = to_rad(static_cast<double>(v) * 1e-5, AngleUnit::gon);
        out += " " + word16("21.322", v);
      }
      if (p.zenith_rad) {
        std::int64_t const v = gon5(*p.zenith_rad);
        p.zenith_rad = to_rad(static_cast<double>(v) * 1e-5, AngleUnit::gon);
        out += " " + word16("22.322", v);
      }
      if (p.distance_m) {
        std::int64_t const v = std::llround(*p.distance_m * 1e5);
        p.distance_m = static_cast<double>(v) * 1e-5;
        out += " " + word16("31...8", v);
      }
      out += " " + word16("51....", 0).substr(0, 7) + "00000000+0000000";
      out += "\n";
    }
  }
  return out;
}

TEST(Gsi, ImportedSetupsEqualTheirGeneratingSurveyAndSolveTheSame) {
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    test::SyntheticOptions opt;
    opt.seed = 77;
    opt.stations = 2;
    opt.sensors = 2;
    opt.frame = frame;
    opt.face_two = true;
    opt.noise = true;
    opt.approximations = false;
    Survey written = test::make_synthetic_survey(opt).survey;
    for (leverarm::Setup& st : written.stations) st.approx_m.reset();
    std::string const gsi = to_gsi16(written);  // rounds `written` to the file's units
    io::RawImport const imported = io::import_gsi(gsi, "two_setups.gsi", "unused");
    ASSERT_EQ(imported.setups.size(), written.stations.size());
    Survey base = written;
    base.stations.clear();
    Survey const merged = io::merge_into(base, imported.setups);
    for (std::size_t s = 0; s < written.stations.size(); ++s) {
      leverarm::Setup const& a = written.stations[s];
      leverarm::Setup const& b = merged.stations[s];
      EXPECT_EQ(a.name, b.name);
      ASSERT_EQ(a.pointings.size(), b.pointings.size());
      for (std::size_t k = 0; k < a.pointings.size(); ++k) {
        Pointing const &pa = a.pointings[k], &pb = b.pointings[k];
        EXPECT_EQ(pa.target, pb.target);
        ASSERT_EQ(pa.distance_m.has_value(), pb.distance_m.has_value());
        if (pa.distance_m) {
          EXPECT_NEAR(*pa.distance_m, *pb.distance_m, kImported_m);
        }
        if (pa.direction_rad) {
          EXPECT_NEAR(*pa.direction_rad, *pb.direction_rad, kImported_rad);
        }
        if (pa.zenith_rad) {
          EXPECT_NEAR(*pa.zenith_rad, *pb.zenith_rad, kImported_rad);
        }
        EXPECT_EQ(pb.where.line, static_cast<int>(2 + k + s * (a.pointings.size() + 1)));
      }
    }
    // Through the project file, as `leverarm import` writes it, to the same lever arms.
    Survey const reread = io::parse_project(io::write_project(merged, AngleUnit::gon), "imported.yaml");
    Result const ra = solve_survey(written), rb = solve_survey(reread);
    ASSERT_TRUE(ra.usable() && rb.usable());
    for (std::size_t k = 0; k < ra.sensors.size(); ++k)
      EXPECT_LT((ra.sensors[k].lever_arm_imu_m - rb.sensors[k].lever_arm_imu_m).norm(), kSameSolution_m);
  }
}

TEST(Gsi, MergingAddsUnknownPointsAsTargetsAndRefusesATakenStationName) {
  Survey base;
  base.markers.push_back({"M1", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), {}});
  io::RawImport const r = io::import_gsi(
      "*110001+00000000000000M1 21.322+0000000010000000\n*110002+00000000000000R7 "
      "21.322+0000000010000000\n",
      "a.gsi", "A");
  Survey const merged = io::merge_into(base, r.setups);
  ASSERT_EQ(merged.targets.size(), 1U);
  EXPECT_EQ(merged.targets[0].name, "R7");
  std::string const e = error_of([&] { (void)io::merge_into(merged, r.setups); });
  EXPECT_NE(e.find("station 'A' is already in BASE"), std::string::npos) << e;
}

TEST(Csv, ReadsNamedColumnsInAnyOrderWithTheirUnits) {
  std::string const text =
      "# a comment\n"
      "target;zenith_deg;station;direction_gon;distance_m;prism_constant_mm;x_note\n"
      "M1;90;TS1;100;5.4321;-17.5;first\n"
      "M2;;TS2;200;;;\n"
      "\"M 3\";45.5;TS1;;1.5;;\n";
  io::RawImport const r = io::import_csv(text, "c.csv", "unused");
  ASSERT_EQ(r.setups.size(), 2U);
  EXPECT_EQ(r.setups[0].name, "TS1");
  ASSERT_EQ(r.setups[0].pointings.size(), 2U);
  Pointing const& p = r.setups[0].pointings[0];
  EXPECT_EQ(p.target, "M1");
  EXPECT_NEAR(*p.zenith_rad, kPi / 2.0, kImported_rad);
  EXPECT_NEAR(*p.direction_rad, kPi / 2.0, kImported_rad);
  EXPECT_NEAR(*p.distance_m, 5.4321, kImported_m);
  EXPECT_NEAR(p.prism_constant_m, -0.0175, kImported_m);
  EXPECT_EQ(p.where.line, 3);
  EXPECT_FALSE(r.setups[1].pointings[0].distance_m.has_value());
  EXPECT_EQ(r.setups[0].pointings[1].target, "M 3");
}

TEST(Csv, BadHeadersAndCellsNameTheLineAndTheFix) {
  std::string e = error_of([] { (void)io::import_csv("target,direction_gonn\nM1,1\n", "c.csv", "S"); });
  EXPECT_NE(e.find("c.csv:1:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'direction_gon'"), std::string::npos) << e;
  e = error_of([] { (void)io::import_csv("station,distance_m\nS,1\n", "c.csv", "S"); });
  EXPECT_NE(e.find("`target` column is required"), std::string::npos) << e;
  e = error_of([] { (void)io::import_csv("target,distance_m\nM1,1,2\n", "c.csv", "S"); });
  EXPECT_NE(e.find("c.csv:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("3 cells where the header has 2"), std::string::npos) << e;
  e = error_of([] { (void)io::import_csv("target,distance_m\nM1,1.2.3\n", "c.csv", "S"); });
  EXPECT_NE(e.find("c.csv:2:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("not a number"), std::string::npos) << e;
  // One quantity in two columns: refused, not the last kept.
  e = error_of([] { (void)io::import_csv("target,distance_m,distance_m\nM1,1,2\n", "c.csv", "S"); });
  EXPECT_NE(e.find("c.csv:1:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("column 'distance_m' gives what column 2 already gives"), std::string::npos) << e;
  e = error_of([] { (void)io::import_csv("target,direction_gon,direction_deg\nM1,1,2\n", "c.csv", "S"); });
  EXPECT_NE(e.find("column 'direction_deg' gives what column 2 already gives"), std::string::npos) << e;
  // A byte-order mark is no part of the first column's name.
  io::RawImport const bom = io::import_csv("\xEF\xBB\xBFtarget,distance_m\nM1,1.5\n", "c.csv", "S");
  ASSERT_EQ(bom.setups.size(), 1U);
  EXPECT_EQ(*bom.setups[0].pointings[0].distance_m, 1.5);
}

TEST(Csv, ASurveyWrittenAsCsvImportsExactlyAndSolvesTheSame) {
  test::SyntheticOptions opt;
  opt.seed = 78;
  opt.stations = 2;
  opt.face_two = true;
  opt.noise = true;
  opt.approximations = false;
  Survey written = test::make_synthetic_survey(opt).survey;
  std::string csv = "station,target,distance_m,direction_rad,zenith_rad\n";
  for (leverarm::Setup& st : written.stations) {
    st.approx_m.reset();
    for (Pointing const& p : st.pointings) {
      auto cell = [](std::optional<double> const& v) { return v ? fmt::format("{}", *v) : std::string(); };
      csv += fmt::format("{},{},{},{},{}\n", st.name, p.target, cell(p.distance_m), cell(p.direction_rad),
                         cell(p.zenith_rad));
    }
  }
  io::RawImport const r = io::import_csv(csv, "s.csv", "unused");
  Survey base = written;
  base.stations.clear();
  Survey const merged = io::merge_into(base, r.setups);
  for (std::size_t s = 0; s < written.stations.size(); ++s) {
    for (std::size_t k = 0; k < written.stations[s].pointings.size(); ++k) {
      Pointing const &a = written.stations[s].pointings[k], &b = merged.stations[s].pointings[k];
      EXPECT_EQ(a.distance_m, b.distance_m);  // shortest exact decimals: bit for bit
      EXPECT_EQ(a.direction_rad, b.direction_rad);
      EXPECT_EQ(a.zenith_rad, b.zenith_rad);
    }
  }
  Result const ra = solve_survey(written), rb = solve_survey(merged);
  ASSERT_TRUE(ra.usable() && rb.usable());
  EXPECT_LT((ra.sensors[0].lever_arm_imu_m - rb.sensors[0].lever_arm_imu_m).norm(), kSameSolution_m);
}

TEST(LandXml, DecodesTheSpecificationsExampleInGrads) {
  // FORMATS.md §1.3's own example: M01 in face I and II.
  std::string const text = R"(<?xml version="1.0"?>
<LandXML xmlns="http://www.landxml.org/schema/LandXML-1.2" version="1.2">
<Units><Metric angularUnit="grads" linearUnit="meter" areaUnit="squareMeter"
  volumeUnit="cubicMeter" temperatureUnit="celsius" pressureUnit="milliBars"/></Units>
<Survey>
  <InstrumentSetup id="s1" stationName="STN1" instrumentHeight="0"><InstrumentPoint/></InstrumentSetup>
  <ObservationGroup id="g1" setupID="s1">
    <RawObservation setupID="s1" horizAngle="123.4567" zenithAngle="98.7654"
        slopeDistance="5.4321" targetHeight="0" directFace="true"><TargetPoint name="M01"/></RawObservation>
    <RawObservation setupID="s1" horizAngle="323.4569" zenithAngle="301.2348"
        slopeDistance="5.4322" targetHeight="0" directFace="false"><TargetPoint name="M01"/></RawObservation>
    <RawObservation setupID="s1" horizAngle="1" zenithAngle="100" slopeDistance="9" status="deleted"><TargetPoint name="M02"/></RawObservation>
  </ObservationGroup>
</Survey>
</LandXML>
)";
  io::RawImport const r = io::import_landxml(text, "s.xml");
  ASSERT_EQ(r.setups.size(), 1U);
  EXPECT_EQ(r.setups[0].name, "STN1");
  auto const& p = r.setups[0].pointings;
  ASSERT_EQ(p.size(), 2U);
  EXPECT_EQ(p[0].target, "M01");
  EXPECT_NEAR(*p[0].direction_rad, to_rad(123.4567, AngleUnit::gon), kImported_rad);
  EXPECT_NEAR(*p[0].zenith_rad, to_rad(98.7654, AngleUnit::gon), kImported_rad);
  EXPECT_NEAR(*p[0].distance_m, 5.4321, kImported_m);
  EXPECT_NEAR(*p[1].zenith_rad, to_rad(301.2348, AngleUnit::gon), kImported_rad);
  EXPECT_EQ(p[1].where.line, 10);
  std::string all;
  for (auto const& n : r.notes) all += n + "\n";
  EXPECT_NE(all.find("1 observations marked status=\"deleted\""), std::string::npos) << all;
  EXPECT_NE(all.find("does not say whether"), std::string::npos) << all;
}

TEST(LandXml, ReadsDdMmSsAndFeet) {
  std::string const text =
      R"(<LandXML><Units><Imperial angularUnit="decimal dd.mm.ss" linearUnit="USSurveyFoot"/></Units>
<Survey><InstrumentSetup id="a" stationName="A">
<RawObservation horizAngle="45.3025" zenithAngle="90.000512" slopeDistance="10"><TargetPoint pntRef="P"/></RawObservation>
</InstrumentSetup></Survey></LandXML>)";
  io::RawImport const r = io::import_landxml(text, "f.xml");
  Pointing const& p = r.setups.at(0).pointings.at(0);
  EXPECT_NEAR(*p.direction_rad, to_rad(45.0 + 30.0 / 60 + 25.0 / 3600, AngleUnit::deg), kImported_rad);
  EXPECT_NEAR(*p.zenith_rad, to_rad(90.0 + 0.0 / 60 + 5.12 / 3600, AngleUnit::deg), kImported_rad);
  EXPECT_NEAR(*p.distance_m, 10.0 * 1200.0 / 3937.0, kImported_m);
  EXPECT_EQ(p.target, "P");
}

TEST(LandXml, BadFilesNameTheLine) {
  std::string e =
      error_of([] { (void)io::import_landxml("<LandXML><Survey>\n<oops></Survey></LandXML>", "b.xml"); });
  EXPECT_NE(e.find("b.xml:"), std::string::npos) << e;
  EXPECT_NE(e.find("not well-formed XML"), std::string::npos) << e;
  e = error_of([] {
    (void)io::import_landxml("<LandXML><Units><Metric angularUnit=\"mils\"/></Units><Survey/></LandXML>",
                             "b.xml");
  });
  EXPECT_NE(e.find("angularUnit 'mils'"), std::string::npos) << e;
  e = error_of([] {
    (void)io::import_landxml(
        "<LandXML><Survey><InstrumentSetup id=\"a\" stationName=\"A\"/>\n<RawObservation "
        "setupID=\"b\" horizAngle=\"1\"><TargetPoint name=\"P\"/></RawObservation></Survey></LandXML>",
        "b.xml");
  });
  EXPECT_NE(e.find("b.xml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("setupID 'b'"), std::string::npos) << e;
  e = error_of([] {
    (void)io::import_landxml(
        "<LandXML><Survey><InstrumentSetup id=\"a\" stationName=\"A\">\n<RawObservation "
        "horizAngle=\"x1\"><TargetPoint name=\"P\"/></RawObservation></InstrumentSetup></Survey></LandXML>",
        "b.xml");
  });
  EXPECT_NE(e.find("horizAngle: 'x1' is not a number"), std::string::npos) << e;
}

// LandXML from TOPS names the point only in TargetPoint desc.
TEST(LandXml, TargetPointDescNamesThePointWithANote) {
  std::string t = slurp(std::string(LEVERARM_SOURCE_DIR) + "/tests/data/raw/spec_landxml.xml");
  t.replace(t.find("<TargetPoint name=\"M01\"/>"), 25, "<TargetPoint desc=\"M01\"/>");
  io::RawImport const r = io::import_landxml(t, "tops.xml");
  EXPECT_EQ(r.setups[0].pointings[0].target, "M01");
  std::string all;
  for (auto const& n : r.notes) all += n + "\n";
  EXPECT_NE(all.find("1 observation names its point only in TargetPoint desc"), std::string::npos) << all;
}

// A number is whole or refused: never read by its valid prefix.
TEST(RawXml, ANumberIsReadWholeOrRefused) {
  std::string const landxml = slurp(std::string(LEVERARM_SOURCE_DIR) + "/tests/data/raw/spec_landxml.xml");
  std::string const jobxml = slurp(std::string(LEVERARM_SOURCE_DIR) + "/tests/data/raw/spec_jobxml.jxl");
  auto landxml_with = [&](std::string const& from, std::string const& to) {
    std::string t = landxml;
    t.replace(t.find(from), from.size(), to);
    return error_of([&] { (void)io::import_landxml(t, "s.xml"); });
  };
  std::string e = landxml_with("horizAngle=\"123.4567\"", "horizAngle=\"12 34\"");
  EXPECT_NE(e.find("s.xml:7:"), std::string::npos) << e;
  EXPECT_NE(e.find("horizAngle: '12 34' is not a number"), std::string::npos) << e;
  e = landxml_with("slopeDistance=\"5.4321\"", "slopeDistance=\"5.43.21\"");
  EXPECT_NE(e.find("slopeDistance: '5.43.21' is not a number"), std::string::npos) << e;
  // Blanks around a number are XML's, not the number's.
  EXPECT_EQ(landxml_with("slopeDistance=\"5.4321\"", "slopeDistance=\" 5.4321 \""), "(no error)");
  std::string t = jobxml;
  t.replace(t.find("<PrismConstant>-0.0169</PrismConstant>"), 38,
            "<PrismConstant>-0.0169 0.5</PrismConstant>");
  e = error_of([&] { (void)io::import_jobxml(t, "j.jxl"); });
  EXPECT_NE(e.find("j.jxl:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("is not a number"), std::string::npos) << e;
}

TEST(JobXml, AppliesPrismConstantAndPpmAsTheFileSays) {
  // The webnet fixture's numbers (FORMATS.md §1.4): EDM 154.81087 m, prism constant −0.0169 m,
  // PPM −2.9002174 give 154.7935210 m.
  std::string const text = R"(<JOBFile><FieldBook>
<StationRecord ID="s1"><StationName>TS1</StationName><AtmosphereID>a1</AtmosphereID></StationRecord>
<AtmosphereRecord ID="a1"><PPM>-2.9002174</PPM><ApplyPPMToRawDistances>true</ApplyPPMToRawDistances></AtmosphereRecord>
<TargetRecord ID="t1"><PrismConstant>-0.0169</PrismConstant><TargetHeight>0</TargetHeight></TargetRecord>
<PointRecord ID="p1"><Name>M01</Name><Method>DirectReading</Method>
  <Circle><HorizontalCircle>45.5033333</HorizontalCircle><VerticalCircle>88.2094444</VerticalCircle>
  <EDMDistance>154.81087</EDMDistance><Face>Face1</Face></Circle>
  <StationID>s1</StationID><TargetID>t1</TargetID></PointRecord>
<PointRecord ID="p2"><Name>M01</Name><Deleted>true</Deleted><Circle><HorizontalCircle>1</HorizontalCircle></Circle><StationID>s1</StationID></PointRecord>
<PointRecord ID="p3"><Name>M01</Name><Classification>MTA</Classification><Circle><HorizontalCircle>1</HorizontalCircle></Circle><StationID>s1</StationID></PointRecord>
<StationRecord ID="s2"><StationName>TS2</StationName><AtmosphereID>a2</AtmosphereID></StationRecord>
<AtmosphereRecord ID="a2"><PPM>10</PPM><ApplyPPMToRawDistances>false</ApplyPPMToRawDistances></AtmosphereRecord>
<PointRecord ID="p4"><Name>M02</Name><Circle><HorizontalCircle>260.6505192</HorizontalCircle><VerticalCircle>269.0309043</VerticalCircle>
  <EDMDistance>5.0</EDMDistance><Face>Face2</Face></Circle><StationID>s2</StationID><TargetID>t1</TargetID></PointRecord>
</FieldBook></JOBFile>)";
  io::RawImport const r = io::import_jobxml(text, "j.jxl");
  ASSERT_EQ(r.setups.size(), 2U);
  ASSERT_EQ(r.setups[0].pointings.size(), 1U);
  Pointing const& p = r.setups[0].pointings[0];
  // 0.5e-7 m: the fixture's expected value has seven decimals.
  EXPECT_NEAR(*p.distance_m, 154.7935210, 0.5e-7);
  EXPECT_NEAR(*p.direction_rad, to_rad(45.5033333, AngleUnit::deg), kImported_rad);
  EXPECT_NEAR(*p.zenith_rad, to_rad(88.2094444, AngleUnit::deg), kImported_rad);
  // ApplyPPMToRawDistances false: the prism constant only. Face 2 kept as read.
  Pointing const& q = r.setups[1].pointings.at(0);
  EXPECT_NEAR(*q.distance_m, 5.0 - 0.0169, kImported_m);
  EXPECT_NEAR(*q.zenith_rad, to_rad(269.0309043, AngleUnit::deg), kImported_rad);
  std::string all;
  for (auto const& n : r.notes) all += n + "\n";
  EXPECT_NE(all.find("1 deleted"), std::string::npos) << all;
  EXPECT_NE(all.find("1 mean-turned-angle"), std::string::npos) << all;
  EXPECT_NE(all.find("-16.9 mm"), std::string::npos) << all;
}

TEST(JobXml, BadRecordsNameTheLine) {
  std::string e = error_of([] { (void)io::import_jobxml("<LandXML/>", "j.jxl"); });
  EXPECT_NE(e.find("not a Trimble JobXML file"), std::string::npos) << e;
  e = error_of([] {
    (void)io::import_jobxml(
        "<JOBFile><FieldBook>\n<PointRecord ID=\"p\"><Name>A</Name><Circle/><StationID>x</StationID>"
        "</PointRecord></FieldBook></JOBFile>",
        "j.jxl");
  });
  EXPECT_NE(e.find("j.jxl:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("StationID 'x'"), std::string::npos) << e;
}

// A JobXML file with no target or atmosphere record does not claim a 0 mm constant and 0 ppm: it
// says they are unknown.
TEST(JobXml, WhatTheFileDoesNotRecordIsUnknownNotZero) {
  io::RawImport const r = io::import_jobxml(
      "<JOBFile><FieldBook>\n<StationRecord ID=\"s\"><StationName>A</StationName></StationRecord>\n"
      "<PointRecord "
      "ID=\"p\"><Name>M1</Name><StationID>s</StationID><Circle><HorizontalCircle>10</HorizontalCircle>"
      "<VerticalCircle>90</VerticalCircle><EDMDistance>5.0</EDMDistance></Circle></PointRecord>\n"
      "</FieldBook></JOBFile>",
      "j.jxl");
  std::string all;
  for (auto const& n : r.notes) all += n + "\n";
  EXPECT_EQ(all.find("prism constant 0 mm"), std::string::npos) << all;
  EXPECT_NE(all.find("1 distance with no target record's prism constant: the constant is unknown"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("1 distance with no atmosphere record"), std::string::npos) << all;
}

// A survey written as LandXML (radians) and as JobXML (degrees, raw EDM = distance − prism
// constant) imports to its observations and solves to the same lever arm.
TEST(Xml, SurveysWrittenAsLandXmlAndJobXmlImportAndSolveTheSame) {
  test::SyntheticOptions opt;
  opt.seed = 79;
  opt.stations = 2;
  opt.face_two = true;
  opt.noise = true;
  opt.approximations = false;
  Survey written = test::make_synthetic_survey(opt).survey;
  for (leverarm::Setup& st : written.stations) st.approx_m.reset();
  std::string land =
      "<LandXML><Units><Metric angularUnit=\"radians\" linearUnit=\"meter\"/></Units><Survey>\n";
  std::string job =
      "<JOBFile><FieldBook>\n<TargetRecord ID=\"t\"><PrismConstant>-0.0344</PrismConstant></TargetRecord>\n";
  int record = 0;
  for (std::size_t si = 0; si < written.stations.size(); ++si) {
    leverarm::Setup const& st = written.stations[si];
    land +=
        fmt::format("<InstrumentSetup id=\"i{}\" stationName=\"{}\" instrumentHeight=\"0\"/>\n", si, st.name);
    job +=
        fmt::format("<StationRecord ID=\"i{}\"><StationName>{}</StationName></StationRecord>\n", si, st.name);
    for (Pointing const& p : st.pointings) {
      land += fmt::format("<RawObservation setupID=\"i{}\"", si);
      job += fmt::format("<PointRecord ID=\"p{}\"><Name>{}</Name><Circle>", ++record, p.target);
      if (p.direction_rad) {
        land += fmt::format(" horizAngle=\"{}\"", *p.direction_rad);
        job += fmt::format("<HorizontalCircle>{}</HorizontalCircle>",
                           from_rad(*p.direction_rad, AngleUnit::deg));
      }
      if (p.zenith_rad) {
        land += fmt::format(" zenithAngle=\"{}\"", *p.zenith_rad);
        job += fmt::format("<VerticalCircle>{}</VerticalCircle>", from_rad(*p.zenith_rad, AngleUnit::deg));
      }
      if (p.distance_m) {
        land += fmt::format(" slopeDistance=\"{}\"", *p.distance_m);
        job += fmt::format("<EDMDistance>{}</EDMDistance>", *p.distance_m + 0.0344);
      }
      land += fmt::format("><TargetPoint name=\"{}\"/></RawObservation>\n", p.target);
      job += fmt::format("</Circle><StationID>i{}</StationID><TargetID>t</TargetID></PointRecord>\n", si);
    }
  }
  land += "</Survey></LandXML>\n";
  job += "</FieldBook></JOBFile>\n";
  for (bool landxml : {true, false}) {
    io::RawImport const r = landxml ? io::import_landxml(land, "w.xml") : io::import_jobxml(job, "w.jxl");
    Survey base = written;
    base.stations.clear();
    Survey const merged = io::merge_into(base, r.setups);
    ASSERT_EQ(merged.stations.size(), written.stations.size());
    for (std::size_t s = 0; s < written.stations.size(); ++s) {
      ASSERT_EQ(merged.stations[s].pointings.size(), written.stations[s].pointings.size());
      for (std::size_t k = 0; k < written.stations[s].pointings.size(); ++k) {
        Pointing const &a = written.stations[s].pointings[k], &b = merged.stations[s].pointings[k];
        EXPECT_EQ(a.target, b.target);
        if (a.distance_m) {
          EXPECT_NEAR(*a.distance_m, *b.distance_m, kImported_m);
        }
        if (a.direction_rad) {
          EXPECT_NEAR(*a.direction_rad, *b.direction_rad, kImported_rad);
        }
        if (a.zenith_rad) {
          EXPECT_NEAR(*a.zenith_rad, *b.zenith_rad, kImported_rad);
        }
      }
    }
    Result const ra = solve_survey(written), rb = solve_survey(merged);
    ASSERT_TRUE(ra.usable() && rb.usable());
    EXPECT_LT((ra.sensors[0].lever_arm_imu_m - rb.sensors[0].lever_arm_imu_m).norm(), kSameSolution_m)
        << (landxml ? "LandXML" : "JobXML");
  }
}

}  // namespace
