#include "leverarm/report/text_report.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <string_view>

#include "leverarm/core/text.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/version.hpp"

namespace leverarm::report {

namespace {

constexpr double kMmPerM = 1000.0;

// Angles are shown in arc-seconds, or in mgon for gon projects.
struct AngleDisplay {
  double per_rad;
  char const* unit;
};
AngleDisplay angle_display(AngleUnit unit) {
  if (unit == AngleUnit::gon) return {200000.0 / kPi, " mgon"};
  return {1.0 / kArcsecond_rad, "\""};
}

// The residual table's row, formed field by field (a row per observation, 30 000 at 200
// stations): numbers by std::to_chars, the same digits as fmt's "{:.Nf}" (both round the exact
// binary value), right-aligned by hand since they are ASCII. fmt's padding of a string counts
// its code points, the larger part of a row's cost: names are padded once each, by fmt.
class Row {
 public:
  void clear() { text_.clear(); }
  void text(std::string_view s) { text_ += s; }
  // "{:>width.precisionf}" of v followed by `suffix`, or "-", right-aligned in `width`.
  void fixed(std::optional<double> v, int precision, std::size_t width, std::string_view suffix = {}) {
    char digits[400];  // the longest double in fixed notation with 6 decimals is 316 characters
    std::string_view number = "-";
    if (v && std::isfinite(*v)) {
      auto const end =
          std::to_chars(std::begin(digits), std::end(digits), *v, std::chars_format::fixed, precision);
      number = {digits, static_cast<std::size_t>(end.ptr - digits)};
      // A value that rounds to zero prints unsigned: "-0.00" would tell a sign it does not have.
      if (number.starts_with('-') && number.find_first_not_of("0.", 1) == std::string_view::npos)
        number.remove_prefix(1);
    } else if (v) {
      number = std::isnan(*v) ? "nan" : *v > 0 ? "inf" : "-inf";  // as fmt spells them
    }
    std::size_t const length = number.size() + suffix.size();
    if (length < width) text_.append(width - length, ' ');
    text_ += number;
    text_ += suffix;
  }
  // "{:>width}" of v.
  void integer(std::size_t v, std::size_t width) {
    char digits[24];
    auto const end = std::to_chars(std::begin(digits), std::end(digits), v);
    auto const length = static_cast<std::size_t>(end.ptr - digits);
    if (length < width) text_.append(width - length, ' ');
    text_.append(digits, length);
  }
  [[nodiscard]] std::string_view view() const { return text_; }

