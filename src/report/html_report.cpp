#include "leverarm/report/html_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/version.hpp"

namespace leverarm::report {

namespace {

constexpr double kMmPerM = 1000.0;

std::string esc(std::string_view text) { return markup_escaped(text); }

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

// A linear map from model coordinates to an SVG box, the same scale on both axes.
struct View {
  double u0 = 0, v0 = 0, scale = 1, width = 640, height = 420, margin = 40;
  double su = 1, sv = 1;  // +1 or −1: screen direction of the model axes
  [[nodiscard]] double X(double u) const { return margin + (su * u - u0) * scale; }
  [[nodiscard]] double Y(double v) const { return margin + (sv * v - v0) * scale; }
};

View fit(std::vector<std::pair<double, double>> const& uv, double su, double sv, double width,
         double height) {
  View view;
  view.su = su, view.sv = sv, view.width = width, view.height = height;
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (auto const& [u, v] : uv) {
    umin = std::min(umin, su * u), umax = std::max(umax, su * u);
    vmin = std::min(vmin, sv * v), vmax = std::max(vmax, sv * v);
  }
  double const du = std::max(umax - umin, 1e-3), dv = std::max(vmax - vmin, 1e-3);
  view.scale = std::min((width - 2 * view.margin) / du, (height - 2 * view.margin) / dv);
  // Centre the drawing in the box.
  view.u0 = umin - ((width - 2 * view.margin) / view.scale - du) / 2;
  view.v0 = vmin - ((height - 2 * view.margin) / view.scale - dv) / 2;
  return view;
}

// 1, 2 or 5 times a power of ten, at most `x`.
double nice_below(double x) {
  if (!(x > 0)) return 1.0;
  double const p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= x) return m * p;
  }
  return p;
}

// A scale bar of 1, 2 or 5 × 10^k m, about a quarter of the drawing wide, at the bottom left.
std::string scale_bar(View const& view, double y) {
  double const bar_m = nice_below(0.25 * (view.width - 2 * view.margin) / view.scale);
  return fmt::format(
             R"~(<line x1="20" y1="{0:.1f}" x2="{1:.1f}" y2="{0:.1f}" stroke="#1d2630" stroke-width="2"/>)~",
             y, 20 + bar_m * view.scale) +
         fmt::format(R"~(<text x="20" y="{:.1f}" font-size="11">{} m</text>)~", y - 5, bar_m);
}

struct Geometry {
  model::Network const& net;
  Result const& r;
  std::vector<Eigen::Vector3d> station_xyz;
  std::vector<Eigen::Vector3d> point_xyz;
};

