#include "leverarm/suggest.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <string_view>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/covariance.hpp"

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

// Eq. M56a: the worst a priori lever-arm sd once each hidden marker's planned rows join the best
// set-up, as a rank-k update of that set-up's plan `base`. With the rows' Jacobian A over the
// parameter blocks T they touch and their weights P,
//   Q' = Q − Q Aᵀ (P⁻¹ + A Q Aᵀ)⁻¹ A Q,
// and a sensor's point q needs only Q(q, T): one pass over the markers, not one plan each
// (2 000 hidden markers took 2.1 s as plans). Empty when the rows' model does not share the
// plan's parameters (the caller then plans each marker).
std::vector<double> worst_sd_with_each(Result const& base, std::vector<std::string> const& hidden) {
  Survey with = base.survey;
  with.candidates.reset();
  for (std::string const& m : hidden)
    with.stations.front().pointings.push_back(planning_row(m, false, with.stations.front().where));
  model::Network const net = model::Network::from_survey(planned_survey(std::move(with)));
  auto const& blocks = net.parameter_blocks();
  auto const& base_blocks = base.network.parameter_blocks();
  bool const same =
      blocks.size() == base_blocks.size() &&
      std::equal(blocks.begin(), blocks.end(), base_blocks.begin(),
                 [](auto const& a, auto const& b) { return a.offset == b.offset && a.dim == b.dim; });
  if (!same) return {};
  model::Linearization const lin = net.linearize(base.adjustment.x);
  solve::Covariance const& Q = *base.adjustment.covariance;
  // The rows of each hidden marker (its pointing's observation blocks).
  std::vector<std::vector<std::uint32_t>> rows_of(hidden.size());
  std::map<std::size_t, std::size_t> hidden_index;
  for (std::size_t h = 0; h < hidden.size(); ++h) hidden_index[*net.find_point(hidden[h])] = h;
  for (std::uint32_t k = 0; k < net.blocks().size(); ++k) {
    auto const& o = net.observations()[net.blocks()[k].first_row];
    if (!o.polar()) continue;
    if (auto const it = hidden_index.find(o.point); it != hidden_index.end())
      rows_of[it->second].push_back(k);
  }
  std::vector<double> worst(hidden.size(), 0.0);
  for (std::size_t h = 0; h < hidden.size(); ++h) {
    // T and the stacked A, P⁻¹.
    std::vector<std::uint32_t> touched;
    int rows = 0;
    for (std::uint32_t k : rows_of[h]) {
      auto const& ob = net.blocks()[k];
      rows += ob.rows;
      for (int t = 0; t < ob.touched; ++t) {
        std::uint32_t const b = ob.parameter_blocks[static_cast<std::size_t>(t)];
        if (std::find(touched.begin(), touched.end(), b) == touched.end()) touched.push_back(b);
      }
    }
    std::vector<int> column(touched.size());
    int cols = 0;
    for (std::size_t t = 0; t < touched.size(); ++t) {
      column[t] = cols;
      cols += blocks[touched[t]].dim;
    }
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, cols);
    Eigen::VectorXd variance(rows);
    int r = 0;
    for (std::uint32_t k : rows_of[h]) {
      auto const& ob = net.blocks()[k];
      for (int t = 0; t < ob.touched; ++t) {
        auto const at =
            std::find(touched.begin(), touched.end(), ob.parameter_blocks[static_cast<std::size_t>(t)]);
        A.block(r, column[static_cast<std::size_t>(at - touched.begin())], ob.rows, blocks[*at].dim) =
            lin.J[k][static_cast<std::size_t>(t)];
      }
      variance.segment(r, ob.rows) = lin.sigma.segment(ob.first_row, ob.rows).array().square();
      r += ob.rows;
    }
    Eigen::MatrixXd C(cols, cols);
    for (std::size_t a = 0; a < touched.size(); ++a)
      for (std::size_t b = 0; b < touched.size(); ++b)
        C.block(column[a], column[b], blocks[touched[a]].dim, blocks[touched[b]].dim) =
            Q.block(touched[a], touched[b]);
    Eigen::MatrixXd M = A * C * A.transpose();
    M.diagonal() += variance;
    Eigen::LDLT<Eigen::MatrixXd> const M_inv(M);
    for (SensorResult const& s : base.sensors) {
      auto const q = base.network.points()[s.point].parameter_block;
      if (!q) continue;
      Eigen::MatrixXd Qq(3, cols);
      for (std::size_t t = 0; t < touched.size(); ++t)
        Qq.middleCols(column[t], blocks[touched[t]].dim) = Q.block(*q, touched[t]);
      Eigen::MatrixXd const B = Qq * A.transpose();
      Eigen::Matrix3d const Q_after = Q.block(*q, *q) - B * M_inv.solve(B.transpose());
      Eigen::Matrix3d const cov = base.imu_R_marker * Q_after * base.imu_R_marker.transpose();
      worst[h] = std::max(worst[h], std::sqrt(std::max(cov.diagonal().maxCoeff(), 0.0)));
    }
  }
  return worst;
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
  std::unordered_map<std::string_view, Eigen::Vector3d const*> normal_of;
  for (Candidates::Normal const& n : rule.normals) normal_of.emplace(n.point, &n.direction);
  std::unordered_set<std::string_view> sees;
  if (c.sees) sees.insert(c.sees->begin(), c.sees->end());
  std::vector<std::string> out;
  for (auto const& [name, xyz] : points) {
    if (c.sees) {
      if (sees.count(name) > 0) out.push_back(name);
      continue;
    }
    // Eq. M56: far enough to focus, and in front of its face.
    Eigen::Vector3d const to_station = c.xyz_m - xyz;
    double const sight = to_station.norm();
    if (sight < rule.min_sight_m) continue;
    auto const normal = normal_of.find(name);
    if (normal != normal_of.end() &&
        normal->second->dot(to_station) < std::cos(rule.max_incidence_rad) * sight)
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
  std::unordered_set<std::string_view> marker_names;
  for (Marker const& m : survey.markers) marker_names.insert(m.name);
  std::vector<Setup> setups;
  for (Candidate const& c : candidates.positions) {
    CandidateResult r;
    r.name = c.name;
    r.xyz_m = c.xyz_m;
    for (std::string const& p : visible_points(survey, c)) {
      (marker_names.count(p) > 0 ? r.markers_seen : r.targets_seen).push_back(p);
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
  // Ranked by the worst sd after it (Eq. M56a, exact); the few within rounding of the smallest
  // are planned whole, for the tie-breaking figures (the worst mdb_effect, the uncontrolled).
  std::unordered_set<std::string_view> const seen(out.candidates[best].markers_seen.begin(),
                                                  out.candidates[best].markers_seen.end());
  std::vector<std::string> hidden;
  for (Marker const& m : survey.markers) {
    if (seen.count(m.name) == 0) hidden.push_back(m.name);
  }
  std::optional<Gain> marker;
  auto plan_with = [&](std::string const& name) {
    Setup with = b;
    with.pointings.push_back(planning_row(name, false, b.where));
    PlannedQuality const q = planned(survey, {with});
    if (!marker || better(q, marker->after)) marker = Gain{"one more marker", name, q};
  };
  std::vector<double> worst;
  if (!hidden.empty()) {
    Survey alone = survey;
    alone.stations = {b};
    alone.candidates.reset();
    Result const base = plan_survey(std::move(alone));
    if (base.usable()) worst = worst_sd_with_each(base, hidden);
  }
  if (worst.size() != hidden.size()) {
    for (std::string const& name : hidden) plan_with(name);
  } else if (!hidden.empty()) {
    std::vector<std::size_t> order(hidden.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t x, std::size_t y) { return worst[x] < worst[y]; });
    // A tie: within the update's rounding of the smallest (it agrees with a whole plan to ~1e-12).
    constexpr double kTie = 1e-9;
    // At most this many tied markers are planned whole; ties beyond them keep the file's order.
    constexpr std::size_t kMaxPlannedTies = 8;
    for (std::size_t i = 0; i < order.size() && i < kMaxPlannedTies; ++i) {
      if (worst[order[i]] > worst[order.front()] * (1.0 + kTie)) break;
      plan_with(hidden[order[i]]);
    }
  }
  if (marker) out.gains.push_back(*marker);
  return out;
}

}  // namespace leverarm