 private:
  std::string text_;
};

// "{:<width}" of each name, formed once.
std::vector<std::string> padded(auto const& items, auto const& name_of) {
  std::vector<std::string> out;
  out.reserve(items.size());
  for (auto const& item : items) out.push_back(fmt::format("{:<10}", name_of(item)));
  return out;
}

void header(std::string& out, Result const& r) {
  out += fmt::format("leverarm {} — {}\n", kVersion,
                     printable(r.survey.title.empty() ? r.survey.source : r.survey.title, 0));
  out += fmt::format("input {}; angles in {}; marker frame {}; ", printable(r.survey.source, 0),
                     name(r.survey.angle_unit), name(r.survey.frame));
  char const* const names[] = {"least squares", "least squares with iterative data snooping",
                               "Huber M-estimator", "Danish method"};
  char const* est = names[static_cast<int>(r.survey.options.estimator)];
  out += fmt::format("estimator {}\n\n", est);
}

// An orientation in [0, full circle) as printed with 6 decimals: one that rounds up to the full
// circle prints as 0, so that −0.000074 gon and 399.999926 gon are one and the same 399.999926.
double orientation_printed(double rad, AngleUnit unit) {
  double const v = std::round(from_rad(wrap_two_pi(rad), unit) * 1e6) / 1e6;
  return v >= full_circle(unit) ? v - full_circle(unit) : v;
}

}  // namespace

std::string failure_report(Result const& r) {
  std::string out;
  header(out, r);
  out += "NO USABLE SOLUTION: " + r.adjustment.summary.message + "\n";
  for (auto const& p : describe(r.problems, r.network, r.survey.angle_unit))
    if (p != r.adjustment.summary.message) out += "  - " + p + "\n";  // the headline says it already
  if (!r.adjustment.summary.undetermined_sets.empty()) {
    out += "  parameters that can change together without changing any observation:\n";
    for (auto const& line : undetermined_lines(r.adjustment.summary.undetermined_sets, r.network))
      out += "    " + line + "\n";
  }
  return out;
}

namespace {

// Everything before the residual table.
std::string report_head(Result const& r) {
  std::string out;
  header(out, r);
  model::Network const& net = r.network;
  solve::Adjustment const& adj = r.adjustment;
  AngleDisplay const ad = angle_display(r.survey.angle_unit);
  double const vf = r.variance_factor();

  // Summary.
  out += "SUMMARY\n";
  auto const removed = static_cast<Eigen::Index>(net.observations().size()) - adj.active;
  out += fmt::format("  observations {}{}, unknowns {}, redundancy {}\n", adj.active,
                     removed ? fmt::format(" ({} removed)", removed) : "", net.parameter_count(), adj.dof);
  out += fmt::format("  {}\n", adj.summary.message);
  if (r.planned) {
    out +=
        "  PLAN: every value is a priori (sigma0 = 1), from the planned geometry and the instrument's "
        "accuracies; the planned observations are exact, so there is nothing to test yet\n";
  } else if (r.sigma0) {
    out += fmt::format("  sigma0 a posteriori {:.3f} (a priori 1)\n", *r.sigma0);
    out += fmt::format(
        "  global test, chi-square({}) at alpha {}: vTPv = {:.2f}, accepted in [{:.2f}, {:.2f}]: {}\n",
        adj.dof, r.global.alpha, r.global.statistic, r.global.lower, r.global.upper,
        r.global.passed ? "passed" : "FAILED");
  } else {
    out += "  sigma0 a posteriori: not applicable (zero redundancy); global test: not applicable\n";
  }
  {
    Options const& o = r.survey.options;
    auto const tau = stats::tau_critical(o.alpha, adj.dof);
    out += fmt::format(
        "  single-observation tests at alpha0 {}: |w| > {:.2f} (sigma0 known){}; MDB at power {} "
        "(delta0 {:.2f})\n",
        o.alpha, stats::w_critical(o.alpha),
        tau ? fmt::format(", |tau| > {:.2f} (sigma0 estimated)", *tau) : std::string(), o.power,
        stats::noncentrality(o.alpha, o.power));
  }
  out += "\n";

  // Lever arms.
  Eigen::Vector3d const rpy =
      r.survey.imu.rpy_rad.unaryExpr([&](double a) { return from_rad(a, r.survey.angle_unit); });
  out += fmt::format(
      "LEVER ARMS in the IMU frame (origin [{:.4f}, {:.4f}, {:.4f}] m in the marker frame, axes rpy "
      "[{:g}, {:g}, {:g}] {} from the marker frame's)\n",
      r.survey.imu.origin_m.x(), r.survey.imu.origin_m.y(), r.survey.imu.origin_m.z(), rpy.x(), rpy.y(),
      rpy.z(), name(r.survey.angle_unit));
  out += fmt::format("  {:<12} {:>10} {:>10} {:>10}   {:>6} {:>6} {:>6}  {}\n", "sensor", "x [m]", "y [m]",
                     "z [m]", "sx[mm]", "sy[mm]", "sz[mm]", r.sigma0 ? "(a posteriori)" : "(a priori)");
  for (SensorResult const& s : r.sensors) {
    Eigen::Vector3d const sd = s.cov_apriori_imu.diagonal().cwiseSqrt() * std::sqrt(vf) * kMmPerM;
    out += fmt::format("  {:<12} {:>10.4f} {:>10.4f} {:>10.4f}   {:>6.2f} {:>6.2f} {:>6.2f}\n", s.name,
                       s.lever_arm_imu_m.x(), s.lever_arm_imu_m.y(), s.lever_arm_imu_m.z(), sd.x(), sd.y(),
                       sd.z());
  }
  // Prism, reference point (ARP) and phase centre side by side, where they differ.
  for (std::size_t k = 0; k < r.sensors.size(); ++k) {
    SensorResult const& s = r.sensors[k];
    bool const offset = (s.lever_arm_imu_m - s.prism_lever_arm_imu_m).norm() > 0.0;
    if (!offset && !s.apc_lever_arm_imu_m) continue;
    auto vec = [](Eigen::Vector3d const& v) {
      return fmt::format("[{:.4f}, {:.4f}, {:.4f}]", v.x(), v.y(), v.z());
    };
    bool const antenna = s.apc_lever_arm_imu_m.has_value();
    out += fmt::format("  {}: prism {}, {} {}", s.name, vec(s.prism_lever_arm_imu_m),
                       antenna ? "ARP" : "reference point", vec(s.lever_arm_imu_m));
    if (antenna) {
      Antenna const* a = nullptr;
      for (Sensor const& sensor : r.survey.sensors)
        if (sensor.name == s.name && sensor.antenna) a = &*sensor.antenna;
      out += fmt::format(", APC {} m", vec(*s.apc_lever_arm_imu_m));
      if (a != nullptr) {
        out += fmt::format(" (PCO n/e/u {:.2f} / {:.2f} / {:.2f} mm", a->pco_neu_m.x() * kMmPerM,
                           a->pco_neu_m.y() * kMmPerM, a->pco_neu_m.z() * kMmPerM);
        if (!a->type.empty()) out += ", " + printable(a->type, 40);
        if (!a->atx.empty()) out += fmt::format(" {} from {}", a->frequency, printable(a->atx, 60));
        out += ")";
      }
      out += "\n";
    } else {
      out += " m\n";
    }
  }
  for (SensorResult const& s : r.sensors) {
    out += fmt::format("  {}: {:.0f} % confidence ellipsoid ({}), semi-axes {:.2f} / {:.2f} / {:.2f} mm\n",
                       s.name, s.region.level * 100.0, s.region.posterior ? "F(3, f)" : "chi-square(3)",
                       s.region.semi_axes_m[0] * kMmPerM, s.region.semi_axes_m[1] * kMmPerM,
                       s.region.semi_axes_m[2] * kMmPerM);
    out += fmt::format(
        "  {}: 1-sigma ellipses: plan {:.2f} x {:.2f} mm at {:.1f} {}, side {:.2f} x {:.2f} mm at {:.1f} "
        "{}\n",
        s.name, s.region.plan.semi_major_m * kMmPerM, s.region.plan.semi_minor_m * kMmPerM,
        from_rad(s.region.plan.angle_rad, r.survey.angle_unit), name(r.survey.angle_unit),
        s.region.side.semi_major_m * kMmPerM, s.region.side.semi_minor_m * kMmPerM,
        from_rad(s.region.side.angle_rad, r.survey.angle_unit), name(r.survey.angle_unit));
    {
      // The full covariance, as standard deviations and correlations (the JSON has it in m²).
      Eigen::Matrix3d const C = s.cov_apriori_imu * vf;
      auto rho = [&](int a, int b) {
        return C(a, a) > 0.0 && C(b, b) > 0.0 ? C(a, b) / std::sqrt(C(a, a) * C(b, b)) : 0.0;
      };
      out += fmt::format("  {}: correlations xy {:+.3f}, xz {:+.3f}, yz {:+.3f}\n", s.name, rho(0, 1),
                         rho(0, 2), rho(1, 2));
    }
    if (s.mdb_effect_observation) {
      auto const& o = net.observations()[*s.mdb_effect_observation];
      // A tilt row has no station and no point: "#74 tilt pitch", not "#74 tilt  -> F1".
      std::string const what =
          o.polar() ? fmt::format("{} {} -> {}", model::name(o.kind), net.stations()[o.station].name,
                                  net.points()[o.point].name)
          : o.kind == model::ObservationKind::tilt
              ? std::string(o.axis == 0 ? "tilt roll" : "tilt pitch")
              : fmt::format("{} {} {}", model::name(o.kind), net.points()[o.point].name, "xyz"[o.axis]);
      out += fmt::format(
          "  {}: a just-undetectable blunder in a controlled observation moves it by up to "
          "[{:.2f}, {:.2f}, {:.2f}] mm (worst: #{} {})\n",
          s.name, s.mdb_effect_imu_m.x() * kMmPerM, s.mdb_effect_imu_m.y() * kMmPerM,
          s.mdb_effect_imu_m.z() * kMmPerM, *s.mdb_effect_observation + 1, what);
    }
    if (!s.uncontrolled_observations.empty()) {
      out += fmt::format(
          "  {}: {} uncontrolled observation{} move{} it by any blunder, unseen (see WARNINGS)\n", s.name,
          s.uncontrolled_observations.size(), s.uncontrolled_observations.size() == 1 ? "" : "s",
          s.uncontrolled_observations.size() == 1 ? "s" : "");
    }
  }
  out += "\n";

  // Points and stations.
  out += "ADJUSTED POINTS (marker frame)\n";
  out += fmt::format("  {:<12} {:>10} {:>10} {:>10}   {:>6} {:>6} {:>6}\n", "point", "x [m]", "y [m]",
                     "z [m]", "sx[mm]", "sy[mm]", "sz[mm]");
  for (std::size_t p = 0; p < net.points().size(); ++p) {
    auto const& point = net.points()[p];
    if (!point.parameter) continue;
    auto const j = static_cast<Eigen::Index>(*point.parameter);
    Eigen::Vector3d const xyz = net.point_position(adj.x, p);
    Eigen::Vector3d const sd =
        adj.Q(static_cast<std::size_t>(j), 3).diagonal().cwiseSqrt() * std::sqrt(vf) * kMmPerM;
    out += fmt::format("  {:<12} {:>10.4f} {:>10.4f} {:>10.4f}   {:>6.2f} {:>6.2f} {:>6.2f}\n", point.name,
                       xyz.x(), xyz.y(), xyz.z(), sd.x(), sd.y(), sd.z());
  }
  out += "STATIONS (marker frame)\n";
  for (std::size_t s = 0; s < net.stations().size(); ++s) {
    auto const j = static_cast<Eigen::Index>(net.stations()[s].parameter);
    Eigen::Vector3d const xyz = net.station_position(adj.x, s);
    Eigen::Vector3d const sd =
        adj.Q(static_cast<std::size_t>(j), 3).diagonal().cwiseSqrt() * std::sqrt(vf) * kMmPerM;
    out += fmt::format(
        "  {:<12} {:>10.4f} {:>10.4f} {:>10.4f}   {:>6.2f} {:>6.2f} {:>6.2f}   orientation {:.6f} {} "
        "± {:.1f}{}\n",
        net.stations()[s].name, xyz.x(), xyz.y(), xyz.z(), sd.x(), sd.y(), sd.z(),
        orientation_printed(net.orientation(adj.x, s), r.survey.angle_unit), name(r.survey.angle_unit),
        std::sqrt(adj.Q(static_cast<std::size_t>(j), 4)(3, 3) * vf) * ad.per_rad, ad.unit);
  }
  if (auto const t = net.tilt_parameter()) {
    auto const j = static_cast<Eigen::Index>(*t);
    Eigen::Vector2d rp = net.tilt(adj.x);
    rp[1] *= pitch_sign(r.survey.frame, r.survey.tilt.convention);       // as the file gives it
    int const decimals = r.survey.angle_unit == AngleUnit::rad ? 7 : 5;  // ~0.02" either way
    out += fmt::format(
        "TILT of the marker frame ({}, convention {}: {}): roll {:.{}f} ± {:.{}f}, pitch {:.{}f} ± {:.{}f} "
        "{}\n",
        r.survey.tilt.mode == Tilt::Mode::free ? "free" : "observed", name(r.survey.tilt.convention),
        r.survey.frame == MarkerFrame::FLU && r.survey.tilt.convention == Tilt::Convention::frame
            ? "positive roll lowers the right side, positive pitch the nose"
            : "positive roll lowers the right side, positive pitch raises the nose",
        from_rad(rp[0], r.survey.angle_unit), decimals,
        from_rad(std::sqrt(adj.Q(static_cast<std::size_t>(j), 2)(0, 0) * vf), r.survey.angle_unit), decimals,
        from_rad(rp[1], r.survey.angle_unit), decimals,
        from_rad(std::sqrt(adj.Q(static_cast<std::size_t>(j), 2)(1, 1) * vf), r.survey.angle_unit), decimals,
        name(r.survey.angle_unit));
  }
  out += "\n";

  // Outlier handling.
  if (!r.snooping.empty()) {
    out += "DATA SNOOPING (removed, largest |w| first)\n";
    for (SnoopingStep const& step : r.snooping) {
      auto const& o = net.observations()[step.observation];
      out += fmt::format("  step: removed #{} {} {} -> {} (line {}): |w| = {:.2f} > {:.2f}\n",
                         step.observation + 1, model::name(o.kind),
                         o.polar() ? net.stations()[o.station].name : "", net.points()[o.point].name,
                         o.where.line, std::abs(step.w), step.critical);
    }
    out += "\n";
  }
  if (!r.set_aside.empty()) {
    out += fmt::format(
        "SET ASIDE BEFORE THE ADJUSTMENT (gross errors: far from where the station's other pointings put "
        "their "
        "point; left out, and tested against the solution{})\n",
        r.survey.options.estimator == Estimator::snooping ? ""
                                                          : ": under this estimator they fail the survey");
    for (SetAsideRow const& row : r.set_aside) {
      auto const sign = net.observations()[row.observation].as_read_sign();
      out += fmt::format(
          "  {}: w = {:.1f} (|w| > {:.2f}), off by {} ± {}; check the field notes (swapped "
          "values, a wrong point number)\n",
          observation_label(row.observation, net), sign * row.w, row.critical,
          observation_quantity(sign * row.estimate, row.observation, net, r.survey.angle_unit),
          observation_quantity(row.estimate_sd, row.observation, net, r.survey.angle_unit).substr(1));
    }
    out += "\n";
  }
  if (r.robust.used) {
    out += fmt::format(
        "ROBUST ESTIMATION (k = {:.2f}): {}; sigma0 and the global test above use the final "
        "weights and are indicative only\n",
        r.robust.k, r.robust.message);
    out += "  robust scale s per group (1.4826 median |u|):";
    for (auto const& [group, s] : r.robust.scales) out += fmt::format(" {} {:.2f};", group, s);
    out += "\n";
    for (std::size_t i = 0; i < net.observations().size(); ++i) {
      double const f = adj.factor[static_cast<Eigen::Index>(i)];
      if (f > 0.999) continue;
      auto const& o = net.observations()[i];
      double const u =
          r.robust.normalized.size() ? std::abs(r.robust.normalized[static_cast<Eigen::Index>(i)]) : 0.0;
      out += fmt::format("  down-weighted #{} {} {} -> {} (line {}): |u|/s = {:.2f} > k, weight x {:.3g}\n",
                         i + 1, model::name(o.kind), o.polar() ? net.stations()[o.station].name : "",
                         net.points()[o.point].name, o.where.line, u, f);
    }
    out += "\n";
  }
  if (!r.suspects.empty()) {
    out +=
        fmt::format("SUSPECTS (most likely blunder first; tests correlated above {} cannot be told apart)\n",
                    stats::kConfounded);
    for (std::size_t k = 0; k < r.suspects.size(); ++k) {
      stats::Suspect const& s = r.suspects[k];
      auto const sign = net.observations()[s.observation].as_read_sign();
      out += fmt::format(
          "  {:>2}. {}: w = {:.2f}, off by {} ± {}{}\n", k + 1, observation_label(s.observation, net),
          sign * s.w, observation_quantity(sign * s.estimate, s.observation, net, r.survey.angle_unit),
          observation_quantity(s.estimate_sd, s.observation, net, r.survey.angle_unit).substr(1),
          s.removed ? " (removed by snooping)" : "");
      if (!s.confounded_with.empty()) {
        std::string list;
        for (std::size_t j : s.confounded_with)
          list += (list.empty() ? "" : ", ") + observation_label(j, net);
        out += fmt::format("      cannot be told from {}\n", list);
      }
    }
    out += "\n";
  }
  if (!r.findings.empty()) {
    out += "WARNINGS (most important first)\n";
    for (auto const& w : describe(r.findings, r.network, r.survey.angle_unit)) out += "  - " + w + "\n";
    out += "\n";
  }
  if (!r.variance_components.empty()) {
    out += "VARIANCE COMPONENTS (Foerstner; diagnostic, the solution keeps the a priori weights)\n";
    for (auto const& c : r.variance_components) {
      out += fmt::format("  {:<24} r = {:>6.2f}  {}\n", c.group, c.redundancy, verdict(c));
    }
    out += "\n";
  }

  return out;
}

// The residual table: a row per observation, the bulk of a large survey's report. It needs
// neither the variance components nor the findings.
std::string residual_table(Result const& r) {
  model::Network const& net = r.network;
  solve::Adjustment const& adj = r.adjustment;
  AngleDisplay const ad = angle_display(r.survey.angle_unit);
  std::string out;
  out += r.planned ? fmt::format(
                         "PLANNED OBSERVATIONS (values computed from the plan; r and MDB as planned; "
                         "distances in mm, angles in {})\n",
                         r.survey.angle_unit == AngleUnit::gon ? "mgon" : "arc-seconds")
                   : fmt::format("RESIDUALS (adjusted - observed; distances in mm, angles in {})\n",
                                 r.survey.angle_unit == AngleUnit::gon ? "mgon" : "arc-seconds");
  out += fmt::format("  {:>3} {:<10} {:<10} {:<10} {:>14} {:>9} {:>5} {:>7} {:>7} {:>8}  {}\n", "#",
                     "station", "target", "kind", "observed", "residual", "r", "w", "tau", "MDB", "note");
  std::vector<std::string> const stations =
      padded(net.stations(), [](auto const& st) -> std::string_view { return st.name; });
  std::vector<std::string> const points =
      padded(net.points(), [](auto const& pt) -> std::string_view { return pt.name; });
  std::vector<std::string_view> kind_names;
  for (std::size_t k = 0; k < model::kObservationKindCount; ++k)
    kind_names.emplace_back(model::name(static_cast<model::ObservationKind>(k)));
  std::vector<std::string> const kinds = padded(kind_names, [](std::string_view k) { return k; });
  std::string const no_station = fmt::format("{:<10}", "-"), roll = fmt::format("{:<10}", "roll"),
                    pitch = fmt::format("{:<10}", "pitch");
  Row row;
  std::string note;
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& o = net.observations()[i];
    auto const& t = r.tests[i];
    auto const ii = static_cast<Eigen::Index>(i);
    double const sign = o.as_read_sign();
    bool const angular = o.angular();
    double const scale = angular ? ad.per_rad : kMmPerM;
    note.clear();
    for (std::size_t k = 0; k < r.suspects.size(); ++k) {
      if (r.suspects[k].observation == i) note = fmt::format("SUSPECT {} ", k + 1);
    }
    if (adj.factor[ii] <= 0.0)
      note += "REMOVED";
    else if (t.outlier)
      note += "OUTLIER";
    else if (t.control == stats::Control::uncontrolled)
      note += "uncontrolled";
    else if (t.control == stats::Control::poorly_controlled)
      note += "poorly controlled";
    if (adj.factor[ii] > 0.0 && adj.factor[ii] < 0.999)
      note += fmt::format(" weight x{:.3g}", adj.factor[ii]);
    if (o.face_two) note += " face II";
    if (o.vertical) note += o.direction_unused ? "; vertical sight, direction not used" : "; vertical sight";
    if (note.starts_with(';')) note.erase(0, 2);
    // "  {:>3} {:<10} {:<10} {:<10} {:>14} {:>9.2f} {:>5.2f} {:>7} {:>7} {:>8}  {}\n"
    row.clear();
    row.text("  ");
    row.integer(i + 1, 3);
    row.text(" ");
    row.text(o.polar() ? std::string_view(stations[o.station]) : no_station);
    row.text(" ");
    row.text(o.kind == model::ObservationKind::tilt ? (o.axis == 0 ? roll : pitch) : points[o.point]);
    row.text(" ");
    row.text(kinds[static_cast<std::size_t>(o.kind)]);
    row.text(" ");
    char const axis[] = {' ', "xyz"[o.axis], '\0'};
    bool const with_axis = o.kind == model::ObservationKind::coordinate || o.vertical;
    row.fixed(angular ? from_rad(o.as_read, r.survey.angle_unit) : o.as_read, angular ? 6 : 4, 14,
              with_axis ? std::string_view(axis, 2) : std::string_view());
    row.text(" ");
    row.fixed(r.planned ? 0.0 : sign * adj.residual[ii] * scale, 2, 9);
    row.text(" ");
    row.fixed(t.redundancy, 2, 5);
    row.text(" ");
    row.fixed(t.w && !r.planned ? std::optional(sign * *t.w) : std::nullopt, 2, 7);
    row.text(" ");
    row.fixed(t.tau && !r.planned ? std::optional(sign * *t.tau) : std::nullopt, 2, 7);
    row.text(" ");
    row.fixed(t.mdb ? std::optional(*t.mdb * scale) : std::nullopt, 2, 8);
    row.text("  ");
    row.text(note);
    row.text("\n");
    out += row.view();
  }
  return out;
}

}  // namespace

