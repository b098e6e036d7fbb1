/// @file
/// Diagnosis beyond the single-observation tests (Eqs. M48–M52'): the extensions' tests and
/// correlations, their greedy ranking, the suspects, and the model-error findings.
#include "leverarm/stats/diagnosis.hpp"

#include <algorithm>
#include <cmath>

#include "extension_analysis.hpp"
#include "leverarm/core/error.hpp"

namespace leverarm::stats {

namespace {

// a_j · u: observation j's Jacobian row times a vector over all parameters.
double row_dot(model::Network const& net, model::Linearization const& lin, std::size_t j,
               Eigen::VectorXd const& u) {
  auto const& o = net.observations()[j];
  auto const& block = net.blocks()[o.block];
  auto const r = static_cast<Eigen::Index>(j - block.first_row);
  double sum = 0.0;
  for (int t = 0; t < block.touched; ++t) {
    auto const& pb = net.parameter_blocks()[block.parameter_blocks[static_cast<std::size_t>(t)]];
    auto const& J = lin.J[o.block][static_cast<std::size_t>(t)];
    sum += J.row(r).dot(u.segment(static_cast<Eigen::Index>(pb.offset), pb.dim));
  }
  return sum;
}

// cᵀPQvvPc below this share of cᵀPc: the parameters absorb ∇ (a constant on the distances to a
// point seen from one station only is its range): the residuals carry no trace of it. Rounding
// of gᵀQg is ~1e-12 relative; a real, weak test keeps a percent.
constexpr double kNotEstimable = 1e-8;
// Up to this many touched parameter blocks gᵀQg is summed over their pairs (k² small blocks of Q,
// which the covariance mostly holds); beyond it Q g is formed once. A station's or a target's
// extension touches a handful; one over a whole observation type touches every station.
constexpr std::size_t kPairwiseBlocks = 16;

}  // namespace

ExtensionAnalysis::ExtensionAnalysis(model::Network const& network, solve::Adjustment const& adj,
                                     std::span<std::pair<std::size_t, double> const> extension)
    : network_(&network), adj_(&adj) {
  LEVERARM_ASSERT(adj.summary.usable() && adj.covariance && adj.linearization,
                  "an extension test needs a usable adjustment");
  model::Linearization const& lin = *adj.linearization;
  // g = Σ p_i c_i a_iᵀ, per parameter block (Eq. M49), in the order the blocks are met.
  double cPc = 0.0, cPv = 0.0;
  extension_.reserve(extension.size());
  for (auto const& [i, c] : extension) {
    auto const ii = static_cast<Eigen::Index>(i);
    double const p = adj.weight[ii];
    if (p <= 0.0) continue;
    extension_.emplace_back(i, c);
    cPc += p * c * c;
    cPv += p * c * adj.residual[ii];
    auto const& o = network.observations()[i];
    auto const& block = network.blocks()[o.block];
    auto const r = static_cast<Eigen::Index>(i - block.first_row);
    for (int t = 0; t < block.touched; ++t) {
      std::uint32_t const b = block.parameter_blocks[static_cast<std::size_t>(t)];
      auto it = std::find_if(g_.begin(), g_.end(), [b](auto const& entry) { return entry.first == b; });
      if (it == g_.end()) {
        g_.emplace_back(b, model::BlockVector::Zero(network.parameter_blocks()[b].dim));
        it = g_.end() - 1;
      }
      it->second += p * c * lin.J[o.block][static_cast<std::size_t>(t)].row(r).transpose();
    }
  }
  // gᵀQg from the Q blocks between the touched parameter blocks when they are few; otherwise
  // from Q g (Eq. M21e), one pass over the factor, since pairs that share no observation each cost one
  // (an extension over every station's rows: k² passes).
  double gQg = 0.0;
  if (g_.size() <= kPairwiseBlocks) {
    for (auto const& [a, ga] : g_) {
      for (auto const& [b, gb] : g_) gQg += adj.covariance->quadratic(a, ga, b, gb);
    }
  } else {
    Eigen::VectorXd const& q = Qg();
    for (auto const& [b, gb] : g_) {
      auto const& pb = network.parameter_blocks()[b];
      gQg += gb.dot(q.segment(static_cast<Eigen::Index>(pb.offset), pb.dim));
    }
  }
  n_ = cPc - gQg;  // cᵀPQvvPc, Eq. M49
  if (cPc > 0.0 && n_ > kNotEstimable * cPc) {
    test_.estimable = true;
    test_.estimate = -cPv / n_;
    test_.sd = 1.0 / std::sqrt(n_);
    test_.w = test_.estimate / test_.sd;
  }
}

Eigen::VectorXd const& ExtensionAnalysis::Qg() const {
  if (Qg_.size() != 0 || g_.empty()) return Qg_;
  Qg_ = adj_->covariance->times(std::span(g_.data(), g_.size()));
  return Qg_;
}

double ExtensionAnalysis::shared_cPc(ExtensionAnalysis const& other) const {
  double common = 0.0;
  for (auto const& [i, c] : extension_) {
    for (auto const& [j, d] : other.extension_) {
      if (i == j) common += adj_->weight[static_cast<Eigen::Index>(i)] * c * d;
    }
  }
  return common;
}

double ExtensionAnalysis::correlation_with(ExtensionAnalysis const& other) const {
  if (!test_.estimable || !other.test_.estimable) return 0.0;
  // cᵀPQvvPc' = Σ p_i c_i c'_i − g'ᵀ(Q g)  (Eq. M50)
  Eigen::VectorXd const& q = Qg();
  double gQg = 0.0;
  for (auto const& [b, gb] : other.g_) {
    auto const& pb = network_->parameter_blocks()[b];
    gQg += gb.dot(q.segment(static_cast<Eigen::Index>(pb.offset), pb.dim));
  }
  return (shared_cPc(other) - gQg) / std::sqrt(n_ * other.n_);
}

double ExtensionAnalysis::correlation_with(std::size_t j) const {
  auto const jj = static_cast<Eigen::Index>(j);
  double const p = adj_->weight[jj];
  if (!test_.estimable || p <= 0.0) return 0.0;
  // r_j = 1 − p_j a_j Q a_jᵀ (Eq. M30), unclamped: rounding may take it below 0.
  double const pr = p * (1.0 - p * adj_->covariance->observation(*adj_->linearization, j));  // p_j r_j
  if (pr <= 0.0) return 0.0;
  double c = 0.0;
  for (auto const& [i, ci] : extension_) {
    if (i == j) c += ci;
  }
  double const a_Qg = row_dot(*network_, *adj_->linearization, j, Qg());
  return (p * c - p * a_Qg) / std::sqrt(n_ * pr);  // Eq. M50
}

Eigen::MatrixXd correlation_matrix(std::vector<ExtensionAnalysis const*> const& pool) {
  auto const m = static_cast<Eigen::Index>(pool.size());
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m);
  if (m == 0) return R;
  model::Network const& network = *pool.front()->network_;
  // Q G: the tests' Q·g side by side (u × m); a test that is not estimable keeps a zero column.
  // Row-major: a row of g_l's blocks meets every k in one contiguous run.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> QG =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(network.parameter_count()), m);
  for (Eigen::Index k = 0; k < m; ++k) {
    if (pool[static_cast<std::size_t>(k)]->test_.estimable)
      QG.col(k) = pool[static_cast<std::size_t>(k)]->Qg();
  }
  // cᵀPc' for every pair, from the observations that more than one extension names (found by
  // sorting: single observations share none).
  struct Entry {
    std::size_t observation;
    Eigen::Index k;
    double c;
  };
  std::vector<Entry> entries;
  for (Eigen::Index k = 0; k < m; ++k) {
    for (auto const& [i, c] : pool[static_cast<std::size_t>(k)]->extension_) entries.push_back({i, k, c});
  }
  std::sort(entries.begin(), entries.end(),
            [](Entry const& a, Entry const& b) { return a.observation < b.observation; });
  // The pairs' cᵀPc' in R's upper triangle (R(k, l), k < l) until R is formed: zero for single
  // observations, so no m × m array of them.
  Eigen::VectorXd const& weight = pool.front()->adj_->weight;
  bool any_shared = false;
  for (std::size_t first = 0, last = 0; first < entries.size(); first = last) {
    while (last < entries.size() && entries[last].observation == entries[first].observation) ++last;
    double const p = weight[static_cast<Eigen::Index>(entries[first].observation)];
    for (std::size_t a = first; a < last; ++a) {
      for (std::size_t b = first; b < last; ++b) {
        Eigen::Index const k = entries[a].k, l = entries[b].k;
        if (k >= l) continue;
        R(k, l) += p * entries[a].c * entries[b].c;
        any_shared = true;
      }
    }
  }
  auto shared = [&](Eigen::Index k, Eigen::Index l) { return any_shared ? R(k, l) : 0.0; };
  Eigen::RowVectorXd gQG(m);
  for (Eigen::Index l = 1; l < m; ++l) {
    ExtensionAnalysis const& b = *pool[static_cast<std::size_t>(l)];
    if (!b.test_.estimable) {
      R.col(l).head(l).setZero();  // any cᵀPc' held there
      continue;
    }
    // g_lᵀ Q g_k for the k before l, over the blocks g_l touches.
    gQG.head(l).setZero();
    for (auto const& [blk, gb] : b.g_) {
      auto const offset = static_cast<Eigen::Index>(network.parameter_blocks()[blk].offset);
      for (Eigen::Index r = 0; r < gb.size(); ++r) {
        double const* const row = QG.row(offset + r).data();
        for (Eigen::Index k = 0; k < l; ++k) gQG[k] += gb[r] * row[k];
      }
    }
    for (Eigen::Index k = 0; k < l; ++k) {
      ExtensionAnalysis const& a = *pool[static_cast<std::size_t>(k)];
      if (!a.test_.estimable) {
        R(k, l) = 0.0;
        continue;
      }
      R(k, l) = R(l, k) = (shared(k, l) - gQG[k]) / std::sqrt(a.n_ * b.n_);  // Eq. M50
    }
  }
  return R;
}

