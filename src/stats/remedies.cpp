#include "leverarm/stats/remedies.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "leverarm/core/angle.hpp"

namespace leverarm::stats {

namespace {

// A sight line pair crossing at less than this (or within it of 180°) fixes the point along the
// line only by the distances: the usual bound for a well-conditioned intersection.
constexpr double kPoorCrossing_deg = 30.0;

// The point alone, stations held (Eq. M53): N_p = Σ J_pᵀ J_p / σ² over its observations.
struct Local {
  std::vector<Eigen::RowVector3d> J;  // per observation, ∂f/∂p
  std::vector<double> sigma;
  [[nodiscard]] Eigen::Matrix3d normal() const {
    Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < J.size(); ++k) N += J[k].transpose() * J[k] / (sigma[k] * sigma[k]);
    return N;
  }
  // The smallest redundancy of the first `count` observations and the largest sd of the point;
  // empty when N_p is singular.
  [[nodiscard]] std::optional<std::pair<double, double>> quality(std::size_t count) const {
    Eigen::Matrix3d const N = normal();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> const eig(N);
    if (eig.eigenvalues()[0] <= 1e-12 * eig.eigenvalues()[2]) return std::nullopt;
    Eigen::Matrix3d const Q = N.inverse();
    double r_min = 1.0;
    for (std::size_t k = 0; k < count; ++k)
      r_min = std::min(r_min, 1.0 - (J[k] * Q * J[k].transpose())(0, 0) / (sigma[k] * sigma[k]));
    return std::pair{std::max(r_min, 0.0), std::sqrt(1.0 / eig.eigenvalues()[0])};
  }
};

}  // namespace

