// Remedies for poorly controlled points (Eq. M53): what to measure again, or where to add or move
// a station, judged on the point alone.
#include "leverarm/stats/remedies.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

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

// A remedy judged on the point alone.
struct Candidate {
  int kind = 0;  // 1 repeat from a station, 2 add a station, 3 move a station, 4 repeat from all
  std::size_t station = 0;
  Eigen::Vector3d where = Eigen::Vector3d::Zero();
  double r_min = 0.0, sd = 0.0;
  [[nodiscard]] bool repeat() const { return kind == 1 || kind == 4; }
};

// A point with weakly controlled observations, and the remedies that could control them (Eq. M53).
class PointRemedies {
 public:
  PointRemedies(model::Network const& network, solve::Adjustment const& adj, std::size_t p,
                std::vector<std::size_t> const& obs)
      : net_(network), adj_(adj), p_(p), obs_(obs), point_(network.point_position(adj.x, p)) {
    for (std::size_t i : obs) {
      now_.J.push_back(J_at(adj.x, i));
      now_.sigma.push_back(adj.sigma[static_cast<Eigen::Index>(i)]);
      by_station_[net_.observations()[i].station].push_back(i);
    }
    q_now_ = now_.quality(obs.size());
    best_crossing();
  }

  // The finding for the best remedy, if one makes the observations controlled.
  [[nodiscard]] std::optional<Finding> finding(std::vector<std::size_t> const& weak_obs) const {
    std::vector<Candidate> candidates = repeats();
    for (Candidate const& c : relocations()) candidates.push_back(c);
    std::optional<Candidate> const best = choose(candidates);
    if (!best) return std::nullopt;  // nothing here helps: say nothing
    Finding f;
    f.kind = FindingKind::poor_geometry;
    f.subject = Finding::Subject::point;
    f.index = p_;
    f.observations = weak_obs;
    f.values = {{"remedy", static_cast<double>(best->kind)},
                {"station", static_cast<double>(best->station)},
                {"stations_seeing", static_cast<double>(by_station_.size())},
                {"crossing_deg", best_crossing_deg_},
                {"r_min_now", r_now()},
                {"r_min_new", best->r_min},
                {"sd_now_m", q_now_ ? q_now_->second : 0.0},
                {"sd_new_m", best->sd}};
    if (best->kind == 2 || best->kind == 3) {
      f.values.emplace_back("x_m", best->where.x());
      f.values.emplace_back("y_m", best->where.y());
      f.values.emplace_back("z_m", best->where.z());
    }
    return f;
  }

 private:
  [[nodiscard]] Eigen::RowVector3d J_at(Eigen::VectorXd const& x, std::size_t i) const {
    return Eigen::RowVector3d(net_.polar_jacobian(x, i)[1].row(0));  // [0] station, [1] point
  }
  [[nodiscard]] double r_now() const { return q_now_ ? q_now_->first : 0.0; }

  // The horizontal crossing angle of the best pair of sight lines, and that pair.
  void best_crossing() {
    keep_ = move_ = by_station_.begin()->first;
    for (auto const& [a, ia] : by_station_) {
      for (auto const& [b, ib] : by_station_) {
        if (b <= a) continue;
        Eigen::Vector2d const da = (net_.station_position(adj_.x, a) - point_).head<2>();
        Eigen::Vector2d const db = (net_.station_position(adj_.x, b) - point_).head<2>();
        double const angle =
            std::acos(std::clamp(da.normalized().dot(db.normalized()), -1.0, 1.0)) * 180.0 / kPi;
        double const crossing = std::min(angle, 180.0 - angle);
        if (crossing > best_crossing_deg_) best_crossing_deg_ = crossing, keep_ = a, move_ = b;
      }
    }
  }

  // Every pointing from one station measured again; every pointing to it from every station.
  [[nodiscard]] std::vector<Candidate> repeats() const {
    std::vector<Candidate> out;
    for (auto const& [s, is] : by_station_) {
      Local again = now_;
      for (std::size_t i : is) {
        again.J.push_back(J_at(adj_.x, i));
        again.sigma.push_back(adj_.sigma[static_cast<Eigen::Index>(i)]);
      }
      if (auto q = again.quality(obs_.size()))
        out.push_back({1, s, Eigen::Vector3d::Zero(), q->first, q->second});
    }
    if (by_station_.size() > 1) {
      Local again = now_;
      for (std::size_t k = 0; k < obs_.size(); ++k) {
        again.J.push_back(now_.J[k]);
        again.sigma.push_back(now_.sigma[k]);
      }
      if (auto q = again.quality(obs_.size()))
        out.push_back({4, by_station_.begin()->first, Eigen::Vector3d::Zero(), q->first, q->second});
    }
    return out;
  }