std::string text_report(Result const& r, std::function<void()> const& await_components) {
  if (!r.usable()) return failure_report(r);
  std::string const table = residual_table(r);
  if (await_components) await_components();
  return report_head(r) + table;
}

std::string text_report(Result const& r) { return text_report(r, {}); }

std::string simulation_report(SimulationResult const& sim) {
  Result const& r = sim.truth;
  std::string out;
  header(out, r);
  out += fmt::format(
      "MONTE CARLO: {} trials (seed {}), {} adjusted; noise from the a priori model around the {}\n",
      sim.trials, sim.seed, sim.usable,
      "true geometry (the plan, or the adjustment of the file's observations)");
  out += fmt::format("  sigma0 a posteriori: 5 % {:.3f}, median {:.3f}, 95 % {:.3f} (should be about 1)\n",
                     sim.sigma0_q05, sim.sigma0_q50, sim.sigma0_q95);
  double const se = std::sqrt(sim.level * (1.0 - sim.level) / std::max(1, sim.usable));
  out += fmt::format("  {:<12} {:>9} {:>26} {:>26} {:>26}\n", "sensor",
                     fmt::format("in {:.0f} %", sim.level * 100.0), "bias x/y/z [mm]", "sd empirical [mm]",
                     "sd predicted [mm]");
  for (SensorSimulation const& s : sim.sensors) {
    out += fmt::format(
        "  {:<12} {:>8.2f}% {:>8.3f}{:>9.3f}{:>9.3f} {:>8.3f}{:>9.3f}{:>9.3f} {:>8.3f}{:>9.3f}{:>9.3f}\n",
        s.name, 100.0 * s.coverage, s.bias_imu_m.x() * kMmPerM, s.bias_imu_m.y() * kMmPerM,
        s.bias_imu_m.z() * kMmPerM, s.sd_empirical_imu_m.x() * kMmPerM, s.sd_empirical_imu_m.y() * kMmPerM,
        s.sd_empirical_imu_m.z() * kMmPerM, s.sd_predicted_imu_m.x() * kMmPerM,
        s.sd_predicted_imu_m.y() * kMmPerM, s.sd_predicted_imu_m.z() * kMmPerM);
  }
  out += fmt::format(
      "  (a coverage within {:.1f} points of {:.0f} % is what {} trials can tell: 2 standard errors)\n",
      200.0 * se, sim.level * 100.0, sim.usable);
  if (sim.blunder) {
    BlunderSimulation const& b = *sim.blunder;
    double const bse = std::sqrt(b.planned_power * (1.0 - b.planned_power) / std::max(1, b.trials));
    out += fmt::format(
        "BLUNDER: one of {:.2f} MDB per trial, on a controlled observation drawn at random, random sign\n"
        "  found by its w-test in {:.1f} % of {} trials (planned power {:.1f} %, 2 standard errors {:.1f} "
        "points); it had the largest |w| in {:.1f} %\n",
        b.size_mdb, 100.0 * b.detected, b.trials, 100.0 * b.planned_power, 200.0 * bse, 100.0 * b.identified);
    out += "  (the coverage, bias and sigma0 above are those of surveys with that blunder left in)\n";
    for (auto const& [kind, count, found] : b.by_kind)
      out += fmt::format("  {:<12} {:>7} trials, found in {:.1f} %\n", kind, count,
                         100.0 * found / std::max(1, count));
  }
  return out;
}

