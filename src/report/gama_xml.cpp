/// @file
/// The `gama-xml` export (gama_xml.hpp): the survey as a GNU Gama gama-local document, in the
/// syntax of gama-local's XML input (docs/exports.md "`gama-xml`, `csv`, `json`";
/// docs/validation.md §9), one function per part of the document.

#include "leverarm/report/gama_xml.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <set>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/frames.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/version.hpp"

namespace leverarm::report {
namespace {

constexpr double kMmPerM = 1e3;
constexpr double kCcPerGon = 1e4;  // gama-local's angular σ: centesimal seconds

// Ten decimals of a gon (1.6e-11 rad) and 1e-8 m: the file adds no rounding that matters.
std::string gon(double rad) { return fmt::format("{:.10f}", from_rad(rad, AngleUnit::gon)); }
// σ to ten significant digits: rounded weights would move a solution with large residuals.
std::string cc(double rad) { return fmt::format("{:.10g}", from_rad(rad, AngleUnit::gon) * kCcPerGon); }
std::string mm(double m) { return fmt::format("{:.10g}", m * kMmPerM); }

// gama's (x, y, z) = (level x, level y, −level z): north = forward, east = right, z up.
Eigen::Matrix3d gama_R_marker(MarkerFrame frame) {
  return Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal() * level_R_marker(frame, 0.0, 0.0);
}

// What every part of the document reads: the result, gama's axes and the stations' point ids.
struct Document {
  Result const& result;
  model::Network const& net;
  Eigen::Matrix3d gama_R_marker;
  std::vector<std::string> station_id;

