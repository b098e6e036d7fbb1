#include "leverarm/io/result_json.hpp"

#include <cmath>

#include "leverarm/version.hpp"

namespace leverarm::io {

namespace {

using nlohmann::json;

json vec(Eigen::Vector3d const& v) { return json::array({v.x(), v.y(), v.z()}); }
json mat(Eigen::Matrix3d const& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}
json optional_number(std::optional<double> const& v) { return v ? json(*v) : json(nullptr); }

json ellipse(stats::Ellipse2D const& e, AngleUnit unit) {
  return {
      {"semi_major", e.semi_major_m}, {"semi_minor", e.semi_minor_m}, {"angle", from_rad(e.angle_rad, unit)}};
}

}  // namespace

json result_to_json(Result const& result) {
  Survey const& survey = result.survey;
  model::Network const& net = result.network;
  solve::Adjustment const& adj = result.adjustment;
  AngleUnit const unit = survey.angle_unit;
  double const vf = result.variance_factor();
  bool const usable = result.usable();

  json out;
  out["format"] = "leverarm-result/1";
  out["program"] = {{"name", "leverarm"}, {"version", kVersion}};
  out["input"] = survey.source;
  out["angle_unit"] = std::string(name(unit));
  out["frame"] = std::string(name(survey.frame));
  out["converged"] = usable;
  out["termination"] = solve::name(adj.summary.termination);
  out["message"] = adj.summary.message;
  out["iterations"] = adj.summary.iterations.size();
  out["observations"] = adj.active;
  out["observations_total"] = net.observations().size();
  out["unknowns"] = net.parameter_count();
  out["dof"] = adj.dof;
  out["sigma0"] = optional_number(result.sigma0);
  out["global_test"] = {{"statistic", result.global.statistic},   {"lower", result.global.lower},
                        {"upper", result.global.upper},           {"passed", result.global.passed},
                        {"applicable", result.global.applicable}, {"alpha", result.global.alpha}};
  {
    Options const& o = survey.options;
    out["tests"] = {{"alpha", o.alpha},
                    {"power", o.power},
                    {"w_critical", stats::w_critical(o.alpha)},
                    {"tau_critical", optional_number(stats::tau_critical(o.alpha, adj.dof))},
                    {"delta0", stats::noncentrality(o.alpha, o.power)}};
  }
  if (!usable) {
    out["undetermined"] = adj.summary.undetermined;
    out["problems"] = result.problems;
    return out;
  }

  json points = json::object();
  for (std::size_t p = 0; p < net.points().size(); ++p) {
    auto const& point = net.points()[p];
    if (!point.parameter) continue;
    auto const j = static_cast<Eigen::Index>(*point.parameter);
    Eigen::Matrix3d const q = adj.Q(static_cast<std::size_t>(j), 3);
    Eigen::Vector3d const sd_apriori = q.diagonal().cwiseSqrt();
    points[point.name] = {{"xyz", vec(net.point_position(adj.x, p))},
                          {"sd", vec(sd_apriori * std::sqrt(vf))},
                          {"sd_apriori", vec(sd_apriori)},
                          {"cov", mat(q * vf)},
                          {"role", point.role == model::Point::Role::target ? "target" : "marker"}};
  }
  out["points"] = points;

  json stations = json::object();
  for (std::size_t s = 0; s < net.stations().size(); ++s) {
    auto const j = static_cast<Eigen::Index>(net.stations()[s].parameter);
    Eigen::Vector3d const sd = adj.Q(static_cast<std::size_t>(j), 3).diagonal().cwiseSqrt() * std::sqrt(vf);
    stations[net.stations()[s].name] = {
        {"xyz", vec(net.station_position(adj.x, s))},
        {"sd", vec(sd)},
        {"orientation", from_rad(net.orientation(adj.x, s), unit)},
        {"orientation_sd", from_rad(std::sqrt(adj.Q(static_cast<std::size_t>(j), 4)(3, 3) * vf), unit)}};
  }
  out["stations"] = stations;

  if (auto const t = net.tilt_parameter()) {
    auto const j = static_cast<Eigen::Index>(*t);
    Eigen::Vector2d const rp = net.tilt(adj.x);
    out["tilt"] = {{"roll", from_rad(rp[0], unit)},
                   {"pitch", from_rad(rp[1], unit)},
                   {"roll_sd", from_rad(std::sqrt(adj.Q(static_cast<std::size_t>(j), 2)(0, 0) * vf), unit)},
                   {"pitch_sd", from_rad(std::sqrt(adj.Q(static_cast<std::size_t>(j), 2)(1, 1) * vf), unit)},
                   {"mode", survey.tilt.mode == Tilt::Mode::free ? "free" : "observed"}};
  }

  auto observation_ref = [&](std::size_t i) {
    auto const& o = net.observations()[i];
    json ref = {{"index", i},
                {"kind", model::name(o.kind)},
                {"target", net.points()[o.point].name},
                {"line", o.where.line}};
    ref["station"] = o.polar() ? json(net.stations()[o.station].name) : json(nullptr);
    return ref;
  };

  json sensors = json::object();
  for (SensorResult const& s : result.sensors) {
    json js = {{"point", net.points()[s.point].name},
               {"lever_arm", vec(s.lever_arm_imu_m)},
               {"sd", vec(s.cov_apriori_imu.diagonal().cwiseSqrt() * std::sqrt(vf))},
               {"sd_apriori", vec(s.cov_apriori_imu.diagonal().cwiseSqrt())},
               {"cov", mat(s.cov_apriori_imu * vf)},
               {"mdb_effect", vec(s.mdb_effect_imu_m)}};
    js["mdb_effect_observation"] =
        s.mdb_effect_observation ? observation_ref(*s.mdb_effect_observation) : json(nullptr);
    json uncontrolled = json::array();
    for (std::size_t i : s.uncontrolled_observations) uncontrolled.push_back(observation_ref(i));
    js["uncontrolled_observations"] = uncontrolled;
    js["ellipsoid"] = {{"level", s.region.level},
                       {"basis", s.region.posterior ? "a posteriori, F(3, dof)" : "a priori, chi-square(3)"},
                       {"scale", s.region.scale},
                       {"semi_axes", vec(s.region.semi_axes_m)},
                       {"axes", mat(s.region.axes.transpose())}};
    js["ellipses_1sigma"] = {{"plan_xy", ellipse(s.region.plan, unit)},
                             {"side_xz", ellipse(s.region.side, unit)}};
    sensors[s.name] = js;
  }
  out["sensors"] = sensors;
  out["imu"] = {{"origin", vec(survey.imu.origin_m)},
                {"rpy", vec(survey.imu.rpy_rad.unaryExpr([&](double a) { return from_rad(a, unit); }))}};

  json residuals = json::array();
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& o = net.observations()[i];
    auto const& t = result.tests[i];
    auto const ii = static_cast<Eigen::Index>(i);
    double const to_file = o.angular() ? from_rad(1.0, unit) : 1.0;
    double const sign = o.as_read_sign();
    json row = observation_ref(i);
    row["observed"] = o.as_read * to_file;
    row["residual"] = sign * adj.residual[ii] * to_file;
    row["sigma"] = adj.sigma[ii] * to_file;
    row["redundancy"] = t.redundancy;
    row["w"] = t.w ? json(sign * *t.w) : json(nullptr);
    row["tau"] = t.tau ? json(sign * *t.tau) : json(nullptr);
    row["mdb"] = t.mdb ? json(*t.mdb * to_file) : json(nullptr);
    row["outlier"] = t.outlier;
    row["control"] = stats::name(t.control);
    row["removed"] = adj.factor[ii] <= 0.0;
    row["weight_factor"] = adj.factor[ii];
    row["face"] = o.face_two ? 2 : 1;
    if (o.kind == model::ObservationKind::coordinate) row["axis"] = std::string(1, "xyz"[o.axis]);
    if (o.kind == model::ObservationKind::tilt) row["axis"] = o.axis == 0 ? "roll" : "pitch";
    residuals.push_back(row);
  }
  out["residuals"] = residuals;

  json snooping = json::array();
  for (SnoopingStep const& step : result.snooping) {
    json js = observation_ref(step.observation);
    js["w"] = step.w * net.observations()[step.observation].as_read_sign();
    js["critical"] = step.critical;
    snooping.push_back(js);
  }
  out["snooping"] = snooping;
  out["estimator"] = name(survey.options.estimator);
  if (result.robust.used) {
    json scales = json::object();
    for (auto const& [group, s] : result.robust.scales) scales[group] = s;
    out["robust"] = {{"k", result.robust.k},
                     {"iterations", result.robust.iterations},
                     {"converged", result.robust.converged},
                     {"message", result.robust.message},
                     {"scales", scales}};
  }
  json vce = json::array();
  for (auto const& c : result.variance_components) {
    vce.push_back({{"group", c.group},
                   {"redundancy", c.redundancy},
                   {"factor", optional_number(c.factor)},
                   {"factor_sd", optional_number(c.factor_sd)},
                   {"realistic", c.realistic},
                   {"verdict", c.verdict}});
  }
  out["variance_components"] = vce;
  out["warnings"] = result.warnings;
  return out;
}

}  // namespace leverarm::io
