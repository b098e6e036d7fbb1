#include "leverarm/suggest.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"

namespace leverarm {

namespace {

// A planning row (a target name only, FORMAT.md): plan_survey gives it its exact values. A
// face-two row carries placeholder values with a zenith angle beyond π, which marks the face.
Pointing planning_row(std::string const& point, bool face_two, SourceLocation const& where) {
  Pointing p;
  p.target = point;
  p.where = where;
  if (face_two) {
    p.distance_m = 0.0;
    p.direction_rad = 0.0;
    p.zenith_rad = 1.5 * kPi;
  }
  return p;
}

// Best first: the smaller worst sd, then the smaller worst blunder effect, then fewer
// uncontrolled observations.
bool better(PlannedQuality const& a, PlannedQuality const& b) {
  if (a.usable != b.usable) return a.usable;
  return std::tie(a.worst_sd_m, a.worst_mdb_effect_m, a.uncontrolled) <
         std::tie(b.worst_sd_m, b.worst_mdb_effect_m, b.uncontrolled);
}

PlannedQuality planned(Survey survey, std::vector<Setup> stations) {
  survey.stations = std::move(stations);
  survey.candidates.reset();
  return quality_of(plan_survey(std::move(survey)));
}

}  // namespace

PlannedQuality quality_of(Result const& plan) {
  PlannedQuality q;
  q.usable = plan.usable();
  if (!q.usable) {
    q.problem = plan.adjustment.summary.message;
    return q;
  }
  std::set<std::size_t> uncontrolled;
  for (SensorResult const& s : plan.sensors) {
    Eigen::Vector3d const sd = s.cov_apriori_imu.diagonal().cwiseMax(0.0).cwiseSqrt();
    Eigen::Index axis = 0;
    if (double const worst = sd.maxCoeff(&axis); worst > q.worst_sd_m || q.worst_sensor.empty()) {
      q.worst_sd_m = worst;
      q.worst_sensor = s.name;
      q.worst_axis = static_cast<int>(axis);
    }
    q.worst_mdb_effect_m = std::max(q.worst_mdb_effect_m, s.mdb_effect_imu_m.norm());
    uncontrolled.insert(s.uncontrolled_observations.begin(), s.uncontrolled_observations.end());
  }
  q.uncontrolled = static_cast<int>(uncontrolled.size());
  return q;
}

std::vector<std::string> visible_points(Survey const& survey, Candidate const& c) {
  Candidates const& rule = *survey.candidates;
  std::vector<std::pair<std::string, Eigen::Vector3d>> points;
  for (Marker const& m : survey.markers) points.emplace_back(m.name, m.xyz_m);
  for (Target const& t : survey.targets) {
    if (t.approx_m) points.emplace_back(t.name, *t.approx_m);
  }
  std::vector<std::string> out;
  for (auto const& [name, xyz] : points) {
    if (c.sees) {
      if (std::find(c.sees->begin(), c.sees->end(), name) != c.sees->end()) out.push_back(name);
      continue;
    }
    // Eq. M56: far enough to focus, and in front of its face.
    Eigen::Vector3d const to_station = c.xyz_m - xyz;
    double const sight = to_station.norm();
    if (sight < rule.min_sight_m) continue;
    auto const normal =
        std::find_if(rule.normals.begin(), rule.normals.end(),
                     [&, &point = name](Candidates::Normal const& n) { return n.point == point; });
    if (normal != rule.normals.end() &&
        normal->direction.dot(to_station) < std::cos(rule.max_incidence_rad) * sight)
      continue;
    out.push_back(name);
  }
  return out;
}

Setup candidate_setup(Survey const& survey, Candidate const& c, bool face_two) {
  Setup s;
  s.name = c.name;
  s.approx_m = c.xyz_m;
  s.where = c.where;
  for (std::string const& p : visible_points(survey, c)) {
    s.pointings.push_back(planning_row(p, false, c.where));
    if (face_two) s.pointings.push_back(planning_row(p, true, c.where));
  }
  return s;
}

Suggestion suggest_stations(Survey const& survey) {
  if (!survey.candidates)
    throw Error(survey.source +
                ": plan --suggest: the file has no `candidates` (a ring, a grid or "
                "positions under `at`; docs/format.md)");
  Candidates const& candidates = *survey.candidates;
  if (survey.instrument.empty())
    throw InputError(candidates.where,
                     "candidates: planning a set-up needs the instrument's accuracy (`instrument`)");
  for (Target const& t : survey.targets) {
    if (!t.approx_m)
      throw InputError(t.where, fmt::format("plan --suggest: target {} has no planned coordinates "
                                            "(`{}: [x, y, z]` under targets)",
                                            t.name, t.name));
  }
  Suggestion out;
  if (!survey.stations.empty()) {
    Survey own = survey;
    own.candidates.reset();
    out.file_stations = quality_of(plan_survey(std::move(own)));
  }
  std::vector<Setup> setups;
  for (Candidate const& c : candidates.positions) {
    CandidateResult r;
    r.name = c.name;
    r.xyz_m = c.xyz_m;
    for (std::string const& p : visible_points(survey, c)) {
      bool const marker = std::any_of(survey.markers.begin(), survey.markers.end(),
                                      [&](Marker const& m) { return m.name == p; });
      (marker ? r.markers_seen : r.targets_seen).push_back(p);
    }
    setups.push_back(candidate_setup(survey, c));
    r.quality = planned(survey, {setups.back()});
    out.candidates.push_back(std::move(r));
  }
  for (std::size_t k = 0; k < out.candidates.size(); ++k) {
    if (out.candidates[k].quality.usable) out.ranking.push_back(k);
  }
  std::stable_sort(out.ranking.begin(), out.ranking.end(), [&](std::size_t a, std::size_t b) {
    return better(out.candidates[a].quality, out.candidates[b].quality);
  });
  if (out.ranking.empty()) return out;

  std::size_t const best = out.ranking.front();
  Setup const& b = setups[best];
  out.best_survey = survey;
  out.best_survey->stations = {b};
  out.best_survey->candidates.reset();
  // A second station: each other candidate beside the best.
  std::optional<Gain> second;
  for (std::size_t k = 0; k < setups.size(); ++k) {
    if (k == best) continue;
    PlannedQuality const q = planned(survey, {b, setups[k]});
    if (!second || better(q, second->after)) second = Gain{"second station", setups[k].name, q};
  }
  if (second) out.gains.push_back(*second);
  // A second face at the best.
  out.gains.push_back(
      {"second face", "", planned(survey, {candidate_setup(survey, candidates.positions[best], true)})});
  // One more marker: the one the best does not see that helps most, if it could be made visible.
  std::optional<Gain> marker;
  for (Marker const& m : survey.markers) {
    if (std::find(out.candidates[best].markers_seen.begin(), out.candidates[best].markers_seen.end(),
                  m.name) != out.candidates[best].markers_seen.end())
      continue;
    Setup with = b;
    with.pointings.push_back(planning_row(m.name, false, b.where));
    PlannedQuality const q = planned(survey, {with});
    if (!marker || better(q, marker->after)) marker = Gain{"one more marker", m.name, q};
  }
  if (marker) out.gains.push_back(*marker);
  return out;
}

}  // namespace leverarm
