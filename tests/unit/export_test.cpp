// The lever-arm exports (report/export.hpp): INS and ROS syntax, CSV and JSON, the FRD ↔ FLU axis
// change and vehicle-frame targets. Every number is checked against the vendors' documented syntax
// and the axis change written out, never against the code's earlier output.
#include "leverarm/report/export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/frames.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/files.hpp"
#include "support/synthetic_survey.hpp"
#include "support/van.hpp"

namespace {

using namespace leverarm;

using test::error_of;
using test::numbers;
using test::Van;
using test::van;

// The axis changes are exact up to rounding.
constexpr double kExact_m = 1e-12;

// Exports print metres with four decimals: half a unit of the last digit.
constexpr double kPrinted_m = 0.5e-4 + 1e-12;

// The FRD ↔ FLU axis change is its own inverse, and the one exports use.
TEST(Exports, AxisChangesRoundTrip) {
  Eigen::Matrix3d const flu_R_frd = frd_R(MarkerFrame::FLU);
  EXPECT_LT((flu_R_frd * flu_R_frd - Eigen::Matrix3d::Identity()).norm(), kExact_m);
  Eigen::Vector3d const v(0.5, 0.2, -1.5);  // forward, right, up 1.5 m
  EXPECT_LT((flu_R_frd * v - Eigen::Vector3d(0.5, -0.2, 1.5)).norm(), kExact_m);
}

// In FLU axes from the IMU frame of a project of convention `frame`.
Eigen::Vector3d flu(Eigen::Vector3d const& l, MarkerFrame frame) {
  return frd_R(MarkerFrame::FLU) * frd_R(frame) * l;
}

TEST(Exports, NovatelWritesThePhaseCentresInImuAxesWithTheirSd) {
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    Van const v = van(frame);
    report::Exported const e = report::export_lever_arms(v.result, report::ExportTarget::novatel);
    // OEM7 syntax: SETINSTRANSLATION type x y z [sx sy sz] [input frame].
    std::regex const line(R"(SETINSTRANSLATION ANT([12])( -?[0-9]+\.[0-9]{4}){6} IMUBODY)");
    std::istringstream in(e.text);
    std::string l;
    int count = 0;
    while (std::getline(in, l)) {
      if (l.rfind("SETINSROTATION RBV ", 0) == 0) continue;  // the mounting (export_mounting_test)
      std::smatch m;
      ASSERT_TRUE(std::regex_match(l, m, line)) << l;
      SensorResult const& s = v.result.sensors[static_cast<std::size_t>(std::stoi(m[1]) - 1)];
      std::vector<double> const n = numbers(l.substr(l.find("ANT") + 4));
      ASSERT_EQ(n.size(), 6U);
      Eigen::Vector3d const sd = (s.cov_apriori_imu * v.result.variance_factor()).diagonal().cwiseSqrt();
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(n[static_cast<std::size_t>(k)], (*s.apc_lever_arm_imu_m)[k], kPrinted_m) << l;
        // The sd rounded up to the printed 0.1 mm, never down to an exact-looking 0.0000.
        double const printed_sd = n[static_cast<std::size_t>(k) + 3];
        EXPECT_GE(printed_sd, sd[k] - 1e-10) << l;
        EXPECT_LT(printed_sd - sd[k], 1e-4) << l;
        EXPECT_GT(printed_sd, 0.0) << l;
      }
      ++count;
    }
    EXPECT_EQ(count, 2);
    ASSERT_EQ(e.warnings.size(), 1U);  // SPAN has no field for the odometer
    EXPECT_NE(e.warnings[0].find("(odometer) is not written"), std::string::npos) << e.warnings[0];
  }
}

TEST(Exports, RosWritesTheReferencePointsInRep103Axes) {
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    Van const v = van(frame);
    std::string const tf = report::export_lever_arms(v.result, report::ExportTarget::ros_tf).text;
    std::regex const line(
        R"(ros2 run tf2_ros static_transform_publisher --x (\S+) --y (\S+) --z (\S+) --roll 0 --pitch 0 --yaw 0 --frame-id imu_link --child-frame-id ([A-Za-z0-9_]+))");
    std::istringstream in(tf);
    std::string l;
    std::size_t k = 0;
    for (; std::getline(in, l); ++k) {
      std::smatch m;
      ASSERT_TRUE(std::regex_match(l, m, line)) << l;
      ASSERT_LT(k, v.result.sensors.size());
      Eigen::Vector3d const want = flu(v.result.sensors[k].lever_arm_imu_m, frame);
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(std::stod(m[static_cast<std::size_t>(a) + 1]), want[a], kPrinted_m) << l;
      EXPECT_EQ(m[4].str(), v.result.sensors[k].name + "_link");
    }
    EXPECT_EQ(k, v.result.sensors.size());
    std::string const urdf = report::export_lever_arms(v.result, report::ExportTarget::ros_urdf).text;
    std::regex const origin(R"x(<origin xyz="(\S+) (\S+) (\S+)" rpy="0 0 0"/>)x");
    k = 0;
    for (auto it = std::sregex_iterator(urdf.begin(), urdf.end(), origin); it != std::sregex_iterator();
         ++it, ++k) {
      Eigen::Vector3d const want = flu(v.result.sensors[k].lever_arm_imu_m, frame);
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(std::stod((*it)[static_cast<std::size_t>(a) + 1]), want[a], kPrinted_m);
    }
    EXPECT_EQ(k, v.result.sensors.size());
    EXPECT_EQ(urdf.find("<parent link=\"imu_link\"/>") != std::string::npos, true);
  }
}