  // A point's coordinates as attributes, in gama's axes.
  [[nodiscard]] std::string xyz(Eigen::Vector3d const& marker) const {
    Eigen::Vector3d const g = gama_R_marker * marker;
    return fmt::format("x=\"{:.8f}\" y=\"{:.8f}\" z=\"{:.8f}\"", g.x(), g.y(), g.z());
  }
  // The σ of the weight leverarm used: σ/√f with a robust estimator's factor f.
  [[nodiscard]] double effective_sigma(std::size_t i) const {
    return 1.0 / std::sqrt(result.adjustment.weight[static_cast<Eigen::Index>(i)]);
  }
};

// Stations are points in gama: a name a point already has gets a suffix.
std::vector<std::string> station_ids(model::Network const& net) {
  std::set<std::string> point_names;
  for (model::Point const& p : net.points()) point_names.insert(p.name);
  std::vector<std::string> station_id;
  for (model::Station const& s : net.stations())
    station_id.push_back(point_names.count(s.name) ? s.name + "_station" : s.name);
  return station_id;
}

// The XML declaration, <network>, its description and the parameters.
std::string header(Survey const& survey) {
  std::string out =
      "<?xml version=\"1.0\" ?>\n<gama-local xmlns=\"http://www.gnu.org/software/gama/gama-local\">\n";
  out += "<network axes-xy=\"ne\" angles=\"left-handed\">\n";
  out += fmt::format(
      "<description>\n{} -- written by leverarm {} from {}. x forward, y right, z up (the level frame); "
      "markers fixed, targets and stations with leverarm's adjusted coordinates as approximations; each "
      "observation's standard deviation as leverarm weighted it; face-two pointings reduced to face one.\n"
      "</description>\n",
      markup_escaped(survey.title.empty() ? "leverarm survey" : survey.title), kVersion,
      markup_escaped(survey.source));
  out += fmt::format("<parameters sigma-apr=\"1\" conf-pr=\"{}\" tol-abs=\"1000\" sigma-act=\"apriori\" />\n",
                     survey.options.confidence);
  return out;
}

// Every point (markers fixed, the rest adjusted), then every station.
std::string points(Document const& doc) {
  model::Network const& net = doc.net;
  Eigen::VectorXd const& x = doc.result.adjustment.x;
  std::string out;
  for (std::size_t p = 0; p < net.points().size(); ++p) {
    model::Point const& pt = net.points()[p];
    std::string const id = markup_escaped(pt.name);
    if (pt.role == model::Point::Role::fixed_marker) {
      out += fmt::format("<point id=\"{}\" {} fix=\"xyz\" />\n", id, doc.xyz(pt.xyz_m));
    } else {
      out += fmt::format("<point id=\"{}\" {} adj=\"xyz\" />\n", id, doc.xyz(net.point_position(x, p)));
    }
  }
  for (std::size_t s = 0; s < net.stations().size(); ++s)
    out += fmt::format("<point id=\"{}\" {} adj=\"xyz\" />\n", markup_escaped(doc.station_id[s]),
                       doc.xyz(net.station_position(x, s)));
  return out;
}

// The observations the adjustment kept (snooping removes some): per station its polar ones in
// file order, and the markers' coordinates.
struct KeptRows {
  std::map<std::size_t, std::vector<std::size_t>> of_station;
  std::vector<std::size_t> coordinates;
};
KeptRows kept_rows(Result const& result) {
  KeptRows kept;
  model::Network const& net = result.network;
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    model::Observation const& o = net.observations()[i];
    if (result.adjustment.factor[static_cast<Eigen::Index>(i)] <= 0.0) continue;  // removed by snooping
    if (o.polar()) kept.of_station[o.station].push_back(i);
    if (o.kind == model::ObservationKind::coordinate) kept.coordinates.push_back(i);
  }
  return kept;
}

// One station's <obs> cluster (one orientation), and its height differences after it.
std::string station_cluster(Document const& doc, std::size_t s, std::vector<std::size_t> const& rows) {
  model::Network const& net = doc.net;
  std::string out = fmt::format("\n<obs from=\"{}\">\n", markup_escaped(doc.station_id[s]));
  std::string dh;
  for (std::size_t i : rows) {
    model::Observation const& o = net.observations()[i];
    double const sigma = doc.effective_sigma(i);
    std::string const to = markup_escaped(net.points()[o.point].name);
    switch (o.kind) {
      case model::ObservationKind::distance:
        out +=
            fmt::format("  <s-distance to=\"{}\" val=\"{:.8f}\" stdev=\"{}\" />\n", to, o.value, mm(sigma));
        break;
      case model::ObservationKind::direction:
        out +=
            fmt::format("  <direction to=\"{}\" val=\"{}\" stdev=\"{}\" />\n", to, gon(o.value), cc(sigma));
        break;
      case model::ObservationKind::zenith:
        // A vertical sight's two rows are one reading, 0 or π (Eq. M7c).
        if (o.vertical && o.axis == 1) break;
        out += fmt::format("  <z-angle to=\"{}\" val=\"{}\" stdev=\"{}\" />\n", to,
                           gon(o.vertical ? o.as_read : o.value), cc(sigma));
        break;
      case model::ObservationKind::hdist:
        out += fmt::format("  <distance to=\"{}\" val=\"{:.8f}\" stdev=\"{}\" />\n", to, o.value, mm(sigma));
        break;
      case model::ObservationKind::dh:
        dh += fmt::format("  <dh from=\"{}\" to=\"{}\" val=\"{:.8f}\" stdev=\"{}\" />\n",
                          markup_escaped(doc.station_id[s]), to, o.value, mm(sigma));
        break;
      default:
        break;
    }
  }
  out += "</obs>\n";
  if (!dh.empty()) out += "<height-differences>\n" + dh + "</height-differences>\n";
  return out;
}

// Markers known to their drawing tolerance: observed coordinates with a diagonal covariance
// (mm²). gama's axes are the marker axes up to sign for a level survey, so each coordinate keeps
// its axis; an axis that snooping removed is left out of the point and the matrix.
std::string coordinates(Document const& doc, std::vector<std::size_t> const& rows) {
  model::Network const& net = doc.net;
  std::map<std::size_t, std::map<int, double>> sigma_of;  // point → axis → effective σ
  for (std::size_t i : rows) {
    model::Observation const& o = net.observations()[i];
    sigma_of[o.point][o.axis] = doc.effective_sigma(i);
  }
  std::string out = "\n<coordinates>\n";
  std::string variances;
  std::size_t dim = 0;
  for (auto const& [p, axes] : sigma_of) {
    Eigen::Vector3d const g = doc.gama_R_marker * net.points()[p].xyz_m;
    out += fmt::format("  <point id=\"{}\"", markup_escaped(net.points()[p].name));
    for (auto const& [axis, sigma] : axes) {
      out += fmt::format(" {}=\"{:.8f}\"", "xyz"[axis], g[axis]);
      variances += fmt::format(" {:.10g}", sigma * sigma * kMmPerM * kMmPerM);
      ++dim;
    }
    out += " />\n";
  }
  out += fmt::format("  <cov-mat dim=\"{}\" band=\"0\">{} </cov-mat>\n</coordinates>\n", dim, variances);
  return out;
}

}  // namespace

std::string gama_local_xml(Result const& result) {
  Survey const& survey = result.survey;
  if (survey.tilt.mode != Tilt::Mode::level)
    throw Error(
        "gama-xml: gama-local has no roll and pitch parameters; the export covers levelled surveys "
        "(tilt: level) only");
  Document const doc{result, result.network, gama_R_marker(survey.frame), station_ids(result.network)};
  std::string out = header(survey);
  out += "<points-observations>\n";
  out += points(doc);
  KeptRows const kept = kept_rows(result);
  for (auto const& [s, rows] : kept.of_station) out += station_cluster(doc, s, rows);
  if (!kept.coordinates.empty()) out += coordinates(doc, kept.coordinates);
  out += "</points-observations>\n</network>\n</gama-local>\n";
  return out;
}

}  // namespace leverarm::report
