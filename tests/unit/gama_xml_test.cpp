// The GNU Gama export (report/gama_xml.hpp): every active observation in Gama's units, a tilt refused.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <string>

#include "leverarm/report/export.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/files.hpp"
#include "support/synthetic_survey.hpp"

namespace {

using namespace leverarm;

using test::error_of;

TEST(GamaXml, WritesEveryActiveObservationInGamaUnitsAndRefusesATilt) {
  test::SyntheticOptions opt;
  opt.seed = 80;
  opt.stations = 2;
  opt.face_two = true;
  opt.noise = true;
  opt.marker_sigma_m = 0.3e-3;
  Result const r = solve_survey(test::make_synthetic_survey(opt).survey);
  ASSERT_TRUE(r.usable());
  std::string const xml = report::export_lever_arms(r, report::ExportTarget::gama_xml).text;
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.Parse(xml.c_str()), tinyxml2::XML_SUCCESS) << xml.substr(0, 400);
  tinyxml2::XMLElement const* net = doc.RootElement()->FirstChildElement("network");
  ASSERT_NE(net, nullptr);
  EXPECT_STREQ(net->Attribute("axes-xy"), "ne");
  EXPECT_STREQ(net->Attribute("angles"), "left-handed");
  tinyxml2::XMLElement const* po = net->FirstChildElement("points-observations");
  std::size_t directions = 0, zeniths = 0, distances = 0, clusters = 0;
  for (auto const* obs = po->FirstChildElement("obs"); obs;
       obs = obs->NextSiblingElement("obs"), ++clusters) {
    for (auto const* o = obs->FirstChildElement(); o; o = o->NextSiblingElement()) {
      std::string const kind = o->Name();
      double const val = o->DoubleAttribute("val"), stdev = o->DoubleAttribute("stdev");
      if (kind == "direction") {
        ++directions;
        EXPECT_GE(val, 0.0);
        EXPECT_LT(val, 400.0);
        EXPECT_GT(stdev, 3.0864);  // ≥ 1″ = 3.0864 cc, plus the centring term
      } else if (kind == "z-angle") {
        ++zeniths;
        EXPECT_LT(val, 200.0) << "face two is reduced to face one";
      } else if (kind == "s-distance") {
        ++distances;
        EXPECT_GE(stdev, 1.0);  // mm
      }
    }
  }
  std::size_t want_directions = 0, want_zeniths = 0, want_distances = 0;
  for (auto const& o : r.network.observations()) {
    want_directions += o.kind == model::ObservationKind::direction;
    want_zeniths += o.kind == model::ObservationKind::zenith;
    want_distances += o.kind == model::ObservationKind::distance;
  }
  EXPECT_EQ(clusters, r.network.stations().size());
  EXPECT_EQ(directions, want_directions);
  EXPECT_EQ(zeniths, want_zeniths);
  EXPECT_EQ(distances, want_distances);
  // Uncertain markers: observed coordinates with variances in mm² (0.3 mm → 0.09).
  tinyxml2::XMLElement const* coordinates = po->FirstChildElement("coordinates");
  ASSERT_NE(coordinates, nullptr);
  EXPECT_NE(std::string(coordinates->FirstChildElement("cov-mat")->GetText()).find("0.09 0.09 0.09"),
            std::string::npos);

  opt.tilt = Tilt::Mode::free;
  opt.marker_sigma_m = 0.0;
  Result const tilted = solve_survey(test::make_synthetic_survey(opt).survey);
  std::string const e =
      error_of([&] { (void)report::export_lever_arms(tilted, report::ExportTarget::gama_xml); });
  EXPECT_NE(e.find("levelled surveys"), std::string::npos) << e;
}

}  // namespace
