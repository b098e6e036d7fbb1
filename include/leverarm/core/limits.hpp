#pragma once
/// @file
/// The accepted range of every number in a project file, in the key's own unit
/// (docs/format.md, "Limits"). The reader checks them with the key's position; Options::validate
/// checks the same table for programs that fill Options themselves. Bounds are physical: a
/// value outside them is a mistyped unit or exponent, not a survey.

#include <cstddef>

namespace leverarm::limits {

struct Range {
  double low = 0.0;
  double high = 0.0;
  bool zero = false;  ///< 0 is accepted too (an accuracy term that is not used)
  [[nodiscard]] constexpr bool contains(double v) const {
    return (zero && v == 0.0) || (v >= low && v <= high);
  }
};

// Standard deviations. 1 µm is a laser tracker's; a metre or a degree is no longer a measurement.
inline constexpr Range kInstrumentDistance_mm{1e-3, 1e3, true};
inline constexpr Range kDistancePpm{0.0, 1e3};
inline constexpr Range kInstrumentAngle_arcsec{1e-2, 3600.0, true};
inline constexpr Range kCentering_mm{0.0, 100.0};
inline constexpr Range kRowDistanceSigma_mm{1e-3, 1e3};
inline constexpr Range kRowAngleSigma_arcsec{1e-2, 3600.0};
inline constexpr Range kMarkerSigma_mm{1e-3, 1e3};
inline constexpr Range kTiltSigma_arcsec{1e-2, 36000.0};  // up to 10°
// Angles: a tilt beyond ±90° is not a tilt; IMU mounting angles within two turns.
inline constexpr Range kTilt_deg{-90.0, 90.0};
inline constexpr Range kImuAngle_deg{-720.0, 720.0};
// A GNSS antenna's phase-centre offset (geodetic antennas: up to ~0.2 m; a metre is a typo).
inline constexpr Range kPco_mm{-1000.0, 1000.0};
// A prism constant is a few centimetres; it must leave the corrected distance positive.
inline constexpr Range kPrismConstant_mm{-1e3, 1e3};
// Tests and estimation. Below 1e-9 the critical values leave double precision's tails; power must
// also exceed alpha (at power = alpha the MDB is zero).
inline constexpr Range kAlpha{1e-9, 0.5};
inline constexpr Range kPower{1e-9, 0.9999};
inline constexpr Range kConfidence{0.5, 0.9999};
inline constexpr Range kConvergence_mm{1e-9, 10.0};  // 1 pm: tests converge to rounding
inline constexpr Range kTuningConstant{0.5, 10.0};
inline constexpr int kMaxIterations = 10000;
// Lengths: a local survey's coordinates, and a total station's range.
inline constexpr double kMaxCoordinate_m = 1e7;
inline constexpr double kMaxDistance_m = 1e5;
// Names (markers, targets, stations, sensors): characters, no control characters.
inline constexpr std::size_t kMaxNameLength = 100;
/// The most observations a survey may hold (distances, directions, zenith angles, horizontal
/// distances, height differences, uncertain marker coordinates): 200 000 adjust, test and
/// report in under 2 s and 500 MB (docs/performance.md, "Size limits").
inline constexpr std::size_t kMaxObservations = 200000;
/// A project title: one line of printable text, shown in every report.
inline constexpr std::size_t kMaxTitleLength = 200;

}  // namespace leverarm::limits
