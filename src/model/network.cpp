#include "leverarm/model/network.hpp"

#include <fmt/format.h>

#include <cmath>

#include "leverarm/model/observation_equations.hpp"

namespace leverarm::model {

char const* name(ObservationKind kind) {
  switch (kind) {
    case ObservationKind::distance:
      return "distance";
    case ObservationKind::direction:
      return "direction";
    case ObservationKind::zenith:
      return "zenith";
    case ObservationKind::coordinate:
      return "coordinate";
    case ObservationKind::tilt:
      return "tilt";
  }
  return "?";
}

namespace {

constexpr char const* kAxisNames[] = {"x", "y", "z", "orientation"};

double require_positive_sigma(std::optional<double> override_sigma, std::optional<double> default_sigma,
                              char const* what, char const* key, SourceLocation const& where) {
  double const sigma = override_sigma ? *override_sigma : default_sigma.value_or(0.0);
  if (!(sigma > 0.0)) {
    throw InputError(where, fmt::format("a {} is measured here but its a priori standard deviation is 0: "
                                        "give `instrument: {{{}: ...}}` or a per-row `sigma_{}`",
                                        what, key, key));
  }
  return sigma;
}

}  // namespace

Network Network::from_survey(Survey const& survey) {
  Network net;
  net.frame_ = survey.frame;
  net.tilt_ = survey.tilt;

  for (Marker const& m : survey.markers) {
    Point p;
    p.name = m.name;
    p.role = m.fixed() ? Point::Role::fixed_marker : Point::Role::weighted_marker;
    p.xyz_m = m.xyz_m;
    p.has_approx = true;
    p.where = m.where;
    net.points_.push_back(p);
  }
  for (Target const& t : survey.targets) {
    Point p;
    p.name = t.name;
    p.role = Point::Role::target;
    p.has_approx = t.approx_m.has_value();
    if (t.approx_m) p.xyz_m = *t.approx_m;
    p.where = t.where;
    net.points_.push_back(p);
  }

  // Parameter layout (Eq. M12).
  for (std::size_t s = 0; s < survey.stations.size(); ++s) {
    Station st;
    st.name = survey.stations[s].name;
    st.approx_m = survey.stations[s].approx_m;
    st.where = survey.stations[s].where;
    st.parameter = net.parameters_.size();
    for (int c = 0; c < 4; ++c) net.parameters_.push_back({ParameterInfo::Owner::station, s, c});
    net.stations_.push_back(st);
  }
  for (std::size_t p = 0; p < net.points_.size(); ++p) {
    if (net.points_[p].role == Point::Role::fixed_marker) continue;
    net.points_[p].parameter = net.parameters_.size();
    for (int c = 0; c < 3; ++c) net.parameters_.push_back({ParameterInfo::Owner::point, p, c});
  }
  if (survey.tilt.mode != Tilt::Mode::level) {
    net.tilt_parameter_ = net.parameters_.size();
    for (int c = 0; c < 2; ++c) net.parameters_.push_back({ParameterInfo::Owner::tilt, 0, c});
  }

  // Observations (Eqs. M8–M10).
  for (std::size_t s = 0; s < survey.stations.size(); ++s) {
    Setup const& setup = survey.stations[s];
    Accuracy const acc = setup.accuracy.or_else(survey.instrument);
    for (Pointing const& row : setup.pointings) {
      auto const p = net.find_point(row.target);
      if (!p) throw InputError(row.where, fmt::format("unknown point '{}'", row.target));
      if (!row.measured_anything()) {
        throw InputError(row.where,
                         fmt::format("the row for '{}' measures nothing: give a distance, direction "
                                     "or zenith angle (rows with a name only are for `leverarm plan`)",
                                     row.target));
      }
      // Face two (Eq. M8): a zenith angle beyond the half circle.
      bool const face_two = row.zenith_rad && *row.zenith_rad > kPi;
      Observation base;
      base.station = s;
      base.point = *p;
      base.face_two = face_two;
      base.centering_m = acc.centering_m.value_or(0.0);
      base.where = row.where;
      if (row.distance_m) {
        Observation o = base;
        o.kind = ObservationKind::distance;
        o.as_read = *row.distance_m;
        o.value = *row.distance_m + row.prism_constant_m;  // Eq. M9
        double const a = row.sigma_distance_m ? *row.sigma_distance_m : acc.distance_m.value_or(0.0);
        double const b = row.sigma_distance_m ? 0.0 : acc.distance_ppm.value_or(0.0) * 1e-6 * o.value;
        o.sigma_base = std::hypot(a, b);
        if (!(o.sigma_base > 0.0)) {
          throw InputError(row.where,
                           "a distance is measured here but its a priori standard deviation is 0: "
                           "give `instrument: {distance_mm: ...}` or a per-row `sigma_distance_mm`");
        }
        net.observations_.push_back(o);
      }
      if (row.direction_rad) {
        Observation o = base;
        o.kind = ObservationKind::direction;
        o.as_read = *row.direction_rad;
        o.value = face_two ? wrap_two_pi(*row.direction_rad - kPi) : *row.direction_rad;
        o.sigma_base = require_positive_sigma(row.sigma_direction_rad, acc.direction_rad, "direction",
                                              "direction_arcsec", row.where);
        net.observations_.push_back(o);
      }
      if (row.zenith_rad) {
        Observation o = base;
        o.kind = ObservationKind::zenith;
        o.as_read = *row.zenith_rad;
        o.value = face_two ? 2.0 * kPi - *row.zenith_rad : *row.zenith_rad;
        o.sigma_base = require_positive_sigma(row.sigma_zenith_rad, acc.zenith_rad, "zenith angle",
                                              "zenith_arcsec", row.where);
        net.observations_.push_back(o);
      }
    }
  }
  // Weighted markers: their drawing coordinates are observations of their parameters (Eq. M13).
  for (std::size_t m = 0; m < survey.markers.size(); ++m) {
    if (survey.markers[m].fixed()) continue;
    for (int axis = 0; axis < 3; ++axis) {
      Observation o;
      o.kind = ObservationKind::coordinate;
      o.point = m;  // markers come first in points_
      o.axis = axis;
      o.value = o.as_read = survey.markers[m].xyz_m[axis];
      o.sigma_base = survey.markers[m].sigma_m[axis];
      o.where = survey.markers[m].where;
      net.observations_.push_back(o);
    }
  }
  // Observed tilt: roll and pitch are observations of the tilt parameters (Eq. M14).
  if (survey.tilt.mode == Tilt::Mode::observed) {
    for (int axis = 0; axis < 2; ++axis) {
      Observation o;
      o.kind = ObservationKind::tilt;
      o.axis = axis;
      o.value = o.as_read = axis == 0 ? survey.tilt.roll_rad : survey.tilt.pitch_rad;
      o.sigma_base = survey.tilt.sigma_rad;
      o.where = survey.tilt.where;
      net.observations_.push_back(o);
    }
  }
  return net;
}

std::optional<std::size_t> Network::find_point(std::string const& point_name) const {
  for (std::size_t p = 0; p < points_.size(); ++p) {
    if (points_[p].name == point_name) return p;
  }
  return std::nullopt;
}

std::string Network::describe(std::size_t parameter) const {
  LEVERARM_ASSERT(parameter < parameters_.size(), "parameter index out of range");
  ParameterInfo const& info = parameters_[parameter];
  switch (info.owner) {
    case ParameterInfo::Owner::station:
      return fmt::format("station {}: {}", stations_[info.index].name, kAxisNames[info.component]);
    case ParameterInfo::Owner::point:
      return fmt::format("point {}: {}", points_[info.index].name, kAxisNames[info.component]);
    case ParameterInfo::Owner::tilt:
      return info.component == 0 ? "tilt: roll" : "tilt: pitch";
  }
  return "?";
}

Eigen::Vector3d Network::point_position(Eigen::VectorXd const& x, std::size_t p) const {
  Point const& point = points_[p];
  if (!point.parameter) return point.xyz_m;
  return x.segment<3>(static_cast<Eigen::Index>(*point.parameter));
}

Eigen::Vector3d Network::station_position(Eigen::VectorXd const& x, std::size_t s) const {
  return x.segment<3>(static_cast<Eigen::Index>(stations_[s].parameter));
}

double Network::orientation(Eigen::VectorXd const& x, std::size_t s) const {
  return x[static_cast<Eigen::Index>(stations_[s].parameter + 3)];
}

Eigen::Vector2d Network::tilt(Eigen::VectorXd const& x) const {
  if (!tilt_parameter_) return Eigen::Vector2d::Zero();
  return x.segment<2>(static_cast<Eigen::Index>(*tilt_parameter_));
}

Eigen::Matrix3d Network::level_R_marker(Eigen::VectorXd const& x) const {
  Eigen::Vector2d const rp = tilt(x);
  return leverarm::level_R_marker(frame_, rp[0], rp[1]);
}

Linearization Network::linearize(Eigen::VectorXd const& x) const {
  LEVERARM_ASSERT(static_cast<std::size_t>(x.size()) == parameters_.size(), "parameter vector size");
  auto const n = static_cast<Eigen::Index>(observations_.size());
  Linearization lin;
  lin.computed.resize(n);
  lin.sigma.resize(n);
  lin.J = Eigen::MatrixXd::Zero(n, x.size());

  Eigen::Vector2d const rp = tilt(x);
  Eigen::Matrix3d const R = leverarm::level_R_marker(frame_, rp[0], rp[1]);
  Eigen::Matrix3d const dR_droll = d_level_R_marker_d_roll(frame_, rp[0], rp[1]);
  Eigen::Matrix3d const dR_dpitch = d_level_R_marker_d_pitch(frame_, rp[0], rp[1]);

  for (Eigen::Index i = 0; i < n; ++i) {
    Observation const& o = observations_[static_cast<std::size_t>(i)];
    if (o.kind == ObservationKind::coordinate) {
      lin.computed[i] = point_position(x, o.point)[o.axis];
      lin.J(i, static_cast<Eigen::Index>(*points_[o.point].parameter) + o.axis) = 1.0;
      lin.sigma[i] = o.sigma_base;
      continue;
    }
    if (o.kind == ObservationKind::tilt) {
      lin.computed[i] = rp[o.axis];
      lin.J(i, static_cast<Eigen::Index>(*tilt_parameter_) + o.axis) = 1.0;
      lin.sigma[i] = o.sigma_base;
      continue;
    }
    Station const& st = stations_[o.station];
    Eigen::Vector3d const delta_marker = point_position(x, o.point) - station_position(x, o.station);
    Eigen::Vector3d const d_level = R * delta_marker;  // Eq. M4
    Linearized f;
    double sigma2 = o.sigma_base * o.sigma_base;
    double const slant_m = d_level.norm();
    double const horizontal_m = std::hypot(d_level.x(), d_level.y());
    double const c2 = o.centering_m * o.centering_m;
    switch (o.kind) {
      case ObservationKind::distance:
        f = slant_distance(d_level);
        sigma2 += c2;
        break;
      case ObservationKind::direction:
        f = azimuth(d_level);
        f.value = wrap_two_pi(f.value + orientation(x, o.station));  // Eq. M6
        lin.J(i, static_cast<Eigen::Index>(st.parameter) + 3) = 1.0;
        if (horizontal_m > 0.0) sigma2 += c2 / (horizontal_m * horizontal_m);
        break;
      case ObservationKind::zenith:
        f = zenith_angle(d_level);
        if (slant_m > 0.0) sigma2 += c2 / (slant_m * slant_m);
        break;
      default:
        LEVERARM_ASSERT(false, "not a polar observation");
    }
    lin.computed[i] = f.value;
    lin.sigma[i] = std::sqrt(sigma2);
    // Chain rule (Eq. M11): d = R·(p − s).
    Eigen::RowVector3d const J_value_p = f.J_value_d * R;
    lin.J.block<1, 3>(i, static_cast<Eigen::Index>(st.parameter)) -= J_value_p;
    if (auto const pp = points_[o.point].parameter)
      lin.J.block<1, 3>(i, static_cast<Eigen::Index>(*pp)) += J_value_p;
    if (tilt_parameter_) {
      auto const t = static_cast<Eigen::Index>(*tilt_parameter_);
      lin.J(i, t) = f.J_value_d * (dR_droll * delta_marker);
      lin.J(i, t + 1) = f.J_value_d * (dR_dpitch * delta_marker);
    }
  }
  return lin;
}

Eigen::VectorXd Network::residuals(Eigen::VectorXd const& computed) const {
  Eigen::VectorXd v(computed.size());
  for (Eigen::Index i = 0; i < computed.size(); ++i) {
    Observation const& o = observations_[static_cast<std::size_t>(i)];
    double const diff = computed[i] - o.value;
    v[i] = o.angular() ? wrap_pi(diff) : diff;  // Eq. M15
  }
  return v;
}

}  // namespace leverarm::model