Eigen::MatrixXd observation_correlations(std::vector<ExtensionAnalysis const*> const& analyses,
                                         Eigen::Ref<Eigen::VectorXd const> const& redundancy) {
  if (analyses.empty()) return {};
  model::Network const& network = *analyses.front()->network_;
  solve::Adjustment const& adj = *analyses.front()->adj_;
  auto const n = static_cast<Eigen::Index>(network.observations().size());
  auto const m = static_cast<Eigen::Index>(analyses.size());
  Eigen::MatrixXd QG = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(network.parameter_count()), m);
  for (Eigen::Index k = 0; k < m; ++k) {
    if (analyses[static_cast<std::size_t>(k)]->test_.estimable)
      QG.col(k) = analyses[static_cast<std::size_t>(k)]->Qg();
  }
  // A·(Q G), turned into the correlations in place: one n × m array at the survey's size.
  Eigen::MatrixXd rho = network.jacobian_times(*adj.linearization, QG);
  for (Eigen::Index k = 0; k < m; ++k) {
    ExtensionAnalysis const& a = *analyses[static_cast<std::size_t>(k)];
    auto column = rho.col(k);
    if (!a.test_.estimable) {
      column.setZero();
      continue;
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      double const p = adj.weight[j];
      double const pr = p * redundancy[j];  // p_j r_j
      column[j] = p > 0.0 && pr > 0.0 ? -p * column[j] / std::sqrt(a.n_ * pr) : 0.0;
    }
    for (auto const& [i, c] : a.extension_) {  // + p_j c_j on the extension's own rows
      auto const j = static_cast<Eigen::Index>(i);
      double const p = adj.weight[j];
      double const pr = p * redundancy[j];
      if (p > 0.0 && pr > 0.0) column[j] += p * c / std::sqrt(a.n_ * pr);  // Eq. M50
    }
  }
  return rho;
}