  // Seen from one station, or along nearly one line: a station 90° around the point from
  // `keep_`, at the distance and height of the one it adds or replaces, on either side.
  [[nodiscard]] std::vector<Candidate> relocations() const {
    bool const one_station = by_station_.size() == 1;
    if (!one_station && best_crossing_deg_ >= kPoorCrossing_deg) return {};
    std::size_t const from = one_station ? by_station_.begin()->first : keep_;
    std::size_t const placed = one_station ? from : move_;
    Eigen::Vector3d const s_from = net_.station_position(adj_.x, from);
    Eigen::Vector3d const s_placed = net_.station_position(adj_.x, placed);
    double const reach = (s_placed - point_).head<2>().norm();
    Eigen::Vector2d const dir = (s_from - point_).head<2>().normalized();
    std::vector<Candidate> out;
    for (double turn : {1.0, -1.0}) {
      Eigen::Vector3d where(point_.x() - turn * dir.y() * reach, point_.y() + turn * dir.x() * reach,
                            s_placed.z());
      Eigen::VectorXd x = adj_.x;
      x.segment<3>(static_cast<Eigen::Index>(net_.stations()[placed].parameter)) = where;
      Local next;
      for (std::size_t k = 0; k < obs_.size(); ++k) {
        bool const replaced = !one_station && net_.observations()[obs_[k]].station == placed;
        next.J.push_back(replaced ? J_at(x, obs_[k]) : now_.J[k]);
        next.sigma.push_back(now_.sigma[k]);
      }
      if (one_station) {
        for (std::size_t i : by_station_.begin()->second) {
          next.J.push_back(J_at(x, i));
          next.sigma.push_back(adj_.sigma[static_cast<Eigen::Index>(i)]);
        }
      }
      if (auto q = next.quality(obs_.size()))
        out.push_back({one_station ? 2 : 3, placed, where, q->first, q->second});
    }
    return out;
  }

  // Of the remedies that make its observations controlled, the one that fixes the point best; a
  // repeat (cheaper) unless new geometry lowers the sd by more than a fifth.
  [[nodiscard]] std::optional<Candidate> choose(std::vector<Candidate> const& candidates) const {
    constexpr double kBetterSd = 0.8;
    std::optional<Candidate> best;
    for (auto const& c : candidates) {
      if (c.r_min < kPoorlyControlled || c.r_min <= r_now()) continue;
      bool better = !best;
      if (best) {
        // Between repeats, from one station before from all (cheaper); then the better controlled.
        if (c.repeat() && best->repeat()) better = c.kind != best->kind ? c.kind == 1 : c.r_min > best->r_min;
        if (!c.repeat() && !best->repeat()) better = c.sd < best->sd;
        if (c.repeat() && !best->repeat()) better = best->sd > kBetterSd * c.sd;  // geometry must earn it
        if (!c.repeat() && best->repeat()) better = c.sd < kBetterSd * best->sd;
      }
      if (better) best = c;
    }
    return best;
  }

  model::Network const& net_;
  solve::Adjustment const& adj_;
  std::size_t p_;
  std::vector<std::size_t> const& obs_;
  Eigen::Vector3d point_;
  Local now_;
  std::optional<std::pair<double, double>> q_now_;
  std::map<std::size_t, std::vector<std::size_t>> by_station_;  // the stations that see it, in order
  double best_crossing_deg_ = 0.0;
  std::size_t keep_ = 0, move_ = 0;
};

// Markers with the same remedy are one finding: the lever arms care about the targets, and a
// dozen identical sentences hide them.
std::vector<Finding> merge_markers(model::Network const& network, std::vector<Finding> out) {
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

}  // namespace

std::vector<Finding> remedy_findings(model::Network const& network, solve::Adjustment const& adj,
                                     std::vector<ObservationTest> const& tests) {
  // Per point with a parameter block: its active polar observations, and those poorly controlled
  // or uncontrolled.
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
  std::vector<Finding> out;
  for (auto const& [p, weak_obs] : weak) {
    if (auto f = PointRemedies(network, adj, p, of_point[p]).finding(weak_obs)) out.push_back(std::move(*f));
  }
  return merge_markers(network, std::move(out));
}

}  // namespace leverarm::stats
