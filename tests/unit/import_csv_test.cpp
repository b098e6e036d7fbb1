// Importing CSV files of observations (io/import_raw.hpp, io/import_csv.cpp): named columns and
// units, what is refused, and a survey written as CSV that imports exactly.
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

// Imported angles and distances against the values the file was written from, exactly
// representable: only the unit conversions' rounding (~1e-15 relative) remains.
constexpr double kImported_rad = 1e-12, kImported_m = 1e-12;

// Lever arms of the imported project against the same survey written by hand: the same
// observations to 1e-12, so the adjustment's own convergence limit (1e-6 m) bounds nothing
// here; agreement to 1e-9 m shows the two projects are the same.
constexpr double kSameSolution_m = 1e-9;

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

}  // namespace