namespace {

// The suspect observation i, with rho its test's correlations with every w-test.
Suspect suspect_of(ExtensionAnalysis const& one, Eigen::Ref<Eigen::VectorXd const> const& rho,
                   std::vector<ObservationTest> const& tests, std::size_t i) {
  Suspect s;
  s.observation = i;
  s.w = tests[i].w.value_or(0.0);
  s.estimate = one.test().estimate;
  s.estimate_sd = one.test().sd;
  std::vector<std::pair<double, std::size_t>> close;
  for (std::size_t j = 0; j < tests.size(); ++j) {
    if (j == i || !tests[j].w || tests[j].control == Control::excluded) continue;
    double const r = std::abs(rho[static_cast<Eigen::Index>(j)]);
    if (r >= kConfounded) close.emplace_back(r, j);
  }
  std::sort(close.begin(), close.end(), [](auto const& a, auto const& b) { return a.first > b.first; });
  for (auto const& [r, j] : close) s.confounded_with.push_back(j);
  return s;
}

Eigen::VectorXd redundancies(std::vector<ObservationTest> const& tests) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(tests.size()));
  for (std::size_t j = 0; j < tests.size(); ++j) r[static_cast<Eigen::Index>(j)] = tests[j].redundancy;
  return r;
}

}  // namespace