TEST(Exports, UbloxWritesWholeCentimetresOfTheFirstAntennaAndTheOdometerInFlu) {
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    Van const v = van(frame);
    report::Exported const e = report::export_lever_arms(v.result, report::ExportTarget::ublox);
    std::regex const line(R"((CFG-SFIMU-IMU2ANT_LA|CFG-SFODO-IMU2VRP_LA)_([XYZ]) (-?[0-9]+))");
    std::istringstream in(e.text);
    std::string l;
    int count = 0;
    while (std::getline(in, l)) {
      if (l.find("_LA_") == std::string::npos) continue;  // the mounting keys (export_mounting_test)
      std::smatch m;
      ASSERT_TRUE(std::regex_match(l, m, line)) << l;
      bool const antenna = m[1] == "CFG-SFIMU-IMU2ANT_LA";
      SensorResult const& s = v.result.sensors[antenna ? 0 : 2];
      // The installation frame: the vehicle's (here the marker frame's) axes, forward-left-up.
      Eigen::Vector3d const want = flu(
          v.result.imu_R_vehicle.transpose() * (antenna ? *s.apc_lever_arm_imu_m : s.lever_arm_imu_m), frame);
      int const axis = m[2].str()[0] - 'X';
      EXPECT_EQ(std::stoi(m[3]), static_cast<int>(std::lround(want[axis] * 100.0))) << l;
      ++count;
    }
    EXPECT_EQ(count, 6);
    // Millimetre-level sds against centimetre rounding: warned; and GNSS2 is not written.
    bool rounding = false, second = false;
    for (auto const& w : e.warnings) {
      rounding = rounding || w.find("whole centimetres") != std::string::npos;
      second = second || w.find(v.result.sensors[1].name + " (gnss) is not written") != std::string::npos;
    }
    EXPECT_TRUE(rounding);
    EXPECT_TRUE(second);
  }
}

// VectorNav: every line's checksum recomputed (the numbers in every mounting:
// export_mounting_test); an IMU-axes target takes the IMU's axes as they are, in an FLU project
// too (no axis change).
TEST(Exports, VectornavChecksumsAndImuAxesInAnFluProject) {
  Van const v = van(MarkerFrame::FLU);
  auto const& s = v.result.sensors;
  std::string const vn = report::export_lever_arms(v.result, report::ExportTarget::vectornav).text;
  std::istringstream in(vn);
  std::string l;
  int lines = 0;
  while (std::getline(in, l)) {
    ASSERT_EQ(l.front(), '$');
    auto const star = l.find('*');
    unsigned sum = 0;
    for (char c : l.substr(1, star - 1)) sum ^= static_cast<unsigned char>(c);
    EXPECT_EQ(std::stoul(l.substr(star + 1), nullptr, 16), sum) << l;
    if (l.rfind("$VNWRG,57,", 0) == 0 || l.rfind("$VNWRG,93,", 0) == 0) {
      std::vector<double> const x = numbers(l.substr(10, star - 10));
      Eigen::Vector3d const want =
          l[7] == '5' ? *s[0].apc_lever_arm_imu_m
                      : Eigen::Vector3d(*s[1].apc_lever_arm_imu_m - *s[0].apc_lever_arm_imu_m);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(x[static_cast<std::size_t>(a)], want[a], 2 * kPrinted_m) << l;
    }
    ++lines;
  }
  EXPECT_EQ(lines, 5);  // 26, 57, 93, WNV, RST
}

// A TF tree holds each frame once: two sensors whose names make one frame id, or a sensor named
// as the parent, are refused with both names.
TEST(Exports, RosRefusesTwoSensorsInOneFrame) {
  Van v = van(MarkerFrame::FRD);
  v.survey.sensors[0].name = "GNSS 1";
  v.survey.sensors[1].name = "GNSS_1";
  Result const r = solve_survey(v.survey);
  for (report::ExportTarget t : {report::ExportTarget::ros_tf, report::ExportTarget::ros_urdf}) {
    std::string const e = error_of([&] { (void)report::export_lever_arms(r, t); });
    EXPECT_NE(e.find("sensors 'GNSS 1' and 'GNSS_1' both become the frame GNSS_1_link"), std::string::npos)
        << e;
  }
  v.survey.sensors[1].name = "imu";
  std::string const e = error_of(
      [&] { (void)report::export_lever_arms(solve_survey(v.survey), report::ExportTarget::ros_tf); });
  EXPECT_NE(e.find("sensor 'imu' would be the frame imu_link"), std::string::npos) << e;
}

