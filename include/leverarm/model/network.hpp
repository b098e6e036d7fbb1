#pragma once
/// @file
/// The adjustment's functional and stochastic model (docs/method.md §3–§4): the survey's unknowns
/// laid out in one parameter vector x, and its measurements as scalar observations l with a priori
/// σ. Built once from a `Survey`; `linearize` evaluates f(x) and the Jacobian A = ∂f/∂x (Eq. M11).
///
/// Parameters, in this order (Eq. M12):
///  - per station: x, y, z [m, marker frame] and orientation ω [rad];
///  - per unknown point (every target, every marker with a σ): x, y, z [m, marker frame];
///  - when tilt is `free` or observed: roll, pitch [rad] of the marker frame (Eq. M3).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "leverarm/core/survey.hpp"

namespace leverarm::model {

enum class ObservationKind {
  distance,    ///< slant distance [m]
  direction,   ///< horizontal direction [rad]
  zenith,      ///< zenith angle [rad]
  coordinate,  ///< a weighted marker's known coordinate [m] (Eq. M13)
  tilt,        ///< an observed roll or pitch [rad] (Eq. M14)
};
[[nodiscard]] char const* name(ObservationKind kind);

/// One scalar observation.
struct Observation {
  ObservationKind kind = ObservationKind::distance;
  std::size_t station = 0;  ///< polar kinds: index into Network::stations
  std::size_t point = 0;    ///< polar and coordinate kinds: index into Network::points
  int axis = 0;             ///< coordinate: 0 x, 1 y, 2 z; tilt: 0 roll, 1 pitch
  double value = 0.0;       ///< reduced to face one (Eq. M8), prism constant applied (Eq. M9)
  double as_read = 0.0;     ///< the value as written in the file (SI)
  bool face_two = false;
  double sigma_base = 0.0;   ///< a priori σ without centring [m or rad] (Eq. M10)
  double centering_m = 0.0;  ///< target-centring σ, turned into an angle at the sight length
  SourceLocation where;
  [[nodiscard]] bool polar() const {
    return kind == ObservationKind::distance || kind == ObservationKind::direction ||
           kind == ObservationKind::zenith;
  }
  /// +1, or −1 for a face-two zenith angle: residuals are shown in the sense of the value as read,
  /// and z_II = 2π − z runs opposite to the face-one value (Eq. M8).
  [[nodiscard]] double as_read_sign() const {
    return kind == ObservationKind::zenith && face_two ? -1.0 : 1.0;
  }
  [[nodiscard]] bool angular() const {
    return kind == ObservationKind::direction || kind == ObservationKind::zenith ||
           kind == ObservationKind::tilt;
  }
};

struct Point {
  enum class Role { fixed_marker, weighted_marker, target };
  std::string name;
  Role role = Role::target;
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();  ///< marker's coordinates, or target's approximation
  bool has_approx = false;                          ///< xyz_m of a target is meaningful
  std::optional<std::size_t> parameter;             ///< index of its x in the parameter vector
  SourceLocation where;
};

struct Station {
  std::string name;
  std::optional<Eigen::Vector3d> approx_m;
  std::size_t parameter = 0;  ///< index of its x; y, z, ω follow
  SourceLocation where;
};

/// What a parameter is, for labels and messages.
struct ParameterInfo {
  enum class Owner { station, point, tilt };
  Owner owner = Owner::station;
  std::size_t index = 0;  ///< station or point index
  int component = 0;      ///< 0–2 x, y, z; 3 orientation; tilt: 0 roll, 1 pitch
  [[nodiscard]] bool angular() const { return owner == Owner::tilt || component == 3; }
};

struct Linearization {
  Eigen::VectorXd computed;  ///< f(x)
  Eigen::MatrixXd J;         ///< A = ∂f/∂x, rows = observations, columns = parameters
  Eigen::VectorXd sigma;     ///< a priori σ at this geometry (Eq. M10)
};

class Network {
 public:
  /// Builds the model. Throws InputError (with the file and line) for a pointing to an unknown
  /// point, a row that measures nothing, or a value out of its range.
  static Network from_survey(Survey const& survey);

  [[nodiscard]] std::vector<Point> const& points() const { return points_; }
  [[nodiscard]] std::vector<Station> const& stations() const { return stations_; }
  [[nodiscard]] std::vector<Observation> const& observations() const { return observations_; }
  [[nodiscard]] std::vector<ParameterInfo> const& parameters() const { return parameters_; }
  [[nodiscard]] std::size_t parameter_count() const { return parameters_.size(); }
  [[nodiscard]] MarkerFrame frame() const { return frame_; }
  /// The file's tilt setting: mode and, when observed, the observed roll and pitch.
  [[nodiscard]] Tilt const& tilt_setting() const { return tilt_; }
  [[nodiscard]] std::optional<std::size_t> tilt_parameter() const { return tilt_parameter_; }
  [[nodiscard]] std::optional<std::size_t> find_point(std::string const& name) const;

  /// "station TS2: orientation", "point Reflector: z", "tilt: roll".
  [[nodiscard]] std::string describe(std::size_t parameter) const;

  /// Marker-frame position of point `p` / station `s` in x (fixed markers: their coordinates).
  [[nodiscard]] Eigen::Vector3d point_position(Eigen::VectorXd const& x, std::size_t p) const;
  [[nodiscard]] Eigen::Vector3d station_position(Eigen::VectorXd const& x, std::size_t s) const;
  [[nodiscard]] double orientation(Eigen::VectorXd const& x, std::size_t s) const;
  /// Roll and pitch in x (level: 0; observed but not in x: never, they are parameters then).
  [[nodiscard]] Eigen::Vector2d tilt(Eigen::VectorXd const& x) const;
  [[nodiscard]] Eigen::Matrix3d level_R_marker(Eigen::VectorXd const& x) const;

  /// f(x), A and σ (Eqs. M5–M14).
  [[nodiscard]] Linearization linearize(Eigen::VectorXd const& x) const;
  /// v = f(x) − l for every observation, angles wrapped into (−π, π] (Eq. M15).
  [[nodiscard]] Eigen::VectorXd residuals(Eigen::VectorXd const& computed) const;

 private:
  std::vector<Point> points_;
  std::vector<Station> stations_;
  std::vector<Observation> observations_;
  std::vector<ParameterInfo> parameters_;
  MarkerFrame frame_ = MarkerFrame::FRD;
  Tilt tilt_;
  std::optional<std::size_t> tilt_parameter_;
};

}  // namespace leverarm::model