Suspect suspect(model::Network const& network, solve::Adjustment const& adj,
                std::vector<ObservationTest> const& tests, std::size_t i) {
  std::pair<std::size_t, double> const single{i, 1.0};
  ExtensionAnalysis const one(network, adj, std::span(&single, 1));
  return suspect_of(one, observation_correlations({&one}, redundancies(tests)).col(0), tests, i);
}

std::vector<Chosen> rank_extensions(std::vector<ExtensionAnalysis const*> const& pool, double critical,
                                    std::size_t limit) {
  auto const m = static_cast<Eigen::Index>(pool.size());
  std::vector<Chosen> out;
  if (m == 0) return out;
  Eigen::VectorXd z(m);  // the tests' w
  for (Eigen::Index k = 0; k < m; ++k) {
    auto const& a = *pool[static_cast<std::size_t>(k)];
    z[k] = a.test().estimable ? a.test().w : 0.0;
  }
  Eigen::MatrixXd const R = correlation_matrix(pool);
  // Below this share of its variance left, a test is a combination of the chosen ones: it cannot
  // say anything of its own.
  constexpr double kLeftOver = 1e-6;
  // Eq. M51' with R_SS = L Lᵀ grown one chosen test at a time: per candidate k, y_k = L⁻¹ r_kS
  // and its variance left 1 − |y_k|²; u = L⁻¹ z_S. Then r_kSᵀ R_SS⁻¹ z_S = y_kᵀ u, and a step
  // costs one new entry per candidate instead of a factorization and a solve each.
  // Row-major: each candidate's y_k is read whole at every step.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Y =
      Eigen::MatrixXd::Zero(m, std::min(static_cast<Eigen::Index>(limit), m));
  Eigen::VectorXd left = Eigen::VectorXd::Ones(m), u(Y.cols());
  Eigen::VectorXd yu = Eigen::VectorXd::Zero(m);  // y_kᵀ u, kept up to date as both grow
  std::vector<bool> taken(static_cast<std::size_t>(m), false);
  while (out.size() < limit) {
    auto const s = static_cast<Eigen::Index>(out.size());
    Eigen::Index best = -1;
    double best_w = 0.0;
    for (Eigen::Index k = 0; k < m; ++k) {
      if (taken[static_cast<std::size_t>(k)] || !pool[static_cast<std::size_t>(k)]->test().estimable)
        continue;
      if (left[k] < kLeftOver) continue;
      // Eq. M51': w(k | S) = (z_k − r_kSᵀ R_SS⁻¹ z_S) / sqrt(1 − r_kSᵀ R_SS⁻¹ r_kS).
      double const w = (z[k] - yu[k]) / std::sqrt(left[k]);
      if (std::abs(w) > std::abs(best_w)) best = k, best_w = w;
    }
    if (best < 0 || std::abs(best_w) <= critical) break;
    Chosen c;
    c.index = static_cast<std::size_t>(best);
    c.test.estimable = true;
    c.test.w = best_w;
    c.test.sd = pool[c.index]->test().sd / std::sqrt(left[best]);
    c.test.estimate = best_w * c.test.sd;
    out.push_back(c);
    taken[c.index] = true;
    if (s + 1 >= Y.cols()) continue;  // the last one: nothing more is chosen
    // L's new row [y_bᵀ, d], d = sqrt(left_b); each candidate's new entry of y_k.
    double const d = std::sqrt(left[best]);
    u[s] = (z[best] - yu[best]) / d;
    double const* const y_best = Y.row(best).data();
    for (Eigen::Index k = 0; k < m; ++k) {
      if (taken[static_cast<std::size_t>(k)]) continue;
      double* const y_k = Y.row(k).data();
      double dot = 0.0;  // a plain loop: s is at most `limit`, below Eigen's cost of a dot
      for (Eigen::Index j = 0; j < s; ++j) dot += y_k[j] * y_best[j];
      y_k[s] = (R(k, best) - dot) / d;
      left[k] -= y_k[s] * y_k[s];
      yu[k] += y_k[s] * u[s];
    }
  }
  return out;
}