// One view (plan: axes 0 and 1; side: axes 0 and 2) as an SVG.
std::string geometry_svg(Geometry const& g, int a, int b, bool plan) {
  bool const flu = g.r.survey.frame == MarkerFrame::FLU;
  // FRD seen from above (−z): x right, y down the page; from the right side: x right, z down.
  // FLU: y and z point up the page.
  double const su = 1.0, sv = flu ? -1.0 : 1.0;
  std::vector<std::pair<double, double>> uv;
  for (auto const& s : g.station_xyz) uv.emplace_back(s[a], s[b]);
  for (auto const& p : g.point_xyz) uv.emplace_back(p[a], p[b]);
  View const view = fit(uv, su, sv, 520, 380);
  std::string svg = fmt::format(R"~(<svg width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)~",
                                view.width, view.height);
  // Lines of sight: one per station and point it observes.
  std::set<std::pair<std::size_t, std::size_t>> sights;
  std::set<std::pair<std::size_t, std::size_t>> suspect_sights;
  for (std::size_t i = 0; i < g.net.observations().size(); ++i) {
    auto const& o = g.net.observations()[i];
    if (!o.polar()) continue;
    sights.insert({o.station, o.point});
    for (auto const& s : g.r.suspects)
      if (s.observation == i) suspect_sights.insert({o.station, o.point});
  }
  for (auto const& [s, p] : sights) {
    bool const sus = suspect_sights.count({s, p}) > 0;
    svg += fmt::format(
        R"~(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="{}"{}/>)~",
        view.X(g.station_xyz[s][a]), view.Y(g.station_xyz[s][b]), view.X(g.point_xyz[p][a]),
        view.Y(g.point_xyz[p][b]), sus ? "#b3261e" : "#b8c2cc", sus ? 1.5 : 0.6,
        sus ? R"~( stroke-dasharray="5 3")~" : "");
  }
  // Markers and targets.
  for (std::size_t p = 0; p < g.net.points().size(); ++p) {
    auto const& point = g.net.points()[p];
    double const x = view.X(g.point_xyz[p][a]), y = view.Y(g.point_xyz[p][b]);
    if (point.role == model::Point::Role::target) {
      svg += fmt::format(R"~(<circle cx="{:.1f}" cy="{:.1f}" r="3.5" fill="#e8710a"/>)~", x, y);
      svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="11" fill="#7a3b00">{}</text>)~", x + 5,
                         y - 5, esc(point.name));
    } else {
      svg += fmt::format(R"~(<rect x="{:.1f}" y="{:.1f}" width="5" height="5" fill="#4a6fa5"/>)~", x - 2.5,
                         y - 2.5);
    }
  }
  // Sensors' error ellipses, exaggerated by one factor for the whole figure.
  double largest = 0.0;
  for (auto const& s : g.r.sensors) {
    auto const& e = plan ? s.plan_marker : s.side_marker;
    largest = std::max(largest, e.semi_major_m * s.region.scale);
  }
  double const exaggeration =
      largest > 0 ? nice_below(0.06 * (view.width - 2 * view.margin) / view.scale / largest) : 1.0;
  for (auto const& s : g.r.sensors) {
    auto const& e = plan ? s.plan_marker : s.side_marker;
    double const x = view.X(g.point_xyz[s.point][a]), y = view.Y(g.point_xyz[s.point][b]);
    // The ellipse's angle runs from the first axis toward the second; on the page the second
    // axis may point up (sv = −1).
    double const screen_deg =
        std::atan2(sv * std::sin(e.angle_rad), su * std::cos(e.angle_rad)) * 180.0 / kPi;
    svg += fmt::format(
        R"~(<ellipse cx="{:.1f}" cy="{:.1f}" rx="{:.2f}" ry="{:.2f}" transform="rotate({:.2f} {:.1f} {:.1f})" fill="rgba(179,38,30,0.15)" stroke="#b3261e" stroke-width="1.2"/>)~",
        x, y, std::max(e.semi_major_m * s.region.scale * exaggeration * view.scale, 0.5),
        std::max(e.semi_minor_m * s.region.scale * exaggeration * view.scale, 0.5), screen_deg, x, y);
  }
  // Stations.
  for (std::size_t s = 0; s < g.station_xyz.size(); ++s) {
    double const x = view.X(g.station_xyz[s][a]), y = view.Y(g.station_xyz[s][b]);
    svg += fmt::format(R"~(<polygon points="{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}" fill="#1d2630"/>)~", x,
                       y - 6, x - 5, y + 4, x + 5, y + 4);
    svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="12" font-weight="600">{}</text>)~", x + 7,
                       y + 4, esc(g.net.stations()[s].name));
  }
  // Axes and scale bar.
  char const* const names = "xyz";
  double const by = view.height - 14;
  svg += scale_bar(view, by);
  svg += fmt::format(
      R"~(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="end">{} →   {} {}   ellipses: 95 % × {}</text>)~",
      view.width - 10, by, names[a], names[b], sv > 0 ? "↓" : "↑", exaggeration);
  svg += "</svg>";
  return svg;
}

struct Bar {
  double value;
  std::string color;
  std::string title;
};

