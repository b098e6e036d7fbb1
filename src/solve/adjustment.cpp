#include "leverarm/solve/adjustment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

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
    case Termination::too_large:
      return "too large";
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
// A reweighted step up to this long (0.1 mm) keeps the linear model (Eq. M46): f's curvature over
// it is below |Δx|²/(2·d) = 5e-9 m at a sight d of 1 m, 1/200 000 of a millimetre σ.
constexpr double kLinearStep_m = 1e-4;
// The weights' σ are renewed at the solution until no σ changes by more than this fraction
// (Eq. M20'): 1e-9 of a σ moves a lever arm by far less than a nanometre.
constexpr double kSigmaTolerance = 1e-9;
// ... and at once, while iterating, when one has changed by more than this fraction: weights 0.1 %
// off move the solution by 0.1 % of its precision, and near the solution σ changes far less.
constexpr double kSigmaRenew = 1e-3;
// A null-space direction (unit vector) involves a parameter when its component exceeds this; a
// component of 0.1 carries 1 % of the direction's squared length.
constexpr double kNullComponent = 0.1;

// The normal equations at one linearization, Jacobi-scaled and factorized (Eqs. M18a–M18b).
struct Factored {
  NormalEquations normal;
  Eigen::VectorXd scale;  // D = diag(S)^(−1/2) of the undamped reduced matrix; 0 where S_jj = 0
  std::unique_ptr<LinearSolver> solver;
  bool points_determined = true;
  bool reduced_determined = true;
  [[nodiscard]] bool ok() const { return points_determined && reduced_determined; }
};

Factored factorize(model::Network const& net, Elimination const& elim, model::Linearization const& lin,
                   Eigen::VectorXd const& v, Eigen::VectorXd const& w, double damping, double tolerance,
                   std::vector<Curvature> const* curvature = nullptr) {
  Factored f;
  f.normal = build_normal_equations(net, elim, lin, v, w, damping, curvature);
  if (!f.normal.positive) {
    f.points_determined = false;
    return f;
  }
  f.scale = (f.normal.S.diagonal() / (1.0 + damping)).unaryExpr([](double d) {
    return d > 0.0 ? 1.0 / std::sqrt(d) : 0.0;
  });
  for (PointFactor const& p : f.normal.points) f.points_determined &= p.null_directions.empty();
  f.solver = make_linear_solver(*elim.pattern);
  f.reduced_determined = f.solver->factorize(f.normal.S.scaled(f.scale), tolerance);
  // The unscaled matrix is needed again only to name a defect: free it now (memory, kMaxReducedBytes).
  if (f.ok()) f.normal.S = ReducedMatrix();
  return f;
}

// Δx from a factorized system (Eq. M18b, then M18c for the points).
Eigen::VectorXd step(model::Network const& net, Elimination const& elim, Factored const& f) {
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(net.parameter_count()));
  Eigen::VectorXd const dxs = f.scale.cwiseProduct(f.solver->solve(f.scale.cwiseProduct(f.normal.rhs)));
  auto const& pblocks = net.parameter_blocks();
  for (std::size_t b = 0; b < pblocks.size(); ++b) {
    if (auto const off = elim.reduced_offset[b])
      dx.segment(static_cast<Eigen::Index>(pblocks[b].offset), pblocks[b].dim) =
          dxs.segment(static_cast<Eigen::Index>(*off), pblocks[b].dim);
  }
  for (std::size_t e = 0; e < elim.eliminated.size(); ++e) {
    PointFactor const& pf = f.normal.points[e];
    dx.segment<3>(static_cast<Eigen::Index>(pblocks[elim.eliminated[e].parameter_block].offset)) =
        pf.R_pinv * (pf.y - pf.R_ps * elim.local(e, pblocks, dxs));
  }
  return dx;
}