SingleExtensions::SingleExtensions(model::Network const& network, solve::Adjustment const& adj)
    : network_(&network), adj_(&adj), made_(std::make_unique<Made>()) {}
SingleExtensions::SingleExtensions(SingleExtensions&&) noexcept = default;
SingleExtensions& SingleExtensions::operator=(SingleExtensions&&) noexcept = default;
SingleExtensions::~SingleExtensions() = default;

ExtensionAnalysis const& SingleExtensions::of(std::size_t i) {
  auto it = made_->extensions.find(i);
  if (it == made_->extensions.end()) {
    std::pair<std::size_t, double> const single{i, 1.0};
    it = made_->extensions.try_emplace(i, *network_, *adj_, std::span(&single, 1)).first;
  }
  return it->second;
}

std::vector<Chosen> const& SingleExtensions::ranking(std::vector<std::size_t> const& observations,
                                                     double critical, std::size_t limit) {
  auto& ranked = made_->ranked;
  if (ranked && ranked->observations == observations && ranked->critical == critical &&
      ranked->limit == limit)
    return ranked->chosen;
  std::vector<ExtensionAnalysis const*> pool;
  pool.reserve(observations.size());
  for (std::size_t i : observations) pool.push_back(&of(i));
  ranked = Made::Ranking{observations, critical, limit, rank_extensions(pool, critical, limit)};
  return ranked->chosen;
}

std::vector<Suspect> rank_suspects(SingleExtensions& singles, std::vector<ObservationTest> const& tests,
                                   std::vector<std::size_t> const& candidates, double critical,
                                   std::size_t limit) {
  std::vector<Chosen> const& chosen = singles.ranking(candidates, critical, limit);
  std::vector<ExtensionAnalysis const*> analyses;
  analyses.reserve(chosen.size());
  for (Chosen const& c : chosen) analyses.push_back(&singles.of(candidates[c.index]));
  Eigen::MatrixXd const rho = observation_correlations(analyses, redundancies(tests));
  std::vector<Suspect> out;
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    Chosen const& c = chosen[k];
    Suspect s = suspect_of(*analyses[k], rho.col(static_cast<Eigen::Index>(k)), tests, candidates[c.index]);
    s.w = -c.test.w;  // the w-test's sense: adjusted minus observed
    s.estimate = c.test.estimate;
    s.estimate_sd = c.test.sd;
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

// Per point, its active distances as one extension (a constant on all of them, Eq. M52), listed
// for the points with two distances or more.
struct PointDistances {
  std::vector<int> count;
  std::vector<Extension> distances;
};

PointDistances point_distances(model::Network const& network, solve::Adjustment const& adj) {
  auto active_distance = [&](std::size_t i) {
    return network.observations()[i].kind == model::ObservationKind::distance &&
           adj.weight[static_cast<Eigen::Index>(i)] > 0.0;
  };
  // Counted first: only a point with two distances or more gets its list (a marker seen once,
  // most of a survey's points, would be an allocation for nothing).
  PointDistances out;
  out.count.assign(network.points().size(), 0);
  for (std::size_t i = 0; i < network.observations().size(); ++i) {
    if (active_distance(i)) ++out.count[network.observations()[i].point];
  }
  out.distances.resize(network.points().size());
  for (std::size_t i = 0; i < network.observations().size(); ++i) {
    std::size_t const p = network.observations()[i].point;
    if (active_distance(i) && out.count[p] >= 2) out.distances[p].emplace_back(i, 1.0);
  }
  return out;
}

// The flagged single observations, largest |w| first, at most `limit`.
std::vector<std::size_t> flagged_singles(std::vector<ObservationTest> const& tests, std::size_t limit) {
  std::vector<std::pair<double, std::size_t>> flagged;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    if (tests[i].outlier && tests[i].w && tests[i].control != Control::excluded)
      flagged.emplace_back(std::abs(*tests[i].w), i);
  }
  std::sort(flagged.begin(), flagged.end(), [](auto const& a, auto const& b) { return a.first > b.first; });
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < std::min(limit, flagged.size()); ++k) out.push_back(flagged[k].second);
  return out;
}