TEST(Exports, CsvAndJsonCarryTheResultExactly) {
  Van const v = van(MarkerFrame::FRD);
  std::string const csv = report::export_lever_arms(v.result, report::ExportTarget::csv).text;
  std::istringstream in(csv);
  std::string header, row;
  std::getline(in, header);
  EXPECT_EQ(header.substr(0, 20), "name,type,x_m,y_m,z_");
  for (SensorResult const& s : v.result.sensors) {
    ASSERT_TRUE(std::getline(in, row));
    std::vector<std::string> cells;
    std::stringstream cs(row);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    EXPECT_EQ(cells[0], s.name);
    EXPECT_EQ(cells[1], name(s.type));
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(std::stod(cells[static_cast<std::size_t>(2 + a)]), s.lever_arm_imu_m[a]);
  }
  std::string const json = report::export_lever_arms(v.result, report::ExportTarget::json).text;
  EXPECT_NE(json.find("\"format\": \"leverarm-export/1\""), std::string::npos);
  EXPECT_NE(json.find("\"lever_arm_apc\": null"), std::string::npos);  // the odometer
}

TEST(Exports, ATargetForAntennasNeedsAGnssSensor) {
  test::SyntheticOptions opt;
  opt.seed = 5;
  Result const r = solve_survey(test::make_synthetic_survey(opt).survey);
  ASSERT_TRUE(r.usable());
  std::string const e = error_of([&] { (void)report::export_lever_arms(r, report::ExportTarget::novatel); });
  EXPECT_NE(e.find("no `type: gnss` sensor"), std::string::npos) << e;
  // Without an antenna a phase-centre target warns that it wrote the reference point.
  Survey s = test::make_synthetic_survey(opt).survey;
  s.sensors[0].type = SensorType::gnss;
  report::Exported const x = report::export_lever_arms(solve_survey(s), report::ExportTarget::novatel);
  ASSERT_EQ(x.warnings.size(), 1U);
  EXPECT_NE(x.warnings[0].find("has no `antenna`"), std::string::npos) << x.warnings[0];
}

// Vehicle-frame targets with imu.vehicle_rpy: the lever arm in the vehicle's axes, and back.
TEST(Exports, VehicleFrameRoundTripsAndAHalfTurnIsWrittenOutByHand) {
  Van v = van(MarkerFrame::FRD);
  Eigen::Vector3d const arp = v.result.sensors[0].lever_arm_imu_m;
  // A vehicle turned half round about the IMU's z: its x is the IMU's −x, its y the IMU's −y.
  v.survey.imu.vehicle_rpy_rad = Eigen::Vector3d(0.0, 0.0, kPi);
  Result r = solve_survey(v.survey);
  auto sial = [](Result const& result) {
    std::string const t = report::export_lever_arms(result, report::ExportTarget::septentrio).text;
    std::size_t const at = t.find("sial, ");
    return numbers(t.substr(at + 6, t.find('\n', at) - at - 6));
  };
  std::vector<double> n = sial(r);
  ASSERT_EQ(n.size(), 3U);
  EXPECT_NEAR(n[0], -arp.x(), kPrinted_m);
  EXPECT_NEAR(n[1], -arp.y(), kPrinted_m);
  EXPECT_NEAR(n[2], arp.z(), kPrinted_m);
  // Any attitude: vehicle → IMU with imu_R_vehicle gives the IMU-frame lever arm back.
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    Van w = van(frame);
    w.survey.imu.vehicle_rpy_rad = Eigen::Vector3d(0.1, -0.2, 1.3);
    r = solve_survey(w.survey);
    n = sial(r);
    ASSERT_EQ(n.size(), 3U);
    Eigen::Vector3d const back =
        rotation_from_rpy(*w.survey.imu.vehicle_rpy_rad) * (frd_R(frame) * Eigen::Vector3d(n[0], n[1], n[2]));
    EXPECT_LT((back - r.sensors[0].lever_arm_imu_m).norm(), 2.0 * kPrinted_m) << name(frame);
    // The vehicle attitude does not change a target in IMU axes.
    std::vector<double> const nov = numbers(report::export_lever_arms(r, report::ExportTarget::novatel).text);
    EXPECT_NEAR(nov[1], (*r.sensors[0].apc_lever_arm_imu_m).x(), kPrinted_m);  // nov[0]: ANT1's 1
  }
  // And the project file keeps it.
  Survey const again = io::parse_project(io::write_project(v.survey, AngleUnit::deg), "v.yaml");
  ASSERT_TRUE(again.imu.vehicle_rpy_rad.has_value());
  EXPECT_NEAR((*again.imu.vehicle_rpy_rad).z(), kPi, 1e-12);
}

}  // namespace
