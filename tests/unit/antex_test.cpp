// ANTEX phase-centre offsets (io/antex.hpp) and the antennas of a project: the type means of each
// frequency, what is refused, and the phase centre in the IMU's axes. Every number is checked
// against the fixture's own text.
#include "leverarm/io/antex.hpp"

#include <gtest/gtest.h>

#include <string>

#include "leverarm/core/frames.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/files.hpp"
#include "support/van.hpp"

namespace {

using namespace leverarm;

using test::error_of;
using test::slurp;
using test::Van;
using test::van;

std::string const kAntex = std::string(LEVERARM_SOURCE_DIR) + "/tests/data/antex/leverarm_test.atx";

// ANTEX gives offsets to 0.01 mm (F10.2); the fixture's numbers are read back exactly up to the
// mm → m conversion's rounding.
constexpr double kExact_m = 1e-12;

TEST(Antex, ReadsTheTypeMeanOffsetOfEachFrequency) {
  std::string const text = slurp(kAntex);
  auto pco = [&](std::string const& type, std::string const& f) {
    return io::antex_pco_neu_m(text, kAntex, type, f);
  };
  // The fixture's NORTH / EAST / UP records, in mm; the type mean, not the individual antenna 12345.
  EXPECT_LT((pco("LVA_GEODETIC1 NONE", "G01") - Eigen::Vector3d(0.61, -0.42, 88.37) * 1e-3).norm(), kExact_m);
  EXPECT_LT((pco("LVA_GEODETIC1 NONE", "G02") - Eigen::Vector3d(0.18, 0.27, 116.95) * 1e-3).norm(), kExact_m);
  EXPECT_LT((pco("LVA_GEODETIC1  LVAD", "G01") - Eigen::Vector3d(0.72, -0.35, 91.04) * 1e-3).norm(),
            kExact_m);
  // No radome written: NONE, ANTEX's spelling.
  EXPECT_LT((pco("LVA_PATCH", "G01") - Eigen::Vector3d(-0.80, 1.10, 24.60) * 1e-3).norm(), kExact_m);
}

TEST(Antex, SaysWhatTheFileHasWhenTheAntennaOrFrequencyIsMissing) {
  std::string const text = slurp(kAntex);
  std::string e = error_of([&] { (void)io::antex_pco_neu_m(text, "x.atx", "LVA_GEODETIC2 NONE", "G01"); });
  EXPECT_NE(e.find("is not in this file"), std::string::npos) << e;
  EXPECT_NE(e.find("LVA_GEODETIC1 NONE"), std::string::npos) << e;
  EXPECT_EQ(e.find("BLOCK IIF"), std::string::npos) << "satellite antennas are not offered: " << e;
  e = error_of([&] { (void)io::antex_pco_neu_m(text, "x.atx", "LVA_PATCH NONE", "G02"); });
  EXPECT_NE(e.find("no frequency G02"), std::string::npos) << e;
  EXPECT_NE(e.find("G01"), std::string::npos) << e;
  e = error_of([&] { (void)io::antex_pco_neu_m("not an antex file\n", "x.atx", "LVA_PATCH", "G01"); });
  EXPECT_NE(e.find("not an ANTEX file"), std::string::npos) << e;
  std::string broken = text;
  broken.replace(broken.find("     -0.80"), 10, "      abc ");
  e = error_of([&] { (void)io::antex_pco_neu_m(broken, "x.atx", "LVA_PATCH", "G01"); });
  EXPECT_NE(e.find("x.atx:"), std::string::npos) << e;
  EXPECT_NE(e.find("NORTH / EAST / UP"), std::string::npos) << e;
}

// An individual calibration (a serial number) is another antenna, never taken for the type mean;
// two differing type means, or an offset beyond a metre, are refused at the ANTEX line.
TEST(Antex, TypeMeansOnlyOnceEachAndWithinAMetre) {
  std::string const text = slurp(kAntex);
  auto pco = [](std::string const& t) {
    return io::antex_pco_neu_m(t, "x.atx", "LVA_GEODETIC1 NONE", "G01");
  };
  // Without its type mean, the type's individual calibration (serial 12345) is not used.
  std::string no_mean = text;
  no_mean.replace(no_mean.find("LVA_GEODETIC1   NONE      "), 26, "LVA_GEODETIC2   NONE      ");
  std::string e = error_of([&] { (void)pco(no_mean); });
  EXPECT_NE(e.find("has only individual calibrations here (serial 12345), no type mean for G01"),
            std::string::npos)
      << e;
  // A second, different type mean of the same antenna.
  std::size_t const from = text.find(
      "                                                            START OF ANTENNA\nLVA_GEODETIC1   NONE    "
      "  ");
  std::size_t const to = text.find("END OF ANTENNA", from) + std::string("END OF ANTENNA\n").size();
  ASSERT_NE(from, std::string::npos);
  std::string block = text.substr(from, to - from);
  block.replace(block.find("      0.61"), 10, "      0.71");
  std::string twice = text + block;
  e = error_of([&] { (void)pco(twice); });
  EXPECT_NE(e.find("a second type mean for G01 that differs from the one at line 19"), std::string::npos)
      << e;
  // The same one twice is the same offset.
  EXPECT_LT((pco(text + text.substr(from, to - from)) - Eigen::Vector3d(0.61, -0.42, 88.37) * 1e-3).norm(),
            kExact_m);
  std::string huge = text;
  huge.replace(huge.find("     88.37"), 10, "    1e+300");
  e = error_of([&] { (void)pco(huge); });
  EXPECT_NE(e.find("x.atx:19:"), std::string::npos) << e;
  EXPECT_NE(e.find("outside ±1000 mm"), std::string::npos) << e;
}

// Names from an ANTEX file reach a message escaped.
TEST(Antex, NamesInItsListsAreEscaped) {
  std::string text = slurp(kAntex);
  text.replace(text.find("LVA_PATCH       "), 16, "LVA\x1b[2JPATCH    ");
  std::string const e = error_of([&] { (void)io::antex_pco_neu_m(text, "x.atx", "NOPE NONE", "G01"); });
  EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
  EXPECT_NE(e.find("LVA\\x1B[2JPATCH"), std::string::npos) << e;
}

TEST(Antennas, PhaseCentreIsArpPlusPcoWithTheAntennasUpAlongTheImusUp) {
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    Van const v = van(frame);
    ASSERT_TRUE(v.result.usable()) << v.result.adjustment.summary.message;
    SensorResult const& g = v.result.sensors[0];
    ASSERT_TRUE(g.apc_lever_arm_imu_m.has_value());
    // Written out per convention (M37a): FRD (n, e, −u), FLU (n, −e, u).
    Eigen::Vector3d const pco = frame == MarkerFrame::FRD ? Eigen::Vector3d(0.61, -0.42, -88.37) * 1e-3
                                                          : Eigen::Vector3d(0.61, 0.42, 88.37) * 1e-3;
    EXPECT_LT((*g.apc_lever_arm_imu_m - g.lever_arm_imu_m - pco).norm(), kExact_m) << name(frame);
    EXPECT_LT((g.lever_arm_imu_m - g.prism_lever_arm_imu_m - v.survey.sensors[0].offset_imu_m).norm(),
              kExact_m);
    EXPECT_FALSE(v.result.sensors[2].apc_lever_arm_imu_m.has_value());
  }
}