// The finding `prism_constant` of point p's distances, chosen as `c` (Eq. M52).
Finding prism_constant(std::size_t p, Extension const& distances, std::vector<ObservationTest> const& tests,
                       Chosen const& c) {
  double largest_single = 0.0;
  for (auto const& [i, unused] : distances)
    largest_single = std::max(largest_single, std::abs(tests[i].w.value_or(0.0)));
  Finding f;
  f.kind = FindingKind::prism_constant;
  f.subject = Finding::Subject::point;
  f.index = p;
  for (auto const& [i, unused] : distances) f.observations.push_back(i);
  f.values = {{"estimate_m", c.test.estimate},
              {"sd_m", c.test.sd},
              {"w", c.test.w},
              {"distances", static_cast<double>(distances.size())},
              {"largest_single_w", largest_single},
              // Tested at the w-tests' critical value, and as often (Eq. M36b).
              {"chance", chance_of_largest(c.test.w, tested_count(tests))}};
  return f;
}

// Eq. M52': a chosen tilt observation l that fits as −l. A sign error is the blunder ∇ = 2l.
std::optional<Finding> tilt_sign(model::Observation const& o, std::size_t i, Chosen const& c,
                                 double critical) {
  if (o.kind != model::ObservationKind::tilt) return std::nullopt;
  double const sign_error = 2.0 * o.value;
  bool const fits_flipped = std::abs(c.test.estimate - sign_error) <= critical * c.test.sd;
  bool const distinguishable = std::abs(sign_error) > critical * c.test.sd;
  if (!fits_flipped || !distinguishable) return std::nullopt;
  Finding f;
  f.kind = FindingKind::tilt_sign;
  f.subject = Finding::Subject::tilt;
  f.components = {o.axis};
  f.observations = {i};
  f.values = {{"observed_rad", o.value},
              {"markers_rad", o.value - c.test.estimate},
              {"sd_rad", c.test.sd},
              {"w", c.test.w}};
  return f;
}

}  // namespace

std::vector<Finding> model_error_findings(SingleExtensions& singles,
                                          std::vector<ObservationTest> const& tests, double critical) {
  model::Network const& network = singles.network();
  solve::Adjustment const& adj = singles.adjustment();
  // The pool: one constant on every distance to a point that passes its own test (Eq. M52), and
  // the flagged single observations it competes with.
  PointDistances const points = point_distances(network, adj);
  std::vector<ExtensionAnalysis> constants;          // the pool's distance constants, before the singles
  std::vector<std::optional<std::size_t>> point_of;  // per pool entry: the point, or none (single)
  std::vector<std::size_t> single_of;
  for (std::size_t p = 0; p < points.distances.size(); ++p) {
    if (points.count[p] < 2) continue;  // one distance: its own w-test says it all
    ExtensionAnalysis a(network, adj, points.distances[p]);
    if (!a.test().estimable || std::abs(a.test().w) <= critical) continue;
    constants.push_back(std::move(a));
    point_of.emplace_back(p);
    single_of.push_back(0);
  }
  constexpr std::size_t kSingles = 50;  // the cost grows with the pool's square
  std::vector<std::size_t> const singles_pooled = flagged_singles(tests, kSingles);
  for (std::size_t i : singles_pooled) {
    point_of.emplace_back(std::nullopt);
    single_of.push_back(i);
  }
  std::vector<Finding> out;
  if (constants.empty() && singles_pooled.empty()) return out;
  constexpr std::size_t kExplanations = 10;
  std::vector<Chosen> mixed;
  if (!constants.empty()) {
    std::vector<ExtensionAnalysis const*> pool;
    pool.reserve(constants.size() + singles_pooled.size());
    for (ExtensionAnalysis const& a : constants) pool.push_back(&a);
    for (std::size_t i : singles_pooled) pool.push_back(&singles.of(i));
    mixed = rank_extensions(pool, critical, kExplanations);
  }
  // Without a constant the pool is the flagged singles alone, as the suspects' ranking has it.
  for (Chosen const& c :
       constants.empty() ? singles.ranking(singles_pooled, critical, kExplanations) : mixed) {
    if (auto const p = point_of[c.index]) {
      out.push_back(prism_constant(*p, points.distances[*p], tests, c));
      continue;
    }
    std::size_t const i = single_of[c.index];
    if (auto f = tilt_sign(network.observations()[i], i, c, critical)) out.push_back(std::move(*f));
  }
  return out;
}

}  // namespace leverarm::stats