// A bar chart of values with ±critical lines (signed) or a critical line (|w|).
std::string bar_chart(std::vector<Bar> const& bars, double critical, bool is_signed,
                      std::string const& label) {
  double const width = 1000, height = is_signed ? 180 : 200, left = 44, right = 10, top = 12, bottom = 22;
  double top_value = critical * 1.3;
  for (auto const& b : bars) top_value = std::max(top_value, std::abs(b.value));
  top_value = std::min(top_value, 4.0 * critical);  // taller bars are clipped, their value shown
  double const plot_h = height - top - bottom;
  double const zero = is_signed ? top + plot_h / 2 : top + plot_h;
  double const unit = (is_signed ? plot_h / 2 : plot_h) / top_value;
  double const step = (width - left - right) / std::max<double>(1.0, static_cast<double>(bars.size()));
  std::string svg =
      fmt::format(R"~(<svg width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)~", width, height);
  for (int sgn : is_signed ? std::array<int, 2>{1, -1} : std::array<int, 2>{1, 1}) {
    double const y = zero - sgn * critical * unit;
    svg += fmt::format(
        R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#b3261e" stroke-dasharray="6 3"/>)~", left,
        y, width - right, y);
  }
  svg += fmt::format(R"~(<text x="{}" y="{:.1f}" font-size="10" fill="#b3261e">{:.2f}</text>)~", 2.0,
                     zero - critical * unit + 3, critical);
  svg += fmt::format(R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#556"/>)~", left, zero,
                     width - right, zero);
  for (std::size_t k = 0; k < bars.size(); ++k) {
    Bar const& b = bars[k];
    double const v = is_signed ? b.value : std::abs(b.value);
    bool const clipped = std::abs(v) > top_value;
    double const h = std::min(std::abs(v), top_value) * unit;
    double const x = left + static_cast<double>(k) * step;
    double const y = v >= 0 ? zero - h : zero;
    svg += fmt::format(
        R"~(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="{}"><title>{}</title></rect>)~",
        x + 0.1 * step, y, std::max(0.8 * step, 0.8), std::max(h, 0.5), b.color, esc(b.title));
    if (clipped) {
      svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="9" fill="#b3261e">{:.0f}</text>)~", x,
                         v >= 0 ? zero - h + 9 : zero + h - 2, v);
    }
  }
  svg += fmt::format(R"~(<text x="{}" y="{}" font-size="11">{}</text>)~", left, height - 6, esc(label));
  svg += "</svg>";
  return svg;
}

std::string mm(double m) { return fmt::format("{:.2f}", m * kMmPerM); }

// σ̂0 of the trials: bars of counts, and the χ²(f)/f prediction as a line over them.
std::string sigma0_histogram_svg(Sigma0Histogram const& hist) {
  double const width = 1000, height = 240, left = 50, right = 10, top = 12, bottom = 34;
  std::size_t const bins = hist.counts.size();
  double top_count = 1.0;
  for (std::size_t b = 0; b < bins; ++b)
    top_count = std::max({top_count, static_cast<double>(hist.counts[b]), hist.expected[b]});
  top_count *= 1.1;
  double const plot_w = width - left - right, plot_h = height - top - bottom;
  double const step = plot_w / static_cast<double>(bins);
  auto Y = [&](double c) { return top + plot_h * (1.0 - c / top_count); };
  std::string svg =
      fmt::format(R"~(<svg width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)~", width, height);
  for (std::size_t b = 0; b < bins; ++b) {
    double const x = left + static_cast<double>(b) * step;
    svg += fmt::format(
        R"~(<rect x="{:.1f}" y="{:.1f}" width="{:.1f}" height="{:.1f}" fill="#7a9cc6"><title>{:.3f}–{:.3f}: {} trials ({:.1f} predicted)</title></rect>)~",
        x + 0.05 * step, Y(hist.counts[b]), 0.9 * step, top + plot_h - Y(hist.counts[b]), hist.edges[b],
        hist.edges[b + 1], hist.counts[b], hist.expected[b]);
  }
  std::string points;
  for (std::size_t b = 0; b < bins; ++b)
    points +=
        fmt::format("{:.1f},{:.1f} ", left + (static_cast<double>(b) + 0.5) * step, Y(hist.expected[b]));
  svg += fmt::format(R"~(<polyline points="{}" fill="none" stroke="#b3261e" stroke-width="2"/>)~", points);
  svg += fmt::format(R"~(<line x1="{}" y1="{:.1f}" x2="{}" y2="{:.1f}" stroke="#556"/>)~", left, top + plot_h,
                     width - right, top + plot_h);
  for (std::size_t b = 0; b <= bins; b += 5) {
    double const x = left + static_cast<double>(b) * step;
    svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="10" text-anchor="middle">{:.2f}</text>)~",
                       x, top + plot_h + 13, hist.edges[b]);
  }
  svg += fmt::format(
      R"~(<text x="{}" y="{}" font-size="11">σ0 a posteriori of each trial (bars); red: what χ²(f)/f predicts</text>)~",
      left, height - 4);
  svg += "</svg>";
  return svg;
}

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
    h += "<figure>" + sigma0_histogram_svg(sim.sigma0_histogram) +
         "<figcaption>If the stochastic model holds, the bars follow the red line.</figcaption></figure>\n";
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