// Names the null-space directions (Eq. M19): a point's own (M19a), then the reduced system's,
// carried to the points they move (x_p = −R⁺R_ps x_s). Each direction is a unit vector in the
// Jacobi-scaled metric; every parameter with a component above kNullComponent is named.
void undetermined_parameters(model::Network const& net, Elimination const& elim, Factored const& f,
                             double tolerance, Summary& summary) {
  auto const u = static_cast<Eigen::Index>(net.parameter_count());
  auto const& pblocks = net.parameter_blocks();
  std::vector<Eigen::VectorXd> directions;
  for (std::size_t e = 0; e < elim.eliminated.size(); ++e) {
    for (Eigen::Vector3d const& d : f.normal.points[e].null_directions) {
      Eigen::VectorXd full = Eigen::VectorXd::Zero(u);
      full.segment<3>(static_cast<Eigen::Index>(pblocks[elim.eliminated[e].parameter_block].offset)) = d;
      directions.push_back(full);
    }
  }
  if (!f.reduced_determined) {
    for (Eigen::VectorXd const& z : null_directions(f.normal.S.scaled(f.scale), tolerance)) {
      Eigen::VectorXd dxs = z;
      for (Eigen::Index j = 0; j < z.size(); ++j) dxs[j] = f.scale[j] > 0.0 ? f.scale[j] * z[j] : z[j];
      Eigen::VectorXd full = Eigen::VectorXd::Zero(u);
      for (std::size_t b = 0; b < pblocks.size(); ++b) {
        if (auto const off = elim.reduced_offset[b])
          full.segment(static_cast<Eigen::Index>(pblocks[b].offset), pblocks[b].dim) =
              z.segment(static_cast<Eigen::Index>(*off), pblocks[b].dim);
      }
      for (std::size_t e = 0; e < elim.eliminated.size(); ++e) {
        auto const& el = elim.eliminated[e];
        PointFactor const& pf = f.normal.points[e];
        // A point that touches no reduced block (an uncertain marker no station sees) stays.
        Eigen::Vector3d const moved =
            el.local_dim > 0 ? Eigen::Vector3d(-pf.R_pinv * pf.R_ps * elim.local(e, pblocks, dxs))
                             : Eigen::Vector3d::Zero();
        Eigen::Vector3d scaled_moved;
        for (int c = 0; c < 3; ++c)
          scaled_moved[c] = pf.column_norm[c] > 0.0 ? pf.column_norm[c] * moved[c] : moved[c];
        full.segment<3>(static_cast<Eigen::Index>(pblocks[el.parameter_block].offset)) = scaled_moved;
      }
      if (full.norm() > 0.0) directions.push_back(full / full.norm());
    }
  }
  // Each direction as the set of parameters it involves (report/ words them); a set is kept once.
  summary.undetermined_sets.clear();
  for (Eigen::VectorXd const& direction : directions) {
    std::vector<std::size_t> set;
    for (Eigen::Index j = 0; j < direction.size(); ++j) {
      if (std::abs(direction[j]) >= kNullComponent) set.push_back(static_cast<std::size_t>(j));
    }
    auto& sets = summary.undetermined_sets;
    if (!set.empty() && std::find(sets.begin(), sets.end(), set) == sets.end())
      sets.push_back(std::move(set));
  }
}

// When a residual exceeds this many σ, every row gets its second-order term p_i v_i ∇²f_i
// (Eq. M19''): Gauss–Newton drops it, which is harmless for residuals of a few σ but makes it
// converge only linearly (halving the error per iteration) around a blunder of thousands of σ.
constexpr double kLargeResidual = 30.0;
// Forward-difference step for ∇²f_i from the analytic Jacobian [m or rad]: truncation
// ~h·|∇³f|/|∇²f| ~ h/d, 1e-5 relative on a sight d of 1 m, rounding ~ε·|∇f|/h; the term only
// shapes the step, never the solution (whose gradient JᵀPv is exact), so the central
// difference's h² was not worth twice the Jacobians.
constexpr double kCurvatureStep = 1e-5;
// Gauss–Newton converges quadratically on small residuals (each full step a small fraction of
// the one before); a step above this fraction of the previous one is linear convergence.
constexpr double kLinearRate = 0.2;

