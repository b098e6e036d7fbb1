// The arithmetic floor of the seed paper's solve: the passes its whole job makes (two cost
// evaluations for the start, five Gauss–Newton iterations, three variance-component
// reweightings, the tests' and the diagnosis' cofactors), written for its 7 unknowns in
// fixed-size arithmetic with no general machinery, no allocation, no findings and no result.
// It is not a second solver (it checks nothing and nothing uses it): it measures how far below
// the job's cost the arithmetic lies (docs/performance.md, "The seed paper's arithmetic floor").
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <array>
#include <cmath>

#include "leverarm/core/angle.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"

namespace {

using namespace leverarm;

constexpr int kUnknowns = 7;  // the station's x, y, z, ω and the reflector's x, y, z
constexpr int kRows = 57;
using Vector = Eigen::Matrix<double, kUnknowns, 1>;
using Matrix = Eigen::Matrix<double, kUnknowns, kUnknowns>;

struct Row {
  model::ObservationKind kind;
  Eigen::Vector3d marker;  // a fixed marker's coordinates; unused for the reflector
  bool to_target;
  double value, sigma_base, centering_m;
};

struct Pass {
  std::array<double, kRows> v{}, sigma{};
  std::array<Vector, kRows> a{};
};

// f(x) − l, σ and (with_jacobian) the rows of A: what Network::compute_into computes (M4–M11).
void evaluate(std::array<Row, kRows> const& rows, Vector const& x, bool with_jacobian, Pass& out) {
  Eigen::Vector3d const s = x.head<3>();
  for (int i = 0; i < kRows; ++i) {
    Row const& r = rows[static_cast<std::size_t>(i)];
    Eigen::Vector3d const d = (r.to_target ? Eigen::Vector3d(x.tail<3>()) : r.marker) - s;
    double const h2 = d.x() * d.x() + d.y() * d.y();
    double const d2 = h2 + d.z() * d.z();
    Eigen::RowVector3d g;
    double f = 0.0, var = r.sigma_base * r.sigma_base;
    switch (r.kind) {
      case model::ObservationKind::distance: {
        f = std::sqrt(d2);
        g = d.transpose() / f;
        var += r.centering_m * r.centering_m;
        break;
      }
      case model::ObservationKind::direction: {
        f = wrap_pi(std::atan2(d.y(), d.x()) + x[3] - r.value) + r.value;
        g << -d.y() / h2, d.x() / h2, 0.0;
        var += r.centering_m * r.centering_m / h2;
        break;
      }
      default: {  // zenith
        double const h = std::sqrt(h2);
        f = std::atan2(h, -d.z());
        g << -d.z() * d.x() / (h * d2), -d.z() * d.y() / (h * d2), h / d2;
        var += r.centering_m * r.centering_m / d2;
        break;
      }
    }
    out.v[static_cast<std::size_t>(i)] = f - r.value;
    out.sigma[static_cast<std::size_t>(i)] = std::sqrt(var);
    if (!with_jacobian) continue;
    Vector& a = out.a[static_cast<std::size_t>(i)];
    a.head<3>() = -g.transpose();
    a[3] = r.kind == model::ObservationKind::direction ? 1.0 : 0.0;
    a.tail<3>() = r.to_target ? Eigen::Vector3d(g.transpose()) : Eigen::Vector3d::Zero();
  }
}

// N = AᵀPA, b = −AᵀPv (M17), factorized; returns the step.
Vector step(Pass const& p, std::array<double, kRows> const& weight, Eigen::LLT<Matrix>& llt) {
  Matrix N = Matrix::Zero();
  Vector b = Vector::Zero();
  for (std::size_t i = 0; i < kRows; ++i) {
    Vector const pa = weight[i] * p.a[i];
    N.noalias() += pa * p.a[i].transpose();
    b -= p.v[i] * pa;
  }
  llt.compute(N);
  return llt.solve(b);
}

// r_i = 1 − p_i a_i Q a_iᵀ (M30) for every row, Q = N⁻¹.
double redundancies(Pass const& p, std::array<double, kRows> const& weight, Eigen::LLT<Matrix> const& llt,
                    Matrix& Q, std::array<double, kRows>& r) {
  Q = llt.solve(Matrix::Identity());
  double total = 0.0;
  for (std::size_t i = 0; i < kRows; ++i) {  // a Q aᵀ = |L⁻¹ aᵀ|²
    r[i] = 1.0 - weight[i] * llt.matrixL().solve(p.a[i]).squaredNorm();
    total += r[i];
  }
  return total;
}

void BM_SeedPaperArithmeticFloor(benchmark::State& state) {
  Survey const survey =
      io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/corrected.yaml");
  model::Network const net = model::Network::from_survey(survey);
  if (net.parameter_count() != kUnknowns || net.observations().size() != kRows) {
    state.SkipWithError("the seed paper's problem is not 7 unknowns and 57 observations");
    return;
  }
  std::array<Row, kRows> rows{};
  for (std::size_t i = 0; i < kRows; ++i) {
    model::Observation const& o = net.observations()[i];
    model::Point const& p = net.points()[o.point];
    rows[i] = {o.kind, p.xyz_m, p.parameter.has_value(), o.value, o.sigma_base, o.centering_m};
  }
  Vector const x0 = solve::initial_values(net).x;
  constexpr int kCostPasses = 2, kIterations = 5, kReweightings = 3, kSingles = 24, kChosen = 10;
  Pass pass;
  Vector x_last = x0;
  for (auto _ : state) {
    double cost = 0.0;
    for (int k = 0; k < kCostPasses; ++k) {
      evaluate(rows, x0, false, pass);
      for (std::size_t i = 0; i < kRows; ++i) cost += pass.v[i] * pass.v[i] / (pass.sigma[i] * pass.sigma[i]);
    }
    benchmark::DoNotOptimize(cost);
    Vector x = x0;
    std::array<double, kRows> weight{}, factor{}, r{};
    factor.fill(1.0);
    Eigen::LLT<Matrix> llt;
    Matrix Q;
    for (int k = 0; k < kIterations; ++k) {
      evaluate(rows, x, true, pass);
      for (std::size_t i = 0; i < kRows; ++i) weight[i] = factor[i] / (pass.sigma[i] * pass.sigma[i]);
      x += step(pass, weight, llt);
    }
    x_last = x;
    redundancies(pass, weight, llt, Q, r);     // the tests (M30–M32)
    for (int k = 0; k < kReweightings; ++k) {  // Förstner's iteration (M46), three groups
      for (int g = 0; g < 3; ++g) {
        double vtpv = 0.0, rg = 0.0;
        for (std::size_t i = static_cast<std::size_t>(g); i < kRows; i += 3) {
          vtpv += weight[i] * pass.v[i] * pass.v[i];
          rg += r[i];
        }
        for (std::size_t i = static_cast<std::size_t>(g); i < kRows; i += 3) factor[i] *= rg / vtpv;
      }
      evaluate(rows, x, true, pass);
      for (std::size_t i = 0; i < kRows; ++i) weight[i] = factor[i] / (pass.sigma[i] * pass.sigma[i]);
      x += step(pass, weight, llt);
      redundancies(pass, weight, llt, Q, r);
    }
    // The diagnosis (M49–M51'): 24 single extensions' Q g, their correlations and a greedy
    // ranking of 10, and the chosen tests' correlations with every w-test.
    std::array<Vector, kSingles> Qg{};
    std::array<double, kSingles> n{}, z{};
    for (std::size_t k = 0; k < kSingles; ++k) {
      Qg[k] = weight[k] * (Q * pass.a[k]);
      n[k] = weight[k] - weight[k] * pass.a[k].dot(Qg[k]);
      z[k] = -weight[k] * pass.v[k] / std::sqrt(n[k]);
    }
    Eigen::Matrix<double, kSingles, kSingles> R;
    for (std::size_t k = 0; k < kSingles; ++k) {
      for (std::size_t l = 0; l < kSingles; ++l)
        R(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(l)) =
            (k == l ? n[k] : -weight[l] * pass.a[l].dot(Qg[k])) / std::sqrt(n[k] * n[l]);
    }
    std::array<bool, kSingles> taken{};
    std::array<double, kSingles> left{};
    left.fill(1.0);
    for (int c = 0; c < kChosen; ++c) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < kSingles; ++k)
        if (!taken[k] && std::abs(z[k]) / std::sqrt(left[k]) > std::abs(z[best]) / std::sqrt(left[best]))
          best = k;
      taken[best] = true;
      for (std::size_t k = 0; k < kSingles; ++k) {
        double const rho = R(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(best));
        left[k] = std::max(left[k] - rho * rho, 1e-12);
      }
      double sum = 0.0;
      for (std::size_t j = 0; j < kRows; ++j) sum += pass.a[j].dot(Qg[best]) * weight[j];
      benchmark::DoNotOptimize(sum);
    }
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(R.data());
  }
  // That it did the job's passes on the job's numbers: its least-squares estimate (before the
  // reweightings) against the job's.
  Result const job = solve_survey(survey);
  state.counters["differs_from_job_m"] = (x_last - Vector(job.adjustment.x)).head<3>().cwiseAbs().maxCoeff();
}
BENCHMARK(BM_SeedPaperArithmeticFloor)->Unit(benchmark::kMicrosecond);

}  // namespace