// Plan view of the candidate set-ups (M56): each coloured by its predicted worst sd, from green
// (the best) to red (the worst usable), grey where it cannot be a set-up; the best is labelled.
std::string candidates_svg(Survey const& survey, Suggestion const& sug) {
  bool const flu = survey.frame == MarkerFrame::FLU;
  double const sv = flu ? -1.0 : 1.0;
  std::vector<std::pair<double, double>> uv;
  for (Marker const& m : survey.markers) uv.emplace_back(m.xyz_m.x(), m.xyz_m.y());
  for (Target const& t : survey.targets) {
    if (t.approx_m) uv.emplace_back(t.approx_m->x(), t.approx_m->y());
  }
  for (CandidateResult const& c : sug.candidates) uv.emplace_back(c.xyz_m.x(), c.xyz_m.y());
  View const view = fit(uv, 1.0, sv, 640, 460);
  std::string svg = fmt::format(R"~(<svg width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)~",
                                view.width, view.height);
  for (Marker const& m : survey.markers)
    svg += fmt::format(R"~(<rect x="{:.1f}" y="{:.1f}" width="5" height="5" fill="#4a6fa5"/>)~",
                       view.X(m.xyz_m.x()) - 2.5, view.Y(m.xyz_m.y()) - 2.5);
  for (Target const& t : survey.targets) {
    if (!t.approx_m) continue;
    double const x = view.X(t.approx_m->x()), y = view.Y(t.approx_m->y());
    svg += fmt::format(R"~(<circle cx="{:.1f}" cy="{:.1f}" r="3.5" fill="#e8710a"/>)~", x, y);
    svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="11" fill="#7a3b00">{}</text>)~", x + 5,
                       y - 5, esc(t.name));
  }
  std::vector<int> rank(sug.candidates.size(), -1);
  for (std::size_t r = 0; r < sug.ranking.size(); ++r) rank[sug.ranking[r]] = static_cast<int>(r);
  double const last = std::max<double>(1.0, static_cast<double>(sug.ranking.size()) - 1.0);
  for (std::size_t k = 0; k < sug.candidates.size(); ++k) {
    CandidateResult const& c = sug.candidates[k];
    double const x = view.X(c.xyz_m.x()), y = view.Y(c.xyz_m.y());
    std::string colour = "#b8c2cc";
    if (rank[k] >= 0) {
      double const t = rank[k] / last;  // 0 best … 1 worst
      colour =
          fmt::format("rgb({},{},{})", static_cast<int>(40 + 180 * t), static_cast<int>(150 - 100 * t), 60);
    }
    std::string const tip =
        rank[k] >= 0 ? fmt::format("{}: rank {}, worst sd {:.2f} mm", c.name, rank[k] + 1,
                                   c.quality.worst_sd_m * kMmPerM)
                     : fmt::format("{}: cannot be a set-up ({} markers seen)", c.name, c.markers_seen.size());
    svg += fmt::format(
        R"~(<circle cx="{:.1f}" cy="{:.1f}" r="{}" fill="{}" stroke="#1d2630" stroke-width="{}"><title>{}</title></circle>)~",
        x, y, rank[k] == 0 ? 9 : 6, colour, rank[k] == 0 ? 2 : 0.5, esc(tip));
    if (rank[k] >= 0 && rank[k] < 3)
      svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="12" font-weight="600">{} ({})</text>)~",
                         x + 9, y + 4, esc(c.name), rank[k] + 1);
  }
  double const by = view.height - 14;
  svg += scale_bar(view, by);
  svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="end">x →   y {}</text>)~",
                     view.width - 10, by, sv > 0 ? "↓" : "↑");
  svg += "</svg>";
  return svg;
}