namespace {

std::string quality_text(PlannedQuality const& q) {
  if (!q.usable) return "cannot be planned: " + q.problem;
  return fmt::format("worst sd {:.2f} mm ({} {}), worst blunder effect {:.2f} mm, {} uncontrolled",
                     q.worst_sd_m * kMmPerM, q.worst_sensor, "xyz"[q.worst_axis],
                     q.worst_mdb_effect_m * kMmPerM, q.uncontrolled);
}

}  // namespace

std::string suggestion_report(Suggestion const& sug) {
  std::string out = fmt::format(
      "\nSUGGESTED SET-UPS ({} candidates, each measuring every point it sees in one face; ranked by the "
      "predicted worst lever-arm sd, then the worst effect of an undetected blunder)\n",
      sug.candidates.size());
  out += fmt::format("  {:>4} {:<10} {:>8} {:>8} {:>8} {:>7} {:>7} {:>22} {:>12} {:>12}\n", "rank",
                     "candidate", "x [m]", "y [m]", "z [m]", "markers", "targets", "worst sd [mm] (of)",
                     "blunder [mm]", "uncontrolled");
  for (std::size_t r = 0; r < sug.ranking.size(); ++r) {
    CandidateResult const& c = sug.candidates[sug.ranking[r]];
    PlannedQuality const& q = c.quality;
    out += fmt::format(
        "  {:>4} {:<10} {:>8.2f} {:>8.2f} {:>8.2f} {:>7} {:>7} {:>8.2f} {:<13} {:>12.2f} {:>12}\n", r + 1,
        c.name, c.xyz_m.x(), c.xyz_m.y(), c.xyz_m.z(), c.markers_seen.size(), c.targets_seen.size(),
        q.worst_sd_m * kMmPerM, fmt::format("{} {}", q.worst_sensor, "xyz"[q.worst_axis]),
        q.worst_mdb_effect_m * kMmPerM, q.uncontrolled);
  }
  std::string unusable;
  std::size_t count = 0;
  for (CandidateResult const& c : sug.candidates) {
    if (c.quality.usable) continue;
    if (++count <= 8)
      unusable += fmt::format("{}{} (sees {} marker{}, {} target{})", unusable.empty() ? "" : ", ", c.name,
                              c.markers_seen.size(), c.markers_seen.size() == 1 ? "" : "s",
                              c.targets_seen.size(), c.targets_seen.size() == 1 ? "" : "s");
  }
  if (count > 8) unusable += fmt::format(" and {} more", count - 8);
  if (count > 0)
    out += fmt::format(
        "  {} of {} candidates cannot be a set-up of their own (the plan leaves something undetermined: a "
        "target it does not see, or too few markers): {}\n",
        count, sug.candidates.size(), unusable);
  if (sug.file_stations) out += "  the file's own stations: " + quality_text(*sug.file_stations) + "\n";
  if (sug.ranking.empty()) {
    out += "  no candidate can be a set-up of its own: give positions that see at least two markers\n";
    return out;
  }
  CandidateResult const& best = sug.candidates[sug.ranking.front()];
  out += fmt::format("WHAT WOULD HELP at {} ({}):\n", best.name, quality_text(best.quality));
  for (Gain const& g : sug.gains) {
    std::string const what =
        g.change == "second station" ? fmt::format("a second station at {}", g.what)
        : g.change == "one more marker"
            ? fmt::format("one more marker, {} (hidden from {} now: by its face or too near)", g.what,
                          best.name)
            : fmt::format("measuring in two faces at {}", best.name);
    out += fmt::format("  {}: {}\n", what, quality_text(g.after));
  }
  return out;
}

}  // namespace leverarm::report