TEST(Antennas, ProjectFileReadsAnAntexEntryRelativeToItself) {
  Survey const s = io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
  ASSERT_TRUE(s.sensors[0].antenna.has_value());
  EXPECT_LT((s.sensors[0].antenna->pco_neu_m - Eigen::Vector3d(0.61, -0.42, 88.37) * 1e-3).norm(), kExact_m);
  ASSERT_TRUE(s.sensors[1].antenna.has_value());
  EXPECT_LT((s.sensors[1].antenna->pco_neu_m - Eigen::Vector3d(-0.8, 1.1, 24.6) * 1e-3).norm(), kExact_m);
  // And the written project stands alone: the offset itself, not the ANTEX path.
  Survey const again = io::parse_project(io::write_project(s, s.angle_unit), "/elsewhere/written.yaml");
  EXPECT_LT((again.sensors[0].antenna->pco_neu_m - s.sensors[0].antenna->pco_neu_m).norm(), kExact_m);
}

TEST(Antennas, BadAntennaEntriesAreRefusedWithTheFix) {
  std::string const base = slurp(std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
  auto with = [&](std::string const& from, std::string const& to) {
    std::string t = base;
    t.replace(t.find(from), from.size(), to);
    return error_of([&] {
      (void)io::parse_project(t, std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
    });
  };
  EXPECT_NE(with("LVA_GEODETIC1 NONE", "LVA_GEODETIC9 NONE").find("is not in this file"), std::string::npos);
  EXPECT_NE(with("frequency: G01", "frequency: G05").find("no frequency G05"), std::string::npos);
  EXPECT_NE(with("antennas/leverarm_demo.atx", "antennas/missing.atx").find("missing.atx"),
            std::string::npos);
  EXPECT_NE(with("{pco_mm: [-0.8, 1.1, 24.6]}", "{pco_mm: [1, 2]}").find("[north, east, up]"),
            std::string::npos);
  EXPECT_NE(with("type: odometer}", "type: odometer, antenna: {pco_mm: [0, 0, 1]}}").find("type: gnss"),
            std::string::npos);
  // The antenna's own axes (Eq. M58): a zero direction, a north along the axis, an axis along the
  // vehicle's x without a north.
  std::string const pco = "{pco_mm: [-0.8, 1.1, 24.6]}";
  std::string e = with(pco, "{pco_mm: [-0.8, 1.1, 24.6], axis: [0, 0, 0]}");
  EXPECT_NE(e.find("antenna axis: a direction needs a length"), std::string::npos) << e;
  EXPECT_NE(e.find("van_two_stations.yaml:"), std::string::npos) << e;
  e = with(pco, "{pco_mm: [-0.8, 1.1, 24.6], axis: [0, 1, 0], north: [0, 2, 0.1]}");
  EXPECT_NE(e.find("north: within 30 degrees of the antenna's axis"), std::string::npos) << e;
  e = with(pco, "{pco_mm: [-0.8, 1.1, 24.6], axis: [1, 0, 0.1]}");
  EXPECT_NE(e.find("give `north: [x, y, z]`"), std::string::npos) << e;
  e = with(pco, "{pco_mm: [-0.8, 1.1, 24.6], north: [0, 0, -1]}");
  EXPECT_NE(e.find("within 30 degrees of the antenna's up"), std::string::npos) << e;
  e = with(pco, "{pco_mm: [-0.8, 1.1, 24.6], axis: up}");
  EXPECT_NE(e.find("expected a direction [x, y, z] in vehicle axes"), std::string::npos) << e;
}

// A written project keeps the antenna's axes.
TEST(Antennas, AxisAndNorthRoundTripThroughAWrittenProject) {
  std::string text = slurp(std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
  std::string const pco = "{pco_mm: [-0.8, 1.1, 24.6]}";
  text.replace(text.find(pco), pco.size(), "{pco_mm: [-0.8, 1.1, 24.6], axis: [0, 2, 0], north: [1, 0, 0]}");
  Survey const s =
      io::parse_project(text, std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
  ASSERT_TRUE(s.sensors[1].antenna->axis_vehicle.has_value());
  EXPECT_LT((*s.sensors[1].antenna->axis_vehicle - Eigen::Vector3d(0, 1, 0)).norm(), kExact_m);
  Survey const again = io::parse_project(io::write_project(s, s.angle_unit), "/elsewhere/written.yaml");
  EXPECT_LT((*again.sensors[1].antenna->axis_vehicle - Eigen::Vector3d(0, 1, 0)).norm(), kExact_m);
  EXPECT_LT((*again.sensors[1].antenna->north_vehicle - Eigen::Vector3d(1, 0, 0)).norm(), kExact_m);
}

}  // namespace
