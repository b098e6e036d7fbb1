// Importing Leica GSI files (io/import_raw.hpp, io/import_gsi.cpp): the specification's examples,
// every unit code, real instruments' blocks, what is refused, and a survey written as GSI-16 that
// imports to its observations. Every number is checked against the GSI words it was made from.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/io/import_raw.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/files.hpp"
#include "support/synthetic_survey.hpp"

namespace {

using namespace leverarm;

using test::error_of;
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

}  // namespace
