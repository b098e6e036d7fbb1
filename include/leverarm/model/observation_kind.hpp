#pragma once
/// @file
/// The kinds of observation (docs/method.md Eqs. M5–M11). Each polar kind is one file under src/model/kinds/:
/// its observation equation f, the gradient of f and its a priori variance model. A *polar*
/// kind is a function of the sight d = level_R_marker · (p − s) from a station to a point
/// (Eq. M4), and for directions of the station's orientation ω; a *parameter* kind observes one
/// parameter block directly (a marker's drawing coordinates, an observed tilt).
///
/// Adding a kind: its file under src/model/kinds/, an enumerator, its model's declaration and an
/// entry in polar_kind here, and the reader key that fills it (io/read_stations.cpp).

#include <Eigen/Core>

#include "leverarm/model/observation_equations.hpp"

namespace leverarm::model {

enum class ObservationKind {
  distance,    ///< slant distance [m] (Eq. M5)
  direction,   ///< horizontal direction [rad] (Eq. M6)
  zenith,      ///< zenith angle [rad] (Eq. M7)
  hdist,       ///< horizontal distance [m] (Eq. M7a)
  dh,          ///< height of the target above the trunnion axis [m] (Eq. M7b)
  coordinate,  ///< a weighted marker's known coordinate [m] (Eq. M13)
  tilt,        ///< an observed roll or pitch [rad] (Eq. M14)
};
/// How many kinds there are (the last enumerator's value + 1), for tables indexed by kind.
inline constexpr std::size_t kObservationKindCount = static_cast<std::size_t>(ObservationKind::tilt) + 1;

struct Observation;

/// The observation equation and stochastic model of a polar kind.
struct PolarKind {
  char const* name;       ///< as in the JSON `kind`
  bool angular;           ///< value in radians (residuals wrapped into (−π, π], Eq. M15)
  bool uses_orientation;  ///< f = g(d) + ω (directions): ∂f/∂ω = 1 (Eq. M11)
  /// f(d) and ∂f/∂d of observation `o`, d the level-frame sight [m] (a zenith angle at a
  /// vertical sight is the offset from the plumb line, Eq. M7c).
  Linearized (*evaluate)(Observation const& o, Eigen::Vector3d const& d_level);
  /// The a priori variance of observation `o` at sight d (Eq. M10): its base σ (instrument or
  /// per-row, without centring) and the effect of the target centring `o.centering_m`.
  double (*variance)(Observation const& o, Eigen::Vector3d const& d_level);
};

/// The kinds' models, one per file in src/model/kinds/.
namespace kinds {
extern PolarKind const kSlantDistance;
extern PolarKind const kDirection;
extern PolarKind const kZenith;
extern PolarKind const kHorizontalDistance;
extern PolarKind const kHeightDifference;
}  // namespace kinds

/// The polar kind's model; nullptr for a parameter kind (coordinate, tilt). Inline: the model
/// asks it per observation and evaluation.
[[nodiscard]] inline PolarKind const* polar_kind(ObservationKind kind) {
  switch (kind) {
    case ObservationKind::distance:
      return &kinds::kSlantDistance;
    case ObservationKind::direction:
      return &kinds::kDirection;
    case ObservationKind::zenith:
      return &kinds::kZenith;
    case ObservationKind::hdist:
      return &kinds::kHorizontalDistance;
    case ObservationKind::dh:
      return &kinds::kHeightDifference;
    case ObservationKind::coordinate:
    case ObservationKind::tilt:
      return nullptr;
  }
  return nullptr;
}
/// "distance", "direction", "zenith", "hdist", "dh", "coordinate", "tilt".
[[nodiscard]] char const* name(ObservationKind kind);
/// True for kinds measured in radians.
[[nodiscard]] inline bool angular(ObservationKind kind) {
  if (PolarKind const* polar = polar_kind(kind)) return polar->angular;
  return kind == ObservationKind::tilt;
}

}  // namespace leverarm::model