std::string quality_cells(PlannedQuality const& q) {
  if (!q.usable) return "<td colspan=\"3\" class=\"l\">" + esc(q.problem) + "</td>";
  return fmt::format("<td>{} ({} {})</td><td>{}</td><td>{}</td>", mm(q.worst_sd_m), esc(q.worst_sensor),
                     "xyz"[q.worst_axis], mm(q.worst_mdb_effect_m), q.uncontrolled);
}

// `plan --suggest`'s section: the candidates' plan view, their ranking and the gains.
std::string suggestion_section(Survey const& survey, Suggestion const& sug) {
  std::string h = "<h2>Where to set up (candidates)</h2>\n<figure>" + candidates_svg(survey, sug) +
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

std::string page(Result const& r, HtmlContext const& context, SimulationResult const* simulation,
                 Suggestion const* suggestion);

}  // namespace

std::string html_report(Result const& r, HtmlContext const& context, Suggestion const* suggestion) {
  return page(r, context, nullptr, suggestion);
}

std::string html_report(SimulationResult const& simulation, HtmlContext const& context) {
  return page(simulation.truth, context, &simulation, nullptr);
}

namespace {

std::string page(Result const& r, HtmlContext const& context, SimulationResult const* simulation,
                 Suggestion const* suggestion) {
  Survey const& survey = r.survey;
  model::Network const& net = r.network;
  AngleUnit const unit = survey.angle_unit;
  std::string title = survey.title.empty() ? context.input_name : survey.title;
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
  h += fmt::format("<title>leverarm: {}</title><style>{}</style></head><body>\n", esc(title), kStyle);
  h += fmt::format("<h1>{}</h1>\n", esc(title));
  h += fmt::format(
      "<p class=\"meta\">input <span class=\"mono\">{}</span> · SHA-256 <span "
      "class=\"mono\">{}</span><br>leverarm "
      "{} · {} · angles in {} · marker frame {} · estimator {}</p>\n",
      esc(context.input_name), esc(context.input_sha256), kVersion, esc(context.generated), name(unit),
      name(survey.frame), name(survey.options.estimator));

  if (!r.usable()) {
    h += fmt::format("<div class=\"verdict bad\">No usable solution: {}</div>\n<ul class=\"findings\">",
                     esc(r.adjustment.summary.message));
    for (auto const& p : describe(r.problems, net, unit)) h += "<li>" + esc(p) + "</li>";
    h += "</ul></body></html>\n";
    return h;
  }
  solve::Adjustment const& adj = r.adjustment;
  double const critical = stats::w_critical(survey.options.alpha);

  // Verdict.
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
  h += fmt::format("<div class=\"verdict {}\">{}</div>\n", code == 0 ? "ok" : "fail", esc(headline));
  h += "<p>";
  if (r.sigma0) {
    h += fmt::format(
        "σ0 a posteriori {:.3f} (a priori 1). Global test χ²({}) at α {}: vᵀPv = {:.2f}, accepted in "
        "[{:.2f}, "
        "{:.2f}]: <b>{}</b>. ",
        *r.sigma0, adj.dof, r.global.alpha, r.global.statistic, r.global.lower, r.global.upper,
        r.global.passed ? "passed" : "failed");
  }
  h += fmt::format(
      "{} observations, {} unknowns, redundancy {}; single tests at α0 {}: |w| &gt; {:.2f}.</p>\n",
      adj.active, net.parameter_count(), adj.dof, survey.options.alpha, critical);

  // Lever arms.
  h += "<h2>Lever arms in the IMU frame</h2>\n<table><tr><th class=\"l\">sensor</th><th>x [m]</th><th>y "
       "[m]</th>"
       "<th>z [m]</th><th>sx [mm]</th><th>sy [mm]</th><th>sz [mm]</th><th>95 % ellipsoid semi-axes [mm]</th>"
       "<th>largest effect of an undetected blunder [mm]</th></tr>\n";
  double const vf = r.variance_factor();
  for (SensorResult const& s : r.sensors) {
    Eigen::Vector3d const sd = s.cov_apriori_imu.diagonal().cwiseSqrt() * std::sqrt(vf);
    h += fmt::format(
        "<tr><td "
        "class=\"l\">{}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{} / {} / {}</td><td>{:.2f}</td></tr>\n",
        esc(s.name), s.lever_arm_imu_m.x(), s.lever_arm_imu_m.y(), s.lever_arm_imu_m.z(), mm(sd.x()),
        mm(sd.y()), mm(sd.z()), mm(s.region.semi_axes_m[0]), mm(s.region.semi_axes_m[1]),
        mm(s.region.semi_axes_m[2]), s.mdb_effect_imu_m.norm() * kMmPerM);
  }
  h +=
      fmt::format("</table><p class=\"meta\">Ellipsoids: {} ({}).</p>\n",
                  r.sensors.empty() ? "" : (r.sensors.front().region.posterior ? "a posteriori" : "a priori"),
                  r.sensors.empty() ? "" : (r.sensors.front().region.posterior ? "F(3, dof)" : "χ²(3)"));
  if (simulation) h += simulation_section(*simulation);
  if (suggestion) h += suggestion_section(survey, *suggestion);

  // Findings and suspects.
  h += "<h2>What the adjustment found</h2>\n";
  if (r.findings.empty()) {
    h += "<p>Nothing to report: no suspect, no model error, every observation controlled.</p>\n";
  } else {
    h += "<ul class=\"findings\">";
    for (auto const& w : describe(r.findings, net, unit)) h += "<li>" + esc(w) + "</li>";
    h += "</ul>\n";
  }
  if (!r.set_aside.empty()) {
    h += "<table><tr><th class=\"l\">set aside before the adjustment (gross error)</th><th>w</th><th>off "
         "by</th></tr>\n";
    for (SetAsideRow const& row : r.set_aside) {
      double const sign = net.observations()[row.observation].as_read_sign();
      h += fmt::format("<tr><td class=\"l\">{}</td><td>{:.1f}</td><td>{} ± {}</td></tr>\n",
                       esc(observation_label(row.observation, net)), sign * row.w,
                       esc(observation_quantity(sign * row.estimate, row.observation, net, unit)),
                       esc(observation_quantity(row.estimate_sd, row.observation, net, unit).substr(1)));
    }
    h += "</table>\n";
  }
  if (!r.suspects.empty()) {
    h += "<table><tr><th>rank</th><th class=\"l\">observation</th><th>w</th><th>off by</th><th "
         "class=\"l\">cannot be "
         "told from</th></tr>\n";
    for (std::size_t k = 0; k < r.suspects.size(); ++k) {
      stats::Suspect const& s = r.suspects[k];
      double const sign = net.observations()[s.observation].as_read_sign();
      std::string others;
      for (std::size_t j : s.confounded_with)
        others += (others.empty() ? "" : ", ") + observation_label(j, net);
      h += fmt::format(
          "<tr><td>{}</td><td class=\"l\">{}{}</td><td>{:.2f}</td><td>{} ± {}</td><td "
          "class=\"l\">{}</td></tr>\n",
          k + 1, esc(observation_label(s.observation, net)), s.removed ? " (removed)" : "", sign * s.w,
          esc(observation_quantity(sign * s.estimate, s.observation, net, unit)),
          esc(observation_quantity(s.estimate_sd, s.observation, net, unit).substr(1)), esc(others));
    }
    h += "</table>\n";
  }

  // Geometry.
  Geometry g{net, r, {}, {}};
  for (std::size_t s = 0; s < net.stations().size(); ++s)
    g.station_xyz.push_back(net.station_position(adj.x, s));
  for (std::size_t p = 0; p < net.points().size(); ++p) g.point_xyz.push_back(net.point_position(adj.x, p));
  h += "<h2>Geometry (marker frame)</h2>\n";
  h += "<figure>" + geometry_svg(g, 0, 1, true) + geometry_svg(g, 0, 2, false);
  h += "<figcaption>Plan (left) and side view (right): stations ▲, markers ■, targets ●, lines of sight (a "
       "suspect's dashed red); each sensor's ellipse is the shadow of its 95 % ellipsoid, exaggerated by the "
       "factor shown.</figcaption></figure>\n";

  // Tests.
  std::vector<Bar> bars;
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& t = r.tests[i];
    bool const suspect = std::any_of(r.suspects.begin(), r.suspects.end(),
                                     [&](stats::Suspect const& s) { return s.observation == i; });
    bool const removed = adj.factor[static_cast<Eigen::Index>(i)] <= 0.0;
    std::string const color = suspect ? "#b3261e" : removed ? "#9aa0a6" : t.outlier ? "#e8710a" : "#4a6fa5";
    bars.push_back({t.w ? std::abs(*t.w) : 0.0, color,
                    fmt::format("{}: |w| = {}", observation_label(i, net),
                                t.w ? fmt::format("{:.2f}", std::abs(*t.w)) : std::string("n/a"))});
  }
  if (!r.planned)
    h += "<h2>Tests of the observations</h2>\n<figure>" +
         bar_chart(bars, critical, false, "|w| of each observation, in file order (hover for which)") +
         "<figcaption>Red: suspects; orange: other failed tests; grey: removed (its predicted w); the dashed "
         "line "
         "is the critical value. Taller bars are cut at four times it, with their "
         "value.</figcaption></figure>\n";