// Newton's terms are wanted when a residual is large; then every row's, since a partial Hessian
// can be worse than none (the seed paper as printed: its 20 large rows alone triple the step, all
// 57 shorten it).
bool large_residual(model::Network const& net, Eigen::VectorXd const& v, Eigen::VectorXd const& w) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (net.observations()[static_cast<std::size_t>(i)].polar() &&
        std::abs(v[i]) * std::sqrt(w[i]) > kLargeResidual)
      return true;
  }
  return false;
}

// ∇²f_i of every weighted polar row at x, unscaled (Eq. M19'').
struct RowHessians {
  Eigen::VectorXd x;              // where they were formed
  std::vector<std::size_t> rows;  // observation i of each
  std::vector<Curvature> unit;
};

// A row's ∇²f_i changes by about |Δx|/d over a move Δx (5 % for 5 cm on a 1 m sight): within
// this distance of where they were formed, the iterations scale the same ones by their p_i v_i
// instead of forming them again. The Newton step is taken only if it lowers vᵀPv, and the
// solution is where the gradient JᵀPv vanishes, whatever Hessian led there.
constexpr double kHessianReuse_m = 0.05;

RowHessians row_hessians(model::Network const& net, Eigen::VectorXd const& x, model::Linearization const& lin,
                         Eigen::VectorXd const& w) {
  RowHessians out;
  out.x = x;
  out.rows.reserve(net.observations().size());
  out.unit.reserve(net.observations().size());
  auto const& pblocks = net.parameter_blocks();
  // The rotations depend on the tilt alone: at x, and at x + step in roll and in pitch, formed
  // once for every row (each row's differences would otherwise form them 9 times).
  Eigen::VectorXd plus = x;
  model::Network::Rotations const at_x = net.rotations_at(x);
  std::array<model::Network::Rotations, 2> at_tilt{};  // roll, pitch
  auto const tilt = net.tilt_parameter();
  if (tilt) {
    for (std::size_t k = 0; k < 2; ++k) {
      auto const j = static_cast<Eigen::Index>(*tilt + k);
      plus[j] += kCurvatureStep;
      at_tilt[k] = net.rotations_at(plus);
      plus[j] = x[j];
    }
  }
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const ii = static_cast<Eigen::Index>(i);
    model::Observation const& o = net.observations()[i];
    if (!o.polar() || w[ii] == 0.0) continue;
    model::ObservationBlock const& ob = net.blocks()[o.block];
    auto const row_in_block = static_cast<Eigen::Index>(i - ob.first_row);
    // Row i's gradient over its parameters, stacked block after block (at most 9).
    auto stacked = [&](std::array<model::JacobianBlock, model::kMaxTouched> const& J, Eigen::Index row_of_i) {
      Eigen::Matrix<double, 9, 1> g = Eigen::Matrix<double, 9, 1>::Zero();
      Eigen::Index row = 0;
      for (int t = 0; t < ob.touched; ++t) {
        auto const& Jt = J[static_cast<std::size_t>(t)];
        g.segment(row, Jt.cols()) = Jt.row(row_of_i).transpose();
        row += Jt.cols();
      }
      return g;
    };
    Eigen::Matrix<double, 9, 1> const at = stacked(lin.J[o.block], row_in_block);
    Curvature c;
    c.block = static_cast<std::uint32_t>(o.block);
    Eigen::Index column = 0;
    for (int t = 0; t < ob.touched; ++t) {
      auto const& pb = pblocks[ob.parameter_blocks[static_cast<std::size_t>(t)]];
      for (int k = 0; k < pb.dim; ++k, ++column) {
        std::size_t const param = pb.offset + static_cast<std::size_t>(k);
        auto const p = static_cast<Eigen::Index>(param);
        bool const is_tilt = tilt && param >= *tilt && param < *tilt + 2;
        plus[p] += kCurvatureStep;
        c.H.col(column) =
            (stacked(net.polar_jacobian(plus, i, is_tilt ? at_tilt[param - *tilt] : at_x), 0) - at) /
            kCurvatureStep;
        plus[p] = x[p];
      }
    }
    c.H = 0.5 * (c.H + c.H.transpose()).eval();
    out.rows.push_back(i);
    out.unit.push_back(c);
  }
  return out;
}

