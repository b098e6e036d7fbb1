/// @file
/// The observation label's forms (observation_label.hpp).
#include "leverarm/report/observation_label.hpp"

#include <fmt/format.h>

#include <cmath>

namespace leverarm::report {

ObservationLabel observation_label(std::size_t i, model::Network const& net) {
  model::Observation const& o = net.observations()[i];
  ObservationLabel label;
  label.number = i + 1;
  label.kind = o.kind;
  label.kind_name = model::name(o.kind);
  if (o.polar()) {
    label.station = o.station;
    label.station_name = net.stations()[o.station].name;
  }
  label.point = o.point;
  if (o.point < net.points().size()) label.point_name = net.points()[o.point].name;
  label.axis = o.axis;
  label.vertical = o.vertical;
  label.angular = o.angular();
  label.line = o.where.line;
  return label;
}

std::string ObservationLabel::text() const {
  std::string what;
  if (station) {
    what = fmt::format("{} {} -> {}{}", kind_name, station_name, point_name,
                       vertical ? (axis == 0 ? " (vertical, x)" : " (vertical, y)") : "");
  } else if (kind == model::ObservationKind::tilt) {
    what = axis == 0 ? "tilt roll" : "tilt pitch";
  } else {
    what = fmt::format("{} {} {}", kind_name, point_name, "xyz"[axis]);
  }
  return fmt::format("#{} {} (line {})", number, what, line);
}

std::string ObservationLabel::brief() const {
  // A tilt row has no station and no point: "#74 tilt pitch", not "#74 tilt  -> F1".
  if (station) return fmt::format("#{} {} {} -> {}", number, kind_name, station_name, point_name);
  if (kind == model::ObservationKind::tilt)
    return fmt::format("#{} {}", number, axis == 0 ? "tilt roll" : "tilt pitch");
  return fmt::format("#{} {} {} {}", number, kind_name, point_name, "xyz"[axis]);
}

std::string ObservationLabel::route() const {
  return fmt::format("#{} {} {} -> {} (line {})", number, kind_name, station_name, point_name, line);
}

std::string ObservationLabel::listed(bool with_target) const {
  if (!station) return fmt::format("#{} {}", number, kind_name);
  return with_target ? fmt::format("#{} {} {} -> {}", number, kind_name, station_name, point_name)
                     : fmt::format("#{} {} from {}", number, kind_name, station_name);
}

std::string ObservationLabel::quantity(double value, AngleUnit unit) const {
  if (angular) return angle_text(value, unit, true);
  // Tenths of a millimetre, and a finer digit below them: a dh's sd of 0.03 mm is not "0.0 mm".
  double const mm = value * 1e3;
  int const decimals = std::abs(mm) >= 0.1 || mm == 0.0 ? 1 : std::abs(mm) >= 0.01 ? 2 : 3;
  return fmt::format("{:+.{}f} mm", mm, decimals);
}

std::string angle_text(double value_rad, AngleUnit unit, bool sign) {
  double const v = from_rad(value_rad, unit);
  switch (unit) {
    case AngleUnit::gon:
      return sign ? fmt::format("{:+.5f} gon", v) : fmt::format("{:.5f} gon", v);
    case AngleUnit::deg:
      return sign ? fmt::format("{:+.5f} deg", v) : fmt::format("{:.5f} deg", v);
    case AngleUnit::rad:
      break;
  }
  return sign ? fmt::format("{:+.6f} rad", v) : fmt::format("{:.6f} rad", v);
}

}  // namespace leverarm::report