  // Residuals per station.
  if (!r.planned) h += "<h2>Residuals per station</h2>\n";
  for (std::size_t st = 0; st < net.stations().size() && !r.planned; ++st) {
    std::vector<Bar> rows;
    for (std::size_t i = 0; i < net.observations().size(); ++i) {
      auto const& o = net.observations()[i];
      if (!o.polar() || o.station != st || !r.tests[i].w) continue;
      char const* color = o.kind == model::ObservationKind::direction ? "#4a6fa5"
                          : o.kind == model::ObservationKind::zenith  ? "#2e9e6a"
                                                                      : "#8a5cb8";
      rows.push_back(
          {o.as_read_sign() * *r.tests[i].w, color,
           fmt::format("{}: w = {:.2f}", observation_label(i, net), o.as_read_sign() * *r.tests[i].w)});
    }
    h += fmt::format(
        "<figure>{}<figcaption>Station {}: standardized residuals w (adjusted minus observed), "
        "distances purple, directions blue, zenith angles green.</figcaption></figure>\n",
        bar_chart(rows, critical, true, "w per observation of " + net.stations()[st].name),
        esc(net.stations()[st].name));
  }

  // Variance components.
  if (!r.variance_components.empty()) {
    h +=
        "<h2>Variance components</h2>\n<table><tr><th class=\"l\">group</th><th>redundancy</th><th>factor on "
        "σ²</th><th>accepted</th><th class=\"l\">verdict</th></tr>\n";
    for (auto const& c : r.variance_components) {
      h += fmt::format(
          "<tr><td class=\"l\">{}</td><td>{:.2f}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td></tr>\n",
          esc(c.group), c.redundancy, c.factor ? fmt::format("{:.2f}", *c.factor) : "—",
          c.factor ? fmt::format("{:.2f} to {:.2f}", c.lower, c.upper) : "—", esc(verdict(c)));
    }
    h += "</table>\n";
  }

  // The full residual table, folded.
  h += "<details><summary>All observations</summary><table><tr><th>#</th><th class=\"l\">observation</th>"
       "<th>residual</th><th>r</th><th>w</th><th>MDB</th></tr>\n";
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& t = r.tests[i];
    auto const& o = net.observations()[i];
    double const sign = o.as_read_sign();
    h += fmt::format(
        "<tr><td>{}</td><td class=\"l\">{}</td><td>{}</td><td>{:.2f}</td><td>{}</td><td>{}</td></tr>\n",
        i + 1, esc(observation_label(i, net)),
        esc(observation_quantity(sign * adj.residual[static_cast<Eigen::Index>(i)], i, net, unit)),
        t.redundancy, t.w ? fmt::format("{:.2f}", sign * *t.w) : "—",
        t.mdb ? esc(observation_quantity(*t.mdb, i, net, unit).substr(1)) : "—");
  }
  h += "</table></details>\n";
  h += fmt::format("<p class=\"meta\">leverarm {} · {} · {}</p>\n</body></html>\n", kVersion,
                   esc(context.input_name), esc(context.generated));
  return h;
}

}  // namespace

}  // namespace leverarm::report