// The second-order terms p_i v_i ∇²f_i (Eq. M19'').
std::vector<Curvature> curvature_terms(RowHessians const& hessians, Eigen::VectorXd const& v,
                                       Eigen::VectorXd const& w) {
  std::vector<Curvature> out = hessians.unit;
  for (std::size_t k = 0; k < out.size(); ++k) {
    auto const i = static_cast<Eigen::Index>(hessians.rows[k]);
    out[k].H *= w[i] * v[i];
  }
  return out;
}

// Longest computed sight, the length that turns an angular correction into metres (Eq. M20).
double longest_sight_m(model::Network const& network, Eigen::VectorXd const& computed) {
  double longest = 1.0;  // at least 1 m, so that tiny networks do not relax the rule
  for (std::size_t i = 0; i < network.observations().size(); ++i) {
    if (network.observations()[i].kind == model::ObservationKind::distance)
      longest = std::max(longest, computed[static_cast<Eigen::Index>(i)]);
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

}  // namespace

Adjustment adjust(model::Network const& network, Eigen::VectorXd const& x0, SolveOptions const& options,
                  Eigen::VectorXd const& factor, std::shared_ptr<Elimination const> structure) {
  auto const n = static_cast<Eigen::Index>(network.observations().size());
  auto const u = static_cast<Eigen::Index>(network.parameter_count());
  LEVERARM_ASSERT(x0.size() == u, "x0 has the wrong size");
  LEVERARM_ASSERT(factor.size() == 0 || factor.size() == n, "weight factors have the wrong size");

  Adjustment adj;
  adj.x = x0;
  adj.factor = factor.size() == 0 ? Eigen::VectorXd::Ones(n) : factor;
  adj.active = (adj.factor.array() > 0.0).count();
  adj.dof = adj.active - u;
  auto const shared_elim =
      structure ? std::move(structure)
                : std::make_shared<Elimination const>(Elimination::of(network, options.reduced_storage));
  Elimination const& elim = *shared_elim;
  if (double const bytes = reduced_bytes(*elim.pattern); bytes > kMaxReducedBytes) {
    adj.summary.termination = Termination::too_large;
    adj.summary.message = fmt::format(
        "the stations and shared points form a reduced system of {} unknowns ({}) that would need {:.1f} GB, "
        "more than leverarm's limit of {:.0f} GB: split the survey into parts that share fewer stations",
        elim.pattern->dim, elim.pattern->sparse ? "sparse" : "every station coupled to most others",
        bytes / 1e9, kMaxReducedBytes / 1e9);
    return adj;
  }

  // f(x), v, P and vᵀPv (Eq. M16); the Jacobian only where a step is taken.
  struct State {
    model::Linearization lin;
    Eigen::VectorXd v, w;
    double cost = 0.0;
  };
  // The σ the weights use (Eq. M20'): held while Gauss–Newton iterates, so that every step
  // minimises one cost, and renewed at its solution until σ(x̂) no longer changes. Weights that
  // followed each iterate (the centring term c/h of a direction) made the iteration circle around
  // a blunder's large residual instead of converging.
  Eigen::VectorXd sigma_fixed;
  // Into s, reusing its storage: an iteration keeps two States, the current and the trial.
  auto evaluate = [&](State& s, Eigen::VectorXd const& x, bool with_jacobian) {
    network.compute_into(x, with_jacobian, s.lin);
    s.v = network.residuals(s.lin.computed);
    if (sigma_fixed.size() == 0) sigma_fixed = s.lin.sigma;
    s.w = adj.factor.cwiseQuotient(sigma_fixed.cwiseProduct(sigma_fixed));
    s.cost = s.v.cwiseProduct(s.v).dot(s.w);
  };

  State state, trial;
  evaluate(state, adj.x, true);
  double damping = 0.0;
  Summary& summary = adj.summary;
  auto finish = [&](Termination termination, std::string message) {
    summary.termination = termination;
    summary.message = std::move(message);
  };

  bool converged = false;
  std::optional<Factored> last;  // the last iteration's, for covariance_at_last_iterate
  // Newton's terms are used once Gauss–Newton shows linear convergence (Eq. M19''): a full step
  // more than kLinearRate of the one before. Far from the solution the steps shrink faster.
  bool newton_mode = false;
  std::optional<RowHessians> hessians;  // the last formed, reused near where they were
  std::optional<double> previous_step_m;
  for (int iteration = 1; iteration <= options.max_iterations && !converged; ++iteration) {
    if (!std::isfinite(state.cost)) {
      finish(Termination::diverged,
             fmt::format("the residuals became non-finite at iteration {}", iteration));
      break;
    }
    last.reset();
    // Gauss–Newton step (Eq. M18). When it raises the cost, first shorter steps along it (the
    // survey's weak directions are long, curved valleys where the full step overshoots), then
    // Levenberg–Marquardt damping, which also turns the step toward the gradient (Eq. M19').
    double const sight_m = longest_sight_m(network, state.lin.computed);
    Eigen::VectorXd dx;
    bool accepted = false;
    // The first, full step is evaluated with its Jacobian: it is nearly always taken, and then
    // that linearization is the next iteration's.
    bool trial_has_jacobian = false;
    auto try_step = [&](Eigen::VectorXd const& candidate, bool with_jacobian = false) {
      dx = candidate;
      evaluate(trial, adj.x + dx, with_jacobian);
      trial_has_jacobian = with_jacobian;
      // A step below the convergence threshold is taken even if rounding raised the cost by a hair:
      // near an exact fit the cost is at the level of rounding noise and cannot decrease reliably.
      bool const negligible = step_size_m(network, dx, sight_m) < options.convergence_m;
      return std::isfinite(trial.cost) &&
             (negligible || trial.cost <= state.cost * (1.0 + kCostRoundingSlack));
    };
    // The full step that convergence is judged on (Eq. M20): Gauss–Newton's, or Newton's when taken.
    Eigen::VectorXd gauss_newton;
    // Around a large residual, the Newton step with its second-order terms (Eq. M19''), before
    // any other once in Newton mode: then the Gauss–Newton system is formed only when it fails.
    auto try_newton = [&] {
      if (!newton_mode || damping != 0.0 || !large_residual(network, state.v, state.w)) return false;
      if (!hessians || step_size_m(network, adj.x - hessians->x, sight_m) > kHessianReuse_m)
        hessians = row_hessians(network, adj.x, state.lin, state.w);
      std::vector<Curvature> const curvature = curvature_terms(*hessians, state.v, state.w);
      Factored const newton = factorize(network, elim, state.lin, state.v, state.w, 0.0, 0.0, &curvature);
      if (!newton.ok()) return false;
      Eigen::VectorXd newton_step = step(network, elim, newton);
      if (!try_step(newton_step)) return false;
      gauss_newton = std::move(newton_step);
      return true;
    };
    accepted = try_newton();
    double fraction = 1.0;
    if (!accepted) {
      Factored const& f =
          last.emplace(factorize(network, elim, state.lin, state.v, state.w, 0.0, options.rank_tolerance));
      if (!f.ok()) {
        undetermined_parameters(network, elim, f, options.rank_tolerance, summary);
        finish(Termination::rank_deficient,
               f.points_determined
                   ? fmt::format("the observations do not determine every unknown (smallest scaled pivot "
                                 "{:.1e} < {:.0e})",
                                 f.solver->smallest_pivot(), options.rank_tolerance)
                   : "the observations do not determine every unknown point");
        break;
      }
      gauss_newton = step(network, elim, f);
      // Newton mode begins where Gauss–Newton converges linearly: a full step more than
      // kLinearRate of the one before (Eq. M19'').
      double const gauss_newton_size_m = step_size_m(network, gauss_newton, sight_m);
      bool const was_newton = newton_mode;
      if (previous_step_m && gauss_newton_size_m > kLinearRate * *previous_step_m) newton_mode = true;
      previous_step_m = gauss_newton_size_m;
      if (newton_mode && !was_newton) accepted = try_newton();
    }
    if (damping == 0.0 && !accepted) {
      for (; fraction >= kMinStepFraction && !accepted; fraction /= 2.0)
        accepted = try_step(fraction * gauss_newton, fraction == 1.0);
      if (!accepted) damping = kInitialDamping;
    }
    while (!accepted && damping <= kMaxDamping) {
      Factored const damped = factorize(network, elim, state.lin, state.v, state.w, damping, 0.0);
      accepted = damped.ok() && try_step(step(network, elim, damped));
      if (!accepted) damping *= 10.0;
    }
    double const size_m = step_size_m(network, dx, sight_m);
    summary.iterations.push_back(
        {iteration, state.cost, size_m, damping, damping == 0.0 ? fraction * 2.0 : 1.0});
    if (!accepted) {
      finish(Termination::diverged,
             fmt::format("no step reduced the weighted sum of squares {:.6g} at iteration {}", state.cost,
                         iteration));
      break;
    }
    adj.x += dx;
    if (trial_has_jacobian) {
      std::swap(state, trial);
    } else {
      evaluate(state, adj.x, true);
    }
    damping = damping / 10.0 < kInitialDamping ? 0.0 : damping / 10.0;
    // Judged on the full Gauss–Newton step, not on a shortened or damped one, which can be small
    // far from the solution (Eq. M20).
    double const gauss_newton_m = step_size_m(network, gauss_newton, sight_m);
    converged = gauss_newton_m < options.convergence_m;
    {
      // Renew the weights (Eq. M20'): at once while they are far from the iterate's (the start was
      // far off), and at the solution until they are the solution's.
      double const change = (state.lin.sigma - sigma_fixed).cwiseQuotient(sigma_fixed).cwiseAbs().maxCoeff();
      if (change > kSigmaRenew || (converged && change > kSigmaTolerance)) {
        sigma_fixed = state.lin.sigma;
        state.w = adj.factor.cwiseQuotient(sigma_fixed.cwiseProduct(sigma_fixed));
        state.cost = state.v.cwiseProduct(state.v).dot(state.w);
        converged = false;
      }
    }
    if (converged) {
      finish(Termination::converged,
             fmt::format("converged in {} iteration{}, last correction {:.1e} m < {:.1e} m", iteration,
                         iteration == 1 ? "" : "s", gauss_newton_m, options.convergence_m));
    } else if (iteration == options.max_iterations) {
      finish(Termination::max_iterations,
             fmt::format("not converged in {} iteration{}: the last Gauss-Newton correction {:.2e} m "
                         "is not below {:.1e} m",
                         iteration, iteration == 1 ? "" : "s", gauss_newton_m, options.convergence_m));
    }
  }
  if (options.max_iterations <= 0)
    finish(Termination::max_iterations, "max_iterations is 0: nothing was done");

  adj.computed = state.lin.computed;
  adj.residual = state.v;
  adj.sigma = sigma_fixed;
  adj.weight = state.w;
  adj.vtpv = state.cost;
  if (converged) {
    // Covariance at the solution (Eq. M21): the reduced inverse Q_ss = D (D S D)⁻¹ D and the point
    // factors; the blocks are formed on demand (Eqs. M21a–M21c).
    Factored f = options.covariance_at_last_iterate && last && last->ok()
                     ? std::move(*last)
                     : factorize(network, elim, state.lin, state.v, state.w, 0.0, options.rank_tolerance);
    if (!f.ok()) {
      undetermined_parameters(network, elim, f, options.rank_tolerance, summary);
      finish(Termination::rank_deficient, "the normal matrix became singular at the solution");
    } else {
      adj.covariance =
          std::make_shared<Covariance const>(network, shared_elim, f.normal, f.solver->take_inverse(f.scale));
    }
  }
  adj.linearization = std::make_shared<model::Linearization const>(std::move(state.lin));
  return adj;
}

Adjustment reweighted(model::Network const& network, Adjustment const& adjustment,
                      Eigen::VectorXd const& factor, SolveOptions const& options) {
  LEVERARM_ASSERT(adjustment.summary.usable() && adjustment.linearization,
                  "reweighting needs a converged adjustment");
  // The structure is the network's: the adjustment being reweighted has it already.
  auto const shared_elim =
      adjustment.covariance
          ? adjustment.covariance->elimination()
          : std::make_shared<Elimination const>(Elimination::of(network, options.reduced_storage));
  Elimination const& elim = *shared_elim;
  // The linear model at the solution (Eq. M46): its Jacobian, residuals and σ are the adjustment's.
  model::Linearization const& lin = *adjustment.linearization;
  Eigen::VectorXd const& v0 = adjustment.residual;
  Adjustment adj;
  adj.factor = factor;
  adj.active = (factor.array() > 0.0).count();
  adj.dof = adj.active - static_cast<Eigen::Index>(network.parameter_count());
  Eigen::VectorXd const w = factor.cwiseQuotient(adjustment.sigma.cwiseProduct(adjustment.sigma));
  Factored f = factorize(network, elim, lin, v0, w, 0.0, options.rank_tolerance);
  if (!f.ok()) {
    undetermined_parameters(network, elim, f, options.rank_tolerance, adj.summary);
    adj.summary.termination = Termination::rank_deficient;
    adj.summary.message = "the reweighted normal matrix is singular";
    adj.x = adjustment.x;
    return adj;
  }
  Eigen::VectorXd const dx = step(network, elim, f);
  adj.x = adjustment.x + dx;
  double const step_m = step_size_m(network, dx, longest_sight_m(network, lin.computed));
  adj.summary.iterations.push_back({1, v0.cwiseProduct(v0).dot(w), step_m, 0.0, 1.0});
  if (step_m > kLinearStep_m) {
    // A long step (the weights changed much, or a blunder moved the solution): a fresh
    // linearization, on which the next step and the final covariance are formed.
    auto fresh = std::make_shared<model::Linearization const>(network.linearize(adj.x));
    adj.computed = fresh->computed;
    adj.residual = network.residuals(fresh->computed);
    adj.linearization = std::move(fresh);
  } else {
    Eigen::VectorXd const change = network.jacobian_times(lin, dx);  // f(x + dx) − f(x) = A·dx
    adj.computed = adjustment.computed + change;
    adj.residual = v0 + change;
    adj.linearization = adjustment.linearization;
  }
  adj.sigma = adjustment.sigma;
  adj.weight = w;
  adj.vtpv = adj.residual.cwiseProduct(adj.residual).dot(w);
  adj.summary.termination = Termination::converged;
  adj.summary.message = "one Gauss-Newton step with new weights";
  adj.covariance =
      std::make_shared<Covariance const>(network, shared_elim, f.normal, f.solver->take_inverse(f.scale));
  return adj;
}

}  // namespace leverarm::solve