std::vector<Finding> remedy_findings(model::Network const& network, solve::Adjustment const& adj,
                                     std::vector<ObservationTest> const& tests) {
  std::vector<Finding> out;
  // Per point with a parameter block: its active polar observations, and whether any is poorly
  // controlled or uncontrolled.
  std::map<std::size_t, std::vector<std::size_t>> of_point;
  std::map<std::size_t, std::vector<std::size_t>> weak;
  for (std::size_t i = 0; i < network.observations().size(); ++i) {
    auto const& o = network.observations()[i];
    if (!o.polar() || adj.weight[static_cast<Eigen::Index>(i)] <= 0.0) continue;
    if (!network.points()[o.point].parameter_block) continue;
    of_point[o.point].push_back(i);
    if (tests[i].control == Control::poorly_controlled || tests[i].control == Control::uncontrolled)
      weak[o.point].push_back(i);
  }
  for (auto const& [p, weak_obs] : weak) {
    std::vector<std::size_t> const& obs = of_point[p];
    Eigen::Vector3d const point = network.point_position(adj.x, p);
    auto J_at = [&](Eigen::VectorXd const& x, std::size_t i) {
      return Eigen::RowVector3d(network.polar_jacobian(x, i)[1].row(0));  // [0] station, [1] point
    };
    Local now;
    for (std::size_t i : obs) {
      now.J.push_back(J_at(adj.x, i));
      now.sigma.push_back(adj.sigma[static_cast<Eigen::Index>(i)]);
    }
    auto const q_now = now.quality(obs.size());
    // The stations that see it, in order, with their observations of it.
    std::map<std::size_t, std::vector<std::size_t>> by_station;
    for (std::size_t i : obs) by_station[network.observations()[i].station].push_back(i);
    // The horizontal crossing angle of the best pair of sight lines.
    double best_crossing_deg = 0.0;
    std::size_t keep = by_station.begin()->first, move = keep;
    for (auto const& [a, ia] : by_station) {
      for (auto const& [b, ib] : by_station) {
        if (b <= a) continue;
        Eigen::Vector2d const da = (network.station_position(adj.x, a) - point).head<2>();
        Eigen::Vector2d const db = (network.station_position(adj.x, b) - point).head<2>();
        double const angle =
            std::acos(std::clamp(da.normalized().dot(db.normalized()), -1.0, 1.0)) * 180.0 / kPi;
        double const crossing = std::min(angle, 180.0 - angle);
        if (crossing > best_crossing_deg) best_crossing_deg = crossing, keep = a, move = b;
      }
    }
    // Candidate remedies, each judged on the point alone (Eq. M53).
    struct Candidate {
      int kind = 0;  // 1 repeat from a station, 2 add a station, 3 move a station, 4 repeat from all
      std::size_t station = 0;
      Eigen::Vector3d where = Eigen::Vector3d::Zero();
      double r_min = 0.0, sd = 0.0;
    };
    std::vector<Candidate> candidates;
    for (auto const& [s, is] : by_station) {  // every pointing from s measured again
      Local again = now;
      for (std::size_t i : is) {
        again.J.push_back(J_at(adj.x, i));
        again.sigma.push_back(adj.sigma[static_cast<Eigen::Index>(i)]);
      }
      if (auto q = again.quality(obs.size()))
        candidates.push_back({1, s, Eigen::Vector3d::Zero(), q->first, q->second});
    }
    if (by_station.size() > 1) {  // every pointing to it measured again, from every station
      Local again = now;
      for (std::size_t k = 0; k < obs.size(); ++k) {
        again.J.push_back(now.J[k]);
        again.sigma.push_back(now.sigma[k]);
      }
      if (auto q = again.quality(obs.size()))
        candidates.push_back({4, by_station.begin()->first, Eigen::Vector3d::Zero(), q->first, q->second});
    }
    bool const one_station = by_station.size() == 1;
    if (one_station || best_crossing_deg < kPoorCrossing_deg) {
      // A station 90° around the point from `keep`, at the distance and height of the one it
      // adds or replaces.
      std::size_t const from = one_station ? by_station.begin()->first : keep;
      std::size_t const placed = one_station ? from : move;
      Eigen::Vector3d const s_from = network.station_position(adj.x, from);
      Eigen::Vector3d const s_placed = network.station_position(adj.x, placed);
      double const reach = (s_placed - point).head<2>().norm();
      Eigen::Vector2d const dir = (s_from - point).head<2>().normalized();
      for (double turn : {1.0, -1.0}) {
        Eigen::Vector3d where(point.x() - turn * dir.y() * reach, point.y() + turn * dir.x() * reach,
                              s_placed.z());
        Eigen::VectorXd x = adj.x;
        x.segment<3>(static_cast<Eigen::Index>(network.stations()[placed].parameter)) = where;
        Local next;
        for (std::size_t k = 0; k < obs.size(); ++k) {
          bool const replaced = !one_station && network.observations()[obs[k]].station == placed;
          next.J.push_back(replaced ? J_at(x, obs[k]) : now.J[k]);
          next.sigma.push_back(now.sigma[k]);
        }
        if (one_station) {
          for (std::size_t i : by_station.begin()->second) {
            next.J.push_back(J_at(x, i));
            next.sigma.push_back(adj.sigma[static_cast<Eigen::Index>(i)]);
          }
        }
        if (auto q = next.quality(obs.size()))
          candidates.push_back({one_station ? 2 : 3, placed, where, q->first, q->second});
      }
    }
    if (candidates.empty()) continue;
    // Of the remedies that make its observations controlled, the one that fixes the point best;
    // a repeat (cheaper) unless new geometry lowers the sd by more than a fifth.
    constexpr double kBetterSd = 0.8;
    double const r_now = q_now ? q_now->first : 0.0;
    Candidate best;
    bool have = false;
    for (auto const& c : candidates) {
      if (c.r_min < kPoorlyControlled || c.r_min <= r_now) continue;
      bool const repeat = c.kind == 1 || c.kind == 4, best_repeat = best.kind == 1 || best.kind == 4;
      bool better = !have;
      // Between repeats, from one station before from all (cheaper); then the better controlled.
      if (have && repeat && best_repeat) better = c.kind != best.kind ? c.kind == 1 : c.r_min > best.r_min;
      if (have && !repeat && !best_repeat) better = c.sd < best.sd;
      if (have && repeat && !best_repeat) better = best.sd > kBetterSd * c.sd;  // geometry must earn it
      if (have && !repeat && best_repeat) better = c.sd < kBetterSd * best.sd;
      if (better) best = c, have = true;
    }
    if (!have) continue;  // nothing here helps: say nothing
    Finding f;
    f.kind = FindingKind::poor_geometry;
    f.subject = Finding::Subject::point;
    f.index = p;
    f.observations = weak_obs;
    f.values = {{"remedy", static_cast<double>(best.kind)},
                {"station", static_cast<double>(best.station)},
                {"stations_seeing", static_cast<double>(by_station.size())},
                {"crossing_deg", best_crossing_deg},
                {"r_min_now", r_now},
                {"r_min_new", best.r_min},
                {"sd_now_m", q_now ? q_now->second : 0.0},
                {"sd_new_m", best.sd}};
    if (best.kind == 2 || best.kind == 3) {
      f.values.emplace_back("x_m", best.where.x());
      f.values.emplace_back("y_m", best.where.y());
      f.values.emplace_back("z_m", best.where.z());
    }
    out.push_back(std::move(f));
  }
  // Markers with the same remedy are one finding: the lever arms care about the targets, and a
  // dozen identical sentences hide them.
  std::vector<Finding> merged;
  for (Finding& f : out) {
    if (network.points()[f.index].role == model::Point::Role::target) {
      merged.push_back(std::move(f));
      continue;
    }
    auto same = std::find_if(merged.begin(), merged.end(), [&](Finding const& g) {
      return g.subject == Finding::Subject::more_points && g.value("remedy") == f.value("remedy") &&
             g.value("station") == f.value("station") &&
             (f.value("remedy") == 1.0 || f.value("remedy") == 4.0);
    });
    if (same == merged.end()) {
      f.subject = Finding::Subject::more_points;  // `index`: how many markers
      f.index = 1;
      f.values.emplace_back("first_point",
                            static_cast<double>(network.observations()[f.observations.front()].point));
      merged.push_back(std::move(f));
      continue;
    }
    ++same->index;
    same->observations.insert(same->observations.end(), f.observations.begin(), f.observations.end());
    for (auto& [key, value] : same->values) {
      if (key == "r_min_now") value = std::min(value, *f.value("r_min_now"));
      if (key == "r_min_new") value = std::min(value, *f.value("r_min_new"));
      if (key == "sd_now_m") value = std::max(value, *f.value("sd_now_m"));
      if (key == "sd_new_m") value = std::max(value, *f.value("sd_new_m"));
    }
  }
  return merged;
}

}  // namespace leverarm::stats
