#include "leverarm/report/findings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "leverarm/core/angle.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm {

namespace report {

namespace {

std::string plural(double count, char const* word) {
  return fmt::format("{} {}{}", count, word, count == 1.0 ? "" : "s");
}

// What the components of one owner are called in a sentence: "orientation", "position (x, z)".
std::string component_words(std::vector<int> const& components, bool station) {
  std::string axes;
  bool orientation = false;
  for (int c : components) {
    if (c == 3) {
      orientation = true;
    } else {
      axes += (axes.empty() ? "" : ", ") + std::string(1, "xyz"[c]);
    }
  }
  std::string words;
  if (!axes.empty()) words = axes.size() == 7 ? "position" : "position (" + axes + ")";
  if (orientation && station) words += words.empty() ? "orientation" : " and orientation";
  return words;
}

std::string undetermined(Finding const& f, model::Network const& net) {
  switch (f.subject) {
    case Finding::Subject::station: {
      double const seen = f.value("markers_seen").value_or(0.0);
      std::string const reason =
          seen == 0.0 ? "it sees no marker with a direction"
          : seen == 1.0
              ? "it sees one marker (or several at the same place); it needs two at different places"
          : f.value("markers_on_a_line").value_or(0.0) > 0.0
              ? (f.value("line_vertical").value_or(0.0) > 0.0
                     ? "its markers lie on one vertical line, and the station can turn about it unseen; "
                       "observe "
                       "a marker off that line"
                     : "its markers lie on one line, and the station can turn about it unseen; observe a "
                       "marker "
                       "off that line")
              : "its markers do not fix it: observe more markers, spread around the station's view";
      std::string const what = component_words(f.components, true);
      return fmt::format("station {}: its {} {} not determined: {}", net.stations()[f.index].name, what,
                         what.find(" and ") != std::string::npos ? "are" : "is", reason);
    }
    case Finding::Subject::point:
      return fmt::format(
          "point {}: its {} is not determined: it has {}, {} and {} from {}; it needs a distance, direction "
          "and zenith angle from one station, or directions and zenith angles from two",
          net.points()[f.index].name, component_words(f.components, false),
          plural(f.value("directions").value_or(0.0), "direction"),
          plural(f.value("zeniths").value_or(0.0), "zenith angle"),
          plural(f.value("distances").value_or(0.0), "distance"),
          plural(f.value("stations").value_or(0.0), "station"));
    case Finding::Subject::tilt: {
      bool const both = f.components.size() == 2;
      bool const roll = !both && f.components.front() == 0;
      return fmt::format(
          "tilt: the marker frame's {} not determined by the markers: a rotation about {} changes no "
          "observation (markers in one line along an axis leave the rotation about it free); observe the "
          "tilt (`tilt: {{roll, pitch, sigma}}`) or add markers off that line",
          both   ? "roll and pitch are"
          : roll ? "roll is"
                 : "pitch is",
          both   ? "a horizontal axis"
          : roll ? "the x axis"
                 : "the y axis");
    }
    case Finding::Subject::more_stations:
      return fmt::format("... and {} more stations", f.index);
    case Finding::Subject::more_points:
      return fmt::format("... and {} more points", f.index);
    case Finding::Subject::none:
      break;
  }
  return "the observations do not determine every unknown";
}

std::string observation_list(std::vector<std::size_t> const& observations, model::Network const& net,
                             bool with_target) {
  std::string list;
  for (std::size_t i : observations) {
    auto const& o = net.observations()[i];
    list += fmt::format("{}#{} {}", list.empty() ? "" : ", ", i + 1, model::name(o.kind));
    if (o.polar()) {
      list += with_target
                  ? fmt::format(" {} -> {}", net.stations()[o.station].name, net.points()[o.point].name)
                  : fmt::format(" from {}", net.stations()[o.station].name);
    }
  }
  return list;
}

}  // namespace

std::string describe(Finding const& f, model::Network const& net) {
  switch (f.kind) {
    case FindingKind::undetermined:
      return undetermined(f, net);
    case FindingKind::not_converged:
    case FindingKind::too_large:
      return f.message;
    case FindingKind::not_placed:
      if (f.subject == Finding::Subject::station) {
        return fmt::format(
            "hint: station {}: cannot be placed in closed form: that needs distances, directions and zenith "
            "angles to at least two points of known position (markers, or targets with approximate "
            "coordinates)",
            net.stations()[f.index].name);
      }
      return fmt::format(
          "hint: point {}: cannot be placed in closed form: that needs a distance, direction and zenith "
          "angle from one placed station, or directions and zenith angles from two",
          net.points()[f.index].name);
    case FindingKind::weak_tilt:
      return fmt::format(
          "tilt: the markers lie within {:.1f} mm (RMS) of one line, so with {:.1f} mm distances the "
          "rotation "
          "about that line is determined only to about {:.0f} degrees and the iteration cannot settle; "
          "observe the tilt (`tilt: {{roll, pitch, sigma}}`) or add markers off that line",
          f.value("offset_m").value_or(0.0) * 1e3, f.value("sigma_m").value_or(0.0) * 1e3,
          std::min(f.value("roll_sd_rad").value_or(0.0), kPi) * 180.0 / kPi);
    case FindingKind::uncontrolled: {
      auto const& point = net.points()[f.index];
      bool const is_target = point.role == model::Point::Role::target;
      std::size_t const n = f.observations.size();
      return fmt::format(
          "{} {}: {} ({}) {} redundancy 0: a blunder there would be invisible to every test and would move "
          "{} by its full effect. {}",
          is_target ? "target" : "marker", point.name, plural(static_cast<double>(n), "observation"),
          observation_list(f.observations, net, false), n == 1 ? "has" : "have",
          is_target ? "its position and lever arm" : "the solution",
          is_target ? "To control it, observe it from a second station, or measure it again in face two "
                      "(each repeated pointing gives the tests something to compare)."
                    : "Observe it from a second station or repeat the pointing.");
    }
    case FindingKind::many_outliers:
      return fmt::format(
          "{} of {} tested observations fail the w-test: that many blunders are unlikely. It points at a "
          "model error: a priori standard deviations too small (see the variance components), a tilted "
          "casing (try `tilt: free`) or marker coordinates off (give them a `sigma_mm`).",
          f.value("flagged").value_or(0.0), f.value("tested").value_or(0.0));
    case FindingKind::poorly_controlled:
      return fmt::format(
          "{} observation{} poorly controlled (redundancy below {}: a blunder there shows in its residual at "
          "less than a tenth of its size): {}.",
          f.observations.size(), f.observations.size() == 1 ? " is" : "s are", stats::kPoorlyControlled,
          observation_list(f.observations, net, true));
    case FindingKind::snooping_stopped:
      return fmt::format(
          "data snooping stopped: removing observation #{} (|w| = {:.1f}) would leave the adjustment {}",
          f.observations.front() + 1, f.value("w").value_or(0.0), f.message);
  }
  return "?";
}

std::vector<std::string> describe(std::vector<Finding> const& findings, model::Network const& net) {
  std::vector<std::string> out;
  out.reserve(findings.size());
  for (Finding const& f : findings) out.push_back(describe(f, net));
  return out;
}

std::string verdict(stats::VarianceComponent const& c) {
  if (!c.factor || !c.factor_sd)
    return fmt::format("not estimable: the group's redundancy is {:.2f} (< 1)", c.redundancy);
  double const scale = std::sqrt(*c.factor);
  if (c.realistic)
    return fmt::format("a priori σ realistic (estimated factor {:.2f} ± {:.2f} on σ²)", *c.factor,
                       *c.factor_sd);
  if (*c.factor > 1.0) return fmt::format("a priori σ too optimistic: the data suggest σ × {:.2f}", scale);
  return fmt::format("a priori σ too pessimistic: the data suggest σ × {:.2f}", scale);
}

std::vector<std::string> undetermined_lines(std::vector<std::vector<std::size_t>> const& sets,
                                            model::Network const& net) {
  std::vector<std::string> lines;
  for (auto const& set : sets) {
    std::map<std::string, std::string> by_owner;
    std::vector<std::string> order;
    for (std::size_t j : set) {
      std::string const label = net.describe(j);
      auto const colon = label.find(": ");
      std::string const owner = label.substr(0, colon), what = label.substr(colon + 2);
      if (!by_owner.count(owner)) order.push_back(owner);
      std::string& list = by_owner[owner];
      list += list.empty() ? what : ", " + what;
    }
    std::string line;
    for (std::string const& owner : order)
      line += (line.empty() ? "" : "; ") + owner + ": " + by_owner[owner];
    lines.push_back(line);
  }
  return lines;
}

}  // namespace report
}  // namespace leverarm
