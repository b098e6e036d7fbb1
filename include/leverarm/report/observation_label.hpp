#pragma once
/// @file
/// One observation as the reports name it: its number, kind, station, target and line, formed
/// in one place (observation_label) and written in the few forms the reports use.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "leverarm/core/angle.hpp"
#include "leverarm/model/network.hpp"

namespace leverarm::report {

/// The names are views into the network, which must outlive the label.
struct ObservationLabel {
  std::size_t number = 0;  ///< 1-based, as every report numbers a row
  model::ObservationKind kind{};
  std::string_view kind_name;
  std::optional<std::size_t> station;  ///< a station observation's (polar kinds) set-up
  std::string_view station_name;       ///< empty without a station
  std::size_t point = 0;               ///< the point observed, or whose coordinate it is
  std::string_view point_name;
  int axis = 0;           ///< coordinate: x, y, z; tilt: roll, pitch; vertical sight: x, y
  bool vertical = false;  ///< a vertical sight's component row (Eq. M7c)
  bool angular = false;
  int line = 0;  ///< in the project file

  /// "#12 zenith S1 -> M7 (line 45)", "#3 coordinate M1 x (line 9)", "#74 tilt pitch (line 80)",
  /// "#20 zenith S1 -> M7 (vertical, x) (line 50)": the reports' standard form.
  [[nodiscard]] std::string text() const;
  /// Without the line and a vertical sight's axis: "#12 zenith S1 -> M7", "#74 tilt pitch".
  [[nodiscard]] std::string brief() const;
  /// Station to point whatever the kind: "#12 zenith S1 -> M7 (line 45)", "#3 coordinate  -> M1
  /// (line 9)" (the text report's snooping steps and down-weighted rows).
  [[nodiscard]] std::string route() const;
  /// In a finding's list: "#12 zenith S1 -> M7" (`with_target`) or "#12 zenith from S1"; a row of
  /// no station by its kind alone, "#3 coordinate".
  [[nodiscard]] std::string listed(bool with_target) const;
  /// A value of this observation's kind with its unit and sign: "+17.4 mm", "+0.04520 gon".
  [[nodiscard]] std::string quantity(double value, AngleUnit unit) const;
};

/// Observation i (0-based) of `network`.
[[nodiscard]] ObservationLabel observation_label(std::size_t i, model::Network const& network);

/// An angle with its unit, to 5 decimals (6 in rad), signed or not: "+0.04520 gon".
[[nodiscard]] std::string angle_text(double value_rad, AngleUnit unit, bool sign);

}  // namespace leverarm::report
