// Importing LandXML and Trimble JobXML (io/import_raw.hpp, io/import_xml.cpp): the specification's
// example, units, prism constants and ppm as the file says them, what is refused, and surveys
// written in both formats that import to their observations.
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

// Imported angles and distances against the values the file was written from, exactly
// representable: only the unit conversions' rounding (~1e-15 relative) remains.
constexpr double kImported_rad = 1e-12, kImported_m = 1e-12;

// Lever arms of the imported project against the same survey written by hand: the same
// observations to 1e-12, so the adjustment's own convergence limit (1e-6 m) bounds nothing
// here; agreement to 1e-9 m shows the two projects are the same.
constexpr double kSameSolution_m = 1e-9;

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
