#include "leverarm/solve/adjustment.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

namespace leverarm::solve {

char const* name(Termination termination) {
  switch (termination) {
    case Termination::converged:
      return "converged";
    case Termination::max_iterations:
      return "not converged";
    case Termination::rank_deficient:
      return "rank deficient";
    case Termination::diverged:
      return "diverged";
  }
  return "?";
}

namespace {

// Levenberg–Marquardt schedule: λ starts small relative to the unit diagonal of the scaled normal
// matrix, grows tenfold per rejected step, and a step is given up once λ makes it negligible.
constexpr double kInitialDamping = 1e-4;
constexpr double kMaxDamping = 1e10;
// Shortest fraction of the Gauss–Newton step tried before damping (six halvings).
constexpr double kMinStepFraction = 1.0 / 64.0;
// A step is accepted when it does not raise the cost beyond rounding: cost·(1 + 1e-12) is ~1e4 ulp.
constexpr double kCostRoundingSlack = 1e-12;
// A null-space direction (unit vector) involves a parameter when its component exceeds this; a
// component of 0.1 carries 1 % of the direction's squared length.
constexpr double kNullComponent = 0.1;

struct Normal {
  Eigen::MatrixXd N_scaled;  // D·N·D, unit diagonal
  Eigen::VectorXd n_scaled;  // D·Aᵀ P (−v)
  Eigen::VectorXd scale;     // D = diag(N)^(−1/2); 0 for a parameter no observation touches
};

// Eq. M17–M18 with Jacobi scaling.
Normal normal_equations(model::Linearization const& lin, Eigen::VectorXd const& weight,
                        Eigen::VectorXd const& v) {
  Eigen::VectorXd const root_w = weight.cwiseSqrt();
  Eigen::MatrixXd const A_w = root_w.asDiagonal() * lin.J;
  Eigen::VectorXd const b_w = -(root_w.cwiseProduct(v));
  Eigen::MatrixXd const N = A_w.transpose() * A_w;
  Normal out;
  out.scale = N.diagonal().unaryExpr([](double d) { return d > 0.0 ? 1.0 / std::sqrt(d) : 0.0; });
  out.N_scaled = out.scale.asDiagonal() * N * out.scale.asDiagonal();
  for (Eigen::Index j = 0; j < N.rows(); ++j) {
    if (out.scale[j] == 0.0) out.N_scaled(j, j) = 0.0;
  }
  out.n_scaled = out.scale.cwiseProduct(A_w.transpose() * b_w);
  return out;
}

// One line per null-space direction of the scaled normal matrix, naming its parameters.
void undetermined_parameters(model::Network const& network, Eigen::MatrixXd const& N_scaled, double tolerance,
                             Summary& summary) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> const eig(N_scaled);
  double const largest = std::max(eig.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
  std::vector<std::string>& lines = summary.undetermined;
  lines.clear();
  summary.undetermined_sets.clear();
  for (Eigen::Index k = 0; k < eig.eigenvalues().size(); ++k) {
    if (eig.eigenvalues()[k] > tolerance * largest) break;  // ascending order
    Eigen::VectorXd const direction = eig.eigenvectors().col(k);
    // Group the involved parameters by owner: "point Reflector: x, z".
    std::map<std::string, std::string> by_owner;
    std::vector<std::string> order;
    std::vector<std::size_t> set;
    for (Eigen::Index j = 0; j < direction.size(); ++j) {
      if (std::abs(direction[j]) < kNullComponent) continue;
      set.push_back(static_cast<std::size_t>(j));
      std::string const label = network.describe(static_cast<std::size_t>(j));
      auto const colon = label.find(": ");
      std::string const owner = label.substr(0, colon), what = label.substr(colon + 2);
      if (!by_owner.count(owner)) order.push_back(owner);
      std::string& list = by_owner[owner];
      list += list.empty() ? what : ", " + what;
    }
    std::string line;
    for (std::string const& owner : order)
      line += (line.empty() ? "" : "; ") + owner + ": " + by_owner[owner];
    if (std::find(lines.begin(), lines.end(), line) == lines.end()) {
      lines.push_back(line);
      summary.undetermined_sets.push_back(set);
    }
  }
}

// Longest computed sight, the length that turns an angular correction into metres (Eq. M20).
double longest_sight_m(model::Network const& network, model::Linearization const& lin) {
  double longest = 1.0;  // at least 1 m, so that tiny networks do not relax the rule
  for (std::size_t i = 0; i < network.observations().size(); ++i) {
    if (network.observations()[i].kind == model::ObservationKind::distance) {
      longest = std::max(longest, lin.computed[static_cast<Eigen::Index>(i)]);
    }
  }
  return longest;
}

double step_size_m(model::Network const& network, Eigen::VectorXd const& dx, double sight_m) {
  double size = 0.0;
  for (std::size_t j = 0; j < network.parameter_count(); ++j) {
    double const d = std::abs(dx[static_cast<Eigen::Index>(j)]);
    size = std::max(size, network.parameters()[j].angular() ? d * sight_m : d);
  }
  return size;
}

double weighted_cost(Eigen::VectorXd const& v, Eigen::VectorXd const& weight) {
  return v.cwiseProduct(v).dot(weight);
}

}  // namespace

Adjustment adjust(model::Network const& network, Eigen::VectorXd const& x0, SolveOptions const& options,
                  Eigen::VectorXd const& factor) {
  auto const n = static_cast<Eigen::Index>(network.observations().size());
  auto const u = static_cast<Eigen::Index>(network.parameter_count());
  LEVERARM_ASSERT(x0.size() == u, "x0 has the wrong size");
  LEVERARM_ASSERT(factor.size() == 0 || factor.size() == n, "weight factors have the wrong size");

  Adjustment adj;
  adj.x = x0;
  adj.factor = factor.size() == 0 ? Eigen::VectorXd::Ones(n) : factor;
  adj.active = (adj.factor.array() > 0.0).count();
  adj.dof = adj.active - u;

  auto evaluate = [&](Eigen::VectorXd const& x, model::Linearization& lin, Eigen::VectorXd& v,
                      Eigen::VectorXd& w) {
    lin = network.linearize(x);
    v = network.residuals(lin.computed);
    w = adj.factor.cwiseQuotient(lin.sigma.cwiseProduct(lin.sigma));  // Eq. M16
    return weighted_cost(v, w);
  };

  model::Linearization lin;
  Eigen::VectorXd v, w;
  double cost = evaluate(adj.x, lin, v, w);
  double damping = 0.0;
  Summary& summary = adj.summary;

  auto finish = [&](Termination termination, std::string message) {
    summary.termination = termination;
    summary.message = std::move(message);
  };

  bool converged = false;
  Normal normal;
  for (int iteration = 1; iteration <= options.max_iterations && !converged; ++iteration) {
    if (!std::isfinite(cost)) {
      finish(Termination::diverged,
             fmt::format("the residuals became non-finite at iteration {}", iteration));
      break;
    }
    normal = normal_equations(lin, w, v);
    Eigen::LDLT<Eigen::MatrixXd> const ldlt(normal.N_scaled);
    Eigen::VectorXd const pivots = ldlt.vectorD();
    if (ldlt.info() != Eigen::Success || pivots.size() == 0 || pivots.minCoeff() < options.rank_tolerance) {
      undetermined_parameters(network, normal.N_scaled, options.rank_tolerance, summary);
      finish(Termination::rank_deficient,
             fmt::format(
                 "the observations do not determine every unknown (smallest scaled pivot {:.1e} < {:.0e})",
                 pivots.size() ? pivots.minCoeff() : 0.0, options.rank_tolerance));
      break;
    }
    // Gauss–Newton step (Eq. M18). When it raises the cost, first shorter steps along it (the
    // survey's weak directions are long, curved valleys where the full step overshoots), then
    // Levenberg–Marquardt damping, which also turns the step toward the gradient (Eq. M19').
    double const sight_m = longest_sight_m(network, lin);
    model::Linearization trial_lin;
    Eigen::VectorXd trial_v, trial_w, dx;
    double trial_cost = 0.0;
    bool accepted = false;
    auto try_step = [&](Eigen::VectorXd const& step) {
      dx = step;
      trial_cost = evaluate(adj.x + dx, trial_lin, trial_v, trial_w);
      // A step below the convergence threshold is taken even if rounding raised the cost by a hair:
      // near an exact fit the cost is at the level of rounding noise and cannot decrease reliably.
      bool const negligible = step_size_m(network, dx, sight_m) < options.convergence_m;
      return std::isfinite(trial_cost) && (negligible || trial_cost <= cost * (1.0 + kCostRoundingSlack));
    };
    Eigen::VectorXd const gauss_newton = normal.scale.cwiseProduct(ldlt.solve(normal.n_scaled));
    double fraction = 1.0;
    if (damping == 0.0) {
      for (; fraction >= kMinStepFraction && !accepted; fraction /= 2.0)
        accepted = try_step(fraction * gauss_newton);
      if (!accepted) damping = kInitialDamping;
    }
    while (!accepted && damping <= kMaxDamping) {
      Eigen::VectorXd const dz =
          (normal.N_scaled + damping * Eigen::MatrixXd::Identity(u, u)).ldlt().solve(normal.n_scaled);
      accepted = try_step(normal.scale.cwiseProduct(dz));
      if (!accepted) damping *= 10.0;
    }
    double const size_m = step_size_m(network, dx, sight_m);
    summary.iterations.push_back({iteration, cost, size_m, damping, damping == 0.0 ? fraction * 2.0 : 1.0});
    if (!accepted) {
      finish(
          Termination::diverged,
          fmt::format("no step reduced the weighted sum of squares {:.6g} at iteration {}", cost, iteration));
      break;
    }
    adj.x += dx;
    lin = std::move(trial_lin);
    v = std::move(trial_v);
    w = std::move(trial_w);
    cost = trial_cost;
    damping = damping / 10.0 < kInitialDamping ? 0.0 : damping / 10.0;
    // Judged on the full Gauss–Newton step, not on a shortened or damped one, which can be small
    // far from the solution (Eq. M20).
    converged = step_size_m(network, gauss_newton, sight_m) < options.convergence_m;
    if (converged) {
      finish(Termination::converged,
             fmt::format("converged in {} iterations, last correction {:.1e} m < {:.1e} m", iteration, size_m,
                         options.convergence_m));
    } else if (iteration == options.max_iterations) {
      finish(Termination::max_iterations,
             fmt::format("not converged in {} iterations: last correction {:.2e} m "
                         "is not below {:.1e} m",
                         iteration, size_m, options.convergence_m));
    }
  }
  if (options.max_iterations <= 0)
    finish(Termination::max_iterations, "max_iterations is 0: nothing was done");

  adj.J = lin.J;
  adj.computed = lin.computed;
  adj.residual = v;
  adj.sigma = lin.sigma;
  adj.weight = w;
  adj.vtpv = cost;
  if (converged) {
    // Covariance at the solution (Eq. M21): Qxx = D·(D N D)⁻¹·D.
    normal = normal_equations(lin, w, v);
    Eigen::LDLT<Eigen::MatrixXd> const ldlt(normal.N_scaled);
    if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() < options.rank_tolerance) {
      undetermined_parameters(network, normal.N_scaled, options.rank_tolerance, summary);
      finish(Termination::rank_deficient, "the normal matrix became singular at the solution");
    } else {
      Eigen::MatrixXd const inv = ldlt.solve(Eigen::MatrixXd::Identity(u, u));
      adj.Qxx = normal.scale.asDiagonal() * inv * normal.scale.asDiagonal();
    }
  }
  return adj;
}

}  // namespace leverarm::solve
