/// @file
/// The HTML report's figures (html_figures.hpp): inline SVG, drawn from the report model.
#include "html_figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/text.hpp"

namespace leverarm::report::html {

namespace {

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

// One view of the geometry: the model's coordinates on axes a and b, drawn layer by layer.
class GeometryFigure {
 public:
  GeometryFigure(ReportModel const& m, int a, int b) : m_(m), a_(a), b_(b) {
    // FRD seen from above (−z): x right, y down the page; from the right side: x right, z down.
    // FLU: y and z point up the page.
    sv_ = m.survey().frame == MarkerFrame::FLU ? -1.0 : 1.0;
    std::vector<std::pair<double, double>> uv;
    for (auto const& s : m.stations) uv.emplace_back(s.xyz_m[a], s.xyz_m[b]);
    for (auto const& p : m.points) uv.emplace_back(p.xyz_m[a], p.xyz_m[b]);
    view_ = fit(uv, su_, sv_, 520, 380);
  }

  std::string svg(bool plan) const {
    std::string svg = fmt::format(R"~(<svg width="{0}" height="{1}" viewBox="0 0 {0} {1}" role="img">)~",
                                  view_.width, view_.height);
    sight_lines(svg);
    points(svg);
    double const exaggeration = ellipses(svg, plan);
    stations(svg);
    axes(svg, exaggeration);
    svg += "</svg>";
    return svg;
  }

 private:
  [[nodiscard]] double x(Eigen::Vector3d const& xyz) const { return view_.X(xyz[a_]); }
  [[nodiscard]] double y(Eigen::Vector3d const& xyz) const { return view_.Y(xyz[b_]); }
  [[nodiscard]] Eigen::Vector3d const& station(std::size_t s) const { return m_.stations[s].xyz_m; }
  [[nodiscard]] Eigen::Vector3d const& point(std::size_t p) const { return m_.points[p].xyz_m; }

  // Lines of sight: one per station and point it observes, a suspect's dashed red.
  void sight_lines(std::string& svg) const {
    model::Network const& net = m_.network();
    std::set<std::pair<std::size_t, std::size_t>> sights;
    std::set<std::pair<std::size_t, std::size_t>> suspect_sights;
    for (std::size_t i = 0; i < net.observations().size(); ++i) {
      auto const& o = net.observations()[i];
      if (!o.polar()) continue;
      sights.insert({o.station, o.point});
      for (auto const& s : m_.result.suspects)
        if (s.observation == i) suspect_sights.insert({o.station, o.point});
    }
    for (auto const& [s, p] : sights) {
      bool const sus = suspect_sights.count({s, p}) > 0;
      svg += fmt::format(
          R"~(<line x1="{:.1f}" y1="{:.1f}" x2="{:.1f}" y2="{:.1f}" stroke="{}" stroke-width="{}"{}/>)~",
          x(station(s)), y(station(s)), x(point(p)), y(point(p)), sus ? "#b3261e" : "#b8c2cc",
          sus ? 1.5 : 0.6, sus ? R"~( stroke-dasharray="5 3")~" : "");
    }
  }

  // Markers and targets.
  void points(std::string& svg) const {
    for (std::size_t p = 0; p < m_.network().points().size(); ++p) {
      auto const& pt = m_.network().points()[p];
      double const px = x(point(p)), py = y(point(p));
      if (pt.role == model::Point::Role::target) {
        svg += fmt::format(R"~(<circle cx="{:.1f}" cy="{:.1f}" r="3.5" fill="#e8710a"/>)~", px, py);
        svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="11" fill="#7a3b00">{}</text>)~", px + 5,
                           py - 5, esc(pt.name));
      } else {
        svg += fmt::format(R"~(<rect x="{:.1f}" y="{:.1f}" width="5" height="5" fill="#4a6fa5"/>)~", px - 2.5,
                           py - 2.5);
      }
    }
  }

  // Sensors' error ellipses, exaggerated by one factor for the whole figure; returns it.
  double ellipses(std::string& svg, bool plan) const {
    double largest = 0.0;
    for (auto const& s : m_.result.sensors) {
      auto const& e = plan ? s.plan_marker : s.side_marker;
      largest = std::max(largest, e.semi_major_m * s.region.scale);
    }
    double const exaggeration =
        largest > 0 ? nice_below(0.06 * (view_.width - 2 * view_.margin) / view_.scale / largest) : 1.0;
    for (auto const& s : m_.result.sensors) {
      auto const& e = plan ? s.plan_marker : s.side_marker;
      double const px = x(point(s.point)), py = y(point(s.point));
      // The ellipse's angle runs from the first axis toward the second; on the page the second
      // axis may point up (sv = −1).
      double const screen_deg =
          std::atan2(sv_ * std::sin(e.angle_rad), su_ * std::cos(e.angle_rad)) * 180.0 / kPi;
      svg += fmt::format(
          R"~(<ellipse cx="{:.1f}" cy="{:.1f}" rx="{:.2f}" ry="{:.2f}" transform="rotate({:.2f} {:.1f} {:.1f})" fill="rgba(179,38,30,0.15)" stroke="#b3261e" stroke-width="1.2"/>)~",
          px, py, std::max(e.semi_major_m * s.region.scale * exaggeration * view_.scale, 0.5),
          std::max(e.semi_minor_m * s.region.scale * exaggeration * view_.scale, 0.5), screen_deg, px, py);
    }
    return exaggeration;
  }

  void stations(std::string& svg) const {
    for (std::size_t s = 0; s < m_.stations.size(); ++s) {
      double const px = x(station(s)), py = y(station(s));
      svg += fmt::format(R"~(<polygon points="{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}" fill="#1d2630"/>)~",
                         px, py - 6, px - 5, py + 4, px + 5, py + 4);
      svg += fmt::format(R"~(<text x="{:.1f}" y="{:.1f}" font-size="12" font-weight="600">{}</text>)~",
                         px + 7, py + 4, esc(m_.network().stations()[s].name));
    }
  }

  // Axes and scale bar.
  void axes(std::string& svg, double exaggeration) const {
    char const* const names = "xyz";
    double const by = view_.height - 14;
    svg += scale_bar(view_, by);
    svg += fmt::format(
        R"~(<text x="{:.1f}" y="{:.1f}" font-size="11" text-anchor="end">{} →   {} {}   ellipses: 95 % × {}</text>)~",
        view_.width - 10, by, names[a_], names[b_], sv_ > 0 ? "↓" : "↑", exaggeration);
  }

  ReportModel const& m_;
  int a_, b_;
  double su_ = 1.0, sv_ = 1.0;  // +1 or −1: screen direction of the model axes
  View view_;
};

}  // namespace

std::string geometry_svg(ReportModel const& m, int a, int b, bool plan) {
  return GeometryFigure(m, a, b).svg(plan);
}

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

}  // namespace leverarm::report::html
