/// @file
/// The HTML report (html_report.hpp): the page of a report model, one function per section.
#include "leverarm/report/html_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "html_figures.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/report/decision.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/version.hpp"

namespace leverarm::report {

namespace {

using html::Bar;
using html::esc;
using html::kMmPerM;

constexpr char const* kStyle = R"~(
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;margin:2em auto;max-width:1100px;color:#1d2630;line-height:1.45;padding:0 1em}
h1{font-size:1.5em;margin-bottom:.2em}h2{font-size:1.15em;border-bottom:1px solid #ccd;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}th,td{padding:.25em .6em;border-bottom:1px solid #e3e6ea;text-align:right}
th{background:#f3f5f8}td.l,th.l{text-align:left}.verdict{padding:.8em 1em;border-radius:6px;margin:1em 0;font-weight:600}
.ok{background:#e6f4ea;border:1px solid #9ccfaa}.bad{background:#fdecea;border:1px solid #f1a7a0}.fail{background:#fff4e0;border:1px solid #f0c36d}
ul.findings li{margin:.4em 0}.meta{color:#556;font-size:.85em}.mono{font-family:ui-monospace,"DejaVu Sans Mono",monospace;word-break:break-all}
figure{margin:1em 0}figcaption{font-size:.85em;color:#445}svg{background:#fbfcfd;border:1px solid #e3e6ea}
.sus{color:#b3261e;font-weight:600}details summary{cursor:pointer;margin:.5em 0}
)~";

std::string mm(double m) { return fmt::format("{:.2f}", m * kMmPerM); }

// The Monte Carlo's own section (M55, M55'), placed after the lever arms.
std::string simulation_section(SimulationResult const& sim) {
  std::string h = fmt::format(
      "<h2>Monte Carlo: {} trials (seed {}), {} adjusted</h2>\n<p>Noise from the a priori model around the "
      "true geometry; each trial adjusted by least squares and its reported {:.0f} % ellipsoid checked "
      "against the truth. σ0 a posteriori: 5 % {:.3f}, median {:.3f}, 95 % {:.3f}.</p>\n",
      sim.trials, sim.seed, sim.usable, sim.level * 100.0, sim.sigma0_q05, sim.sigma0_q50, sim.sigma0_q95);
  h += fmt::format(
      "<table><tr><th class=\"l\">sensor</th><th>in the {:.0f} % ellipsoid</th><th>bias x / y / z [mm]</th>"
      "<th>sd empirical [mm]</th><th>sd predicted [mm]</th></tr>\n",
      sim.level * 100.0);
  for (SensorSimulation const& s : sim.sensors) {
    h += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{:.2f} %</td><td>{} / {} / {}</td><td>{} / {} / {}</td><td>{} / {} / "
        "{}</td></tr>\n",
        esc(s.name), 100.0 * s.coverage, mm(s.bias_imu_m.x()), mm(s.bias_imu_m.y()), mm(s.bias_imu_m.z()),
        mm(s.sd_empirical_imu_m.x()), mm(s.sd_empirical_imu_m.y()), mm(s.sd_empirical_imu_m.z()),
        mm(s.sd_predicted_imu_m.x()), mm(s.sd_predicted_imu_m.y()), mm(s.sd_predicted_imu_m.z()));
  }
  double const se = std::sqrt(sim.level * (1.0 - sim.level) / std::max(1, sim.usable));
  h += fmt::format(
      "</table><p class=\"meta\">A coverage within {:.1f} points of {:.0f} % is what {} trials can "
      "tell (2 standard errors).</p>\n",
      200.0 * se, sim.level * 100.0, sim.usable);
  if (!sim.sigma0_histogram.counts.empty())
    h += "<figure>" + html::sigma0_histogram_svg(sim.sigma0_histogram) +
         "<figcaption>If the stochastic model holds, the bars follow the red line.</figcaption></figure>\n";
  if (auto const& f = sim.false_alarms) {
    stats::DecisionLevel const& level = sim.truth.level;
    h += fmt::format(
        "<p>False alarms in these clean trials, what <code>solve</code> would raise by chance alone ({} "
        "rule): the global test failed in <b>{:.1f} %</b> (its α {:.1f} %, both sides), a suspect was named "
        "in "
        "<b>{:.1f} %</b>, a σ-realism finding made in <b>{:.1f} %</b>, and <code>solve</code> would have "
        "exited 1 in <b>{:.1f} %</b> (at most {:.1f} % planned).</p>\n",
        name(level.decision), 100.0 * f->global_test, 100.0 * level.alpha_global, 100.0 * f->suspects,
        100.0 * f->sigma_realism, 100.0 * f->exit_1, 100.0 * level.exit_chance);
  }
  if (sim.blunder) {
    BlunderSimulation const& b = *sim.blunder;
    h += fmt::format(
        "<p>One blunder of {:.2f} MDB per trial ({} trials): its w-test found it in <b>{:.1f} %</b> (planned "
        "power {:.1f} %); it had the largest |w| in {:.1f} %. The coverage, bias and σ0 above are those of "
        "surveys "
        "with that blunder left in.</p>\n<table><tr><th class=\"l\">kind</th>"
        "<th>trials</th><th>found</th></tr>\n",
        b.size_mdb, b.trials, 100.0 * b.detected, 100.0 * b.planned_power, 100.0 * b.identified);
    for (auto const& [kind, count, found] : b.by_kind)
      h += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{:.1f} %</td></tr>\n", esc(kind), count,
                       100.0 * found / std::max(1, count));
    h += "</table>\n";
  }
  return h;
}

std::string quality_cells(PlannedQuality const& q) {
  if (!q.usable) return "<td colspan=\"3\" class=\"l\">" + esc(q.problem) + "</td>";
  return fmt::format("<td>{} ({} {})</td><td>{}</td><td>{}</td>", mm(q.worst_sd_m), esc(q.worst_sensor),
                     "xyz"[q.worst_axis], mm(q.worst_mdb_effect_m), q.uncontrolled);
}

// `plan --suggest`'s section: the candidates' plan view, their ranking and the gains.
std::string suggestion_section(Survey const& survey, Suggestion const& sug) {
  std::string h = "<h2>Where to set up (candidates)</h2>\n<figure>" + html::candidates_svg(survey, sug) +
                  "<figcaption>Candidate set-ups in plan: green the best, red the worst that works, grey "
                  "those that cannot be a set-up of their own; markers ■, targets ●.</figcaption></figure>\n";
  h += "<table><tr><th>rank</th><th class=\"l\">candidate</th><th>x / y / z [m]</th><th>markers / targets "
       "seen</th><th>worst sd [mm]</th><th>worst blunder effect [mm]</th><th>uncontrolled</th></tr>\n";
  // The best ones only: a grid has up to 2 500; the text report and the JSON list them all.
  constexpr std::size_t kShownCandidates = 15;
  std::size_t const shown = std::min(sug.ranking.size(), kShownCandidates);
  for (std::size_t r = 0; r < shown; ++r) {
    CandidateResult const& c = sug.candidates[sug.ranking[r]];
    h += fmt::format(
        "<tr><td>{}</td><td class=\"l\">{}</td><td>{:.2f} / {:.2f} / {:.2f}</td><td>{} / {}</td>{}</tr>\n",
        r + 1, esc(c.name), c.xyz_m.x(), c.xyz_m.y(), c.xyz_m.z(), c.markers_seen.size(),
        c.targets_seen.size(), quality_cells(c.quality));
  }
  h += "</table>\n";
  std::size_t const unusable = sug.candidates.size() - sug.ranking.size();
  std::string note;
  if (shown < sug.ranking.size())
    note = fmt::format("The best {} of {} ranked candidates; the text report and the JSON list all.", shown,
                       sug.ranking.size());
  if (unusable > 0)
    note += fmt::format(
        "{}{} of {} candidates cannot be a set-up of their own (a target they do not see, or too few "
        "markers; grey "
        "above).",
        note.empty() ? "" : " ", unusable, sug.candidates.size());
  if (!note.empty()) h += "<p>" + note + "</p>\n";
  if (sug.file_stations)
    h += "<table><tr><th class=\"l\">the file's own stations</th><th>worst sd [mm]</th><th>worst blunder "
         "effect [mm]</th><th>uncontrolled</th></tr><tr><td class=\"l\">as planned</td>" +
         quality_cells(*sug.file_stations) + "</tr></table>\n";
  if (!sug.ranking.empty() && !sug.gains.empty()) {
    CandidateResult const& best = sug.candidates[sug.ranking.front()];
    h += fmt::format(
        "<table><tr><th class=\"l\">at {}, adding</th><th>worst sd [mm]</th><th>worst blunder "
        "effect [mm]</th><th>uncontrolled</th></tr>\n<tr><td class=\"l\">nothing</td>{}</tr>\n",
        esc(best.name), quality_cells(best.quality));
    for (Gain const& g : sug.gains)
      h += fmt::format("<tr><td class=\"l\">{}{}</td>{}</tr>\n",
                       esc(g.change) + (g.what.empty() ? std::string() : fmt::format(" {}", esc(g.what))), "",
                       quality_cells(g.after));
    h += "</table>\n";
  }
  return h;
}

std::string head(ReportModel const& m, HtmlContext const& context) {
  Survey const& survey = m.survey();
  std::string const title = survey.title.empty() ? context.input_name : survey.title;
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
  h += fmt::format("<title>leverarm: {}</title><style>{}</style></head><body>\n", esc(title), kStyle);
  h += fmt::format("<h1>{}</h1>\n", esc(title));
  h += fmt::format(
      "<p class=\"meta\">input <span class=\"mono\">{}</span> · SHA-256 <span "
      "class=\"mono\">{}</span><br>leverarm "
      "{} · {} · angles in {} · marker frame {} · estimator {}</p>\n",
      esc(context.input_name), esc(context.input_sha256), kVersion, esc(context.generated), name(m.unit()),
      name(survey.frame), name(survey.options.estimator));
  return h;
}

std::string failure(ReportModel const& m) {
  std::string h =
      fmt::format("<div class=\"verdict bad\">No usable solution: {}</div>\n<ul class=\"findings\">",
                  esc(m.result.adjustment.summary.message));
  for (auto const& p : describe(m.result.problems, m.network(), m.unit())) h += "<li>" + esc(p) + "</li>";
  h += "</ul></body></html>\n";
  return h;
}

std::string verdict_section(ReportModel const& m) {
  Result const& r = m.result;
  solve::Adjustment const& adj = r.adjustment;
  int const code = r.exit_code();
  std::string headline = r.planned   ? "Plan: every value is a priori (σ0 = 1), from the planned geometry."
                         : code == 0 ? "The solution passes its tests."
                                     : "A test of the solution fails.";
  if (!r.snooping.empty())
    headline += fmt::format(" Data snooping removed {} observation{}.", r.snooping.size(),
                            r.snooping.size() == 1 ? "" : "s");
  if (!r.set_aside.empty())
    headline +=
        fmt::format(" {} observation{} set aside before the adjustment as gross error{}.", r.set_aside.size(),
                    r.set_aside.size() == 1 ? " was" : "s were", r.set_aside.size() == 1 ? "" : "s");
  std::string h =
      fmt::format("<div class=\"verdict {}\">{}</div>\n", code == 0 ? "ok" : "fail", esc(headline));
  h += "<p>";
  if (r.sigma0) h += fmt::format("σ0 a posteriori {:.3f} (a priori 1). ", *r.sigma0);
  h += fmt::format("{} observations, {} unknowns, redundancy {}.</p>\n<ul>\n", adj.active,
                   m.network().parameter_count(), adj.dof);
  for (std::string const& line : decision_lines(r)) h += "<li>" + esc(line) + "</li>\n";
  h += "</ul>\n";
  return h;
}

std::string lever_arms(ReportModel const& m) {
  std::string h =
      "<h2>Lever arms in the IMU frame</h2>\n<table><tr><th class=\"l\">sensor</th><th>x [m]</th><th>y "
      "[m]</th>"
      "<th>z [m]</th><th>sx [mm]</th><th>sy [mm]</th><th>sz [mm]</th><th>95 % ellipsoid semi-axes [mm]</th>"
      "<th>largest effect of an undetected blunder [mm]</th></tr>\n";
  for (SensorReport const& sensor : m.sensors) {
    SensorResult const& s = *sensor.lever_arm;
    Eigen::Vector3d const& sd = sensor.sd_m;
    h += fmt::format(
        "<tr><td "
        "class=\"l\">{}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{} / {} / {}</td><td>{:.2f}</td></tr>\n",
        esc(s.name), s.lever_arm_imu_m.x(), s.lever_arm_imu_m.y(), s.lever_arm_imu_m.z(), mm(sd.x()),
        mm(sd.y()), mm(sd.z()), mm(s.region.semi_axes_m[0]), mm(s.region.semi_axes_m[1]),
        mm(s.region.semi_axes_m[2]), s.mdb_effect_imu_m.norm() * kMmPerM);
  }
  std::vector<SensorResult> const& sensors = m.result.sensors;
  h += fmt::format("</table><p class=\"meta\">Ellipsoids: {} ({}).</p>\n",
                   sensors.empty() ? "" : (sensors.front().region.posterior ? "a posteriori" : "a priori"),
                   sensors.empty() ? "" : (sensors.front().region.posterior ? "F(3, dof)" : "χ²(3)"));
  return h;
}

// A row's value and its sd, "+1.2 mm ± 0.4 mm", in the sense of the value as read.
std::string off_by(ObservationLabel const& label, double estimate, double sd, AngleUnit unit) {
  return fmt::format("{} ± {}", esc(label.quantity(estimate, unit)), esc(label.quantity(sd, unit).substr(1)));
}

std::string findings(ReportModel const& m) {
  std::string h = "<h2>What the adjustment found</h2>\n";
  if (m.result.findings.empty()) {
    h += "<p>Nothing to report: no suspect, no model error, every observation controlled.</p>\n";
  } else {
    h += "<ul class=\"findings\">";
    for (auto const& w : describe(m.result.findings, m.network(), m.unit())) h += "<li>" + esc(w) + "</li>";
    h += "</ul>\n";
  }
  return h;
}

std::string set_aside(ReportModel const& m) {
  if (m.result.set_aside.empty()) return {};
  std::string h =
      "<table><tr><th class=\"l\">set aside before the adjustment (gross error)</th><th>w</th><th>off "
      "by</th></tr>\n";
  for (SetAsideRow const& row : m.result.set_aside) {
    double const sign = m.network().observations()[row.observation].as_read_sign();
    ObservationLabel const label = m.label(row.observation);
    h += fmt::format("<tr><td class=\"l\">{}</td><td>{:.1f}</td><td>{}</td></tr>\n", esc(label.text()),
                     sign * row.w, off_by(label, sign * row.estimate, row.estimate_sd, m.unit()));
  }
  h += "</table>\n";
  return h;
}

std::string suspects(ReportModel const& m) {
  std::vector<stats::Suspect> const& suspects = m.result.suspects;
  if (suspects.empty()) return {};
  std::string h =
      "<table><tr><th>rank</th><th class=\"l\">observation</th><th>w</th><th>off by</th><th "
      "class=\"l\">cannot be "
      "told from</th></tr>\n";
  for (std::size_t k = 0; k < suspects.size(); ++k) {
    stats::Suspect const& s = suspects[k];
    double const sign = m.network().observations()[s.observation].as_read_sign();
    ObservationLabel const label = m.label(s.observation);
    std::string others;
    for (std::size_t j : s.confounded_with) others += (others.empty() ? "" : ", ") + m.label(j).text();
    h += fmt::format(
        "<tr><td>{}</td><td class=\"l\">{}{}</td><td>{:.2f}</td><td>{}</td><td "
        "class=\"l\">{}</td></tr>\n",
        k + 1, esc(label.text()), s.removed ? " (removed)" : "", sign * s.w,
        off_by(label, sign * s.estimate, s.estimate_sd, m.unit()), esc(others));
  }
  h += "</table>\n";
  return h;
}

std::string geometry(ReportModel const& m) {
  std::string h = "<h2>Geometry (marker frame)</h2>\n";
  h += "<figure>" + html::geometry_svg(m, 0, 1, true) + html::geometry_svg(m, 0, 2, false);
  h += "<figcaption>Plan (left) and side view (right): stations ▲, markers ■, targets ●, lines of sight (a "
       "suspect's dashed red); each sensor's ellipse is the shadow of its 95 % ellipsoid, exaggerated by the "
       "factor shown.</figcaption></figure>\n";
  return h;
}

// |w| of every observation against the critical value.
std::string tests(ReportModel const& m) {
  Result const& r = m.result;
  if (r.planned) return {};
  std::vector<Bar> bars;
  for (std::size_t i = 0; i < m.network().observations().size(); ++i) {
    auto const& t = r.tests[i];
    bool const suspect = std::any_of(r.suspects.begin(), r.suspects.end(),
                                     [&](stats::Suspect const& s) { return s.observation == i; });
    bool const removed = r.adjustment.factor[static_cast<Eigen::Index>(i)] <= 0.0;
    std::string const color = suspect ? "#b3261e" : removed ? "#9aa0a6" : t.outlier ? "#e8710a" : "#4a6fa5";
    bars.push_back({t.w ? std::abs(*t.w) : 0.0, color,
                    fmt::format("{}: |w| = {}", m.label(i).text(),
                                t.w ? fmt::format("{:.2f}", std::abs(*t.w)) : std::string("n/a"))});
  }
  return "<h2>Tests of the observations</h2>\n<figure>" +
         html::bar_chart(bars, m.critical.w, false,
                         "|w| of each observation, in file order (hover for which)") +
         "<figcaption>Red: suspects; orange: other failed tests; grey: removed (its predicted w); the dashed "
         "line "
         "is the critical value. Taller bars are cut at four times it, with their "
         "value.</figcaption></figure>\n";
}

std::string station_residuals(ReportModel const& m, std::size_t st) {
  model::Network const& net = m.network();
  std::vector<Bar> rows;
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& o = net.observations()[i];
    std::optional<double> const& w = m.result.tests[i].w;
    if (!o.polar() || o.station != st || !w) continue;
    char const* color = o.kind == model::ObservationKind::direction ? "#4a6fa5"
                        : o.kind == model::ObservationKind::zenith  ? "#2e9e6a"
                                                                    : "#8a5cb8";
    rows.push_back({o.as_read_sign() * *w, color,
                    fmt::format("{}: w = {:.2f}", m.label(i).text(), o.as_read_sign() * *w)});
  }
  return fmt::format(
      "<figure>{}<figcaption>Station {}: standardized residuals w (adjusted minus observed), "
      "distances purple, directions blue, zenith angles green.</figcaption></figure>\n",
      html::bar_chart(rows, m.critical.w, true, "w per observation of " + net.stations()[st].name),
      esc(net.stations()[st].name));
}

std::string residuals_per_station(ReportModel const& m) {
  if (m.result.planned) return {};
  std::string h = "<h2>Residuals per station</h2>\n";
  for (std::size_t st = 0; st < m.network().stations().size(); ++st) h += station_residuals(m, st);
  return h;
}

std::string variance_components(ReportModel const& m) {
  if (m.result.variance_components.empty()) return {};
  std::string h =
      "<h2>Variance components</h2>\n<table><tr><th class=\"l\">group</th><th>redundancy</th><th>factor on "
      "σ²</th><th>accepted</th><th class=\"l\">verdict</th></tr>\n";
  for (auto const& c : m.result.variance_components) {
    h += fmt::format(
        "<tr><td class=\"l\">{}</td><td>{:.2f}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n",
        esc(c.group), c.tested() ? c.statistic_dof : c.redundancy,
        c.factor ? fmt::format("{:.2f}", *c.factor) : "—",
        c.tested() ? fmt::format("{:.2f} to {:.2f}", c.lower, c.upper) : "—", esc(report::verdict(c)));
  }
  h += "</table>\n";
  return h;
}

// The full residual table, folded.
std::string all_observations(ReportModel const& m) {
  Result const& r = m.result;
  std::string h =
      "<details><summary>All observations</summary><table><tr><th>#</th><th class=\"l\">observation</th>"
      "<th>residual</th><th>r</th><th>w</th><th>MDB</th></tr>\n";
  for (std::size_t i = 0; i < m.network().observations().size(); ++i) {
    auto const& t = r.tests[i];
    double const sign = m.network().observations()[i].as_read_sign();
    ObservationLabel const label = m.label(i);
    h += fmt::format(
        "<tr><td>{}</td><td class=\"l\">{}</td><td>{}</td><td>{:.2f}</td><td>{}</td><td>{}</td></tr>\n",
        i + 1, esc(label.text()),
        esc(label.quantity(sign * r.adjustment.residual[static_cast<Eigen::Index>(i)], m.unit())),
        t.redundancy, t.w ? fmt::format("{:.2f}", sign * *t.w) : "—",
        t.mdb ? esc(label.quantity(*t.mdb, m.unit()).substr(1)) : "—");
  }
  h += "</table></details>\n";
  return h;
}

std::string page(ReportModel const& m, HtmlContext const& context, SimulationResult const* simulation,
                 Suggestion const* suggestion) {
  std::string h = head(m, context);
  if (!m.result.usable()) return h + failure(m);
  h += verdict_section(m);
  h += lever_arms(m);
  if (simulation) h += simulation_section(*simulation);
  if (suggestion) h += suggestion_section(m.survey(), *suggestion);
  h += findings(m);
  h += set_aside(m);
  h += suspects(m);
  h += geometry(m);
  h += tests(m);
  h += residuals_per_station(m);
  h += variance_components(m);
  h += all_observations(m);
  h += fmt::format("<p class=\"meta\">leverarm {} · {} · {}</p>\n</body></html>\n", kVersion,
                   esc(context.input_name), esc(context.generated));
  return h;
}

}  // namespace

std::string html_report(ReportModel const& model, HtmlContext const& context, Suggestion const* suggestion) {
  return page(model, context, nullptr, suggestion);
}

std::string html_report(Result const& r, HtmlContext const& context, Suggestion const* suggestion) {
  return page(build_report_model(r), context, nullptr, suggestion);
}

std::string html_report(SimulationResult const& simulation, HtmlContext const& context) {
  return page(build_report_model(simulation.truth), context, &simulation, nullptr);
}

}  // namespace leverarm::report
