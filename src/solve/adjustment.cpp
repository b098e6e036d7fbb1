// The Gauss–Newton adjustment (Eqs. M16–M22) as the GaussNewton class: one method per step of an iteration.
#include "leverarm/solve/adjustment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "linear_solver.hpp"
#include "normal_equations.hpp"
#include "second_order.hpp"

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
          dxs.segment(*off, pblocks[b].dim);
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
              z.segment(*off, pblocks[b].dim);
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

// Gauss–Newton converges quadratically on small residuals (each full step a small fraction of
// the one before); a step above this fraction of the previous one is linear convergence.
constexpr double kLinearRate = 0.2;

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

namespace {

// f(x), v, P and vᵀPv (Eq. M16); the Jacobian only where a step is taken.
struct State {
  model::Linearization lin;
  Eigen::VectorXd v, w;
  double cost = 0.0;
};

// The iteration of `adjust` (Eqs. M18–M20'): per iteration the Newton step around a large
// residual, else the Gauss–Newton step, shortened steps along it and then Levenberg–Marquardt
// damping until one lowers the cost; then the convergence test and the weights' renewal.
class GaussNewton {
 public:
  GaussNewton(model::Network const& network, SolveOptions const& options,
              std::shared_ptr<Elimination const> elimination, Adjustment& adj)
      : network_(network),
        options_(options),
        shared_elim_(std::move(elimination)),
        elim_(*shared_elim_),
        adj_(adj) {
    evaluate(state_, adj_.x, true);
  }

  // Iterates until converged, stopped, or out of iterations; the outcome is in adj.summary.
  void run() {
    for (int iteration = 1; iteration <= options_.max_iterations && !converged_; ++iteration) {
      if (!iterate(iteration)) break;
    }
    if (options_.max_iterations <= 0)
      finish(Termination::max_iterations, "max_iterations is 0: nothing was done");
  }

  // The adjustment at the last iterate, with the covariance at the solution when converged.
  void conclude();

 private:
  bool iterate(int iteration);
  void evaluate(State& s, Eigen::VectorXd const& x, bool with_jacobian);
  bool try_step(Eigen::VectorXd const& candidate, bool with_jacobian = false);
  bool try_newton();
  bool gauss_newton_step();
  bool newton_mode_begins();
  bool try_shortened_steps(double& fraction);
  bool try_damped_steps();
  void take_step();
  void judge_convergence(int iteration);
  void finish(Termination termination, std::string message) {
    adj_.summary.termination = termination;
    adj_.summary.message = std::move(message);
  }

  model::Network const& network_;
  SolveOptions const& options_;
  std::shared_ptr<Elimination const> shared_elim_;
  Elimination const& elim_;
  Adjustment& adj_;
  // The σ the weights use (Eq. M20'): held while Gauss–Newton iterates, so that every step
  // minimises one cost, and renewed at its solution until σ(x̂) no longer changes. Weights that
  // follow each iterate (the centring term c/h of a direction) make the iteration circle around
  // a blunder's large residual instead of converging.
  Eigen::VectorXd sigma_fixed_;
  // The current iterate's and the trial's, each reusing its storage.
  State state_, trial_;
  double damping_ = 0.0;
  bool converged_ = false;
  std::optional<Factored> last_;  // the last iteration's, for covariance_at_last_iterate
  // Newton's terms are used once Gauss–Newton shows linear convergence (Eq. M19''): a full step
  // more than kLinearRate of the one before. Far from the solution the steps shrink faster.
  bool newton_mode_ = false;
  std::optional<RowHessians> hessians_;  // the last formed, reused near where they were
  std::optional<double> previous_step_m_;

  // Within one iteration.
  double sight_m_ = 1.0;  // the longest sight at the iterate (Eq. M20)
  Eigen::VectorXd dx_;    // the step tried last
  // The first, full step is evaluated with its Jacobian: it is nearly always taken, and then
  // that linearization is the next iteration's.
  bool trial_has_jacobian_ = false;
  // The full step that convergence is judged on (Eq. M20): Gauss–Newton's, or Newton's when taken.
  Eigen::VectorXd gauss_newton_;
};

// Into s, reusing its storage: an iteration keeps two States, the current and the trial.
void GaussNewton::evaluate(State& s, Eigen::VectorXd const& x, bool with_jacobian) {
  network_.compute_into(x, with_jacobian, s.lin);
  s.v = network_.residuals(s.lin.computed);
  if (sigma_fixed_.size() == 0) sigma_fixed_ = s.lin.sigma;
  s.w = adj_.factor.cwiseQuotient(sigma_fixed_.cwiseProduct(sigma_fixed_));
  s.cost = s.v.cwiseProduct(s.v).dot(s.w);
}

// One iteration; false when the adjustment stops (diverged or rank deficient). Gauss–Newton step
// (Eq. M18). When it raises the cost, first shorter steps along it (the survey's weak directions
// are long, curved valleys where the full step overshoots), then Levenberg–Marquardt damping,
// which also turns the step toward the gradient (Eq. M19').
bool GaussNewton::iterate(int iteration) {
  if (!std::isfinite(state_.cost)) {
    finish(Termination::diverged, fmt::format("the residuals became non-finite at iteration {}", iteration));
    return false;
  }
  last_.reset();
  sight_m_ = longest_sight_m(network_, state_.lin.computed);
  dx_ = Eigen::VectorXd();
  trial_has_jacobian_ = false;
  gauss_newton_ = Eigen::VectorXd();
  bool accepted = try_newton();
  double fraction = 1.0;
  if (!accepted) {
    if (!gauss_newton_step()) return false;
    if (newton_mode_begins()) accepted = try_newton();
  }
  if (damping_ == 0.0 && !accepted) accepted = try_shortened_steps(fraction);
  if (!accepted) accepted = try_damped_steps();
  double const size_m = step_size_m(network_, dx_, sight_m_);
  adj_.summary.iterations.push_back(
      {iteration, state_.cost, size_m, damping_, damping_ == 0.0 ? fraction * 2.0 : 1.0});
  if (!accepted) {
    finish(Termination::diverged,
           fmt::format("no step reduced the weighted sum of squares {:.6g} at iteration {}", state_.cost,
                       iteration));
    return false;
  }
  take_step();
  judge_convergence(iteration);
  return true;
}

// Evaluates x + candidate into the trial; whether it is accepted.
bool GaussNewton::try_step(Eigen::VectorXd const& candidate, bool with_jacobian) {
  dx_ = candidate;
  evaluate(trial_, adj_.x + dx_, with_jacobian);
  trial_has_jacobian_ = with_jacobian;
  // A step below the convergence threshold is taken even if rounding raised the cost by a hair:
  // near an exact fit the cost is at the level of rounding noise and cannot decrease reliably.
  bool const negligible = step_size_m(network_, dx_, sight_m_) < options_.convergence_m;
  return std::isfinite(trial_.cost) &&
         (negligible || trial_.cost <= state_.cost * (1.0 + kCostRoundingSlack));
}

// Around a large residual, the Newton step with its second-order terms (Eq. M19''), before any
// other once in Newton mode: then the Gauss–Newton system is formed only when it fails.
bool GaussNewton::try_newton() {
  if (!newton_mode_ || damping_ != 0.0 || !large_residual(network_, state_.v, state_.w)) return false;
  if (!hessians_ || step_size_m(network_, adj_.x - hessians_->x, sight_m_) > kHessianReuse_m)
    hessians_ = row_hessians(network_, adj_.x, state_.lin, state_.w);
  std::vector<Curvature> const curvature = curvature_terms(*hessians_, state_.v, state_.w);
  Factored const newton = factorize(network_, elim_, state_.lin, state_.v, state_.w, 0.0, 0.0, &curvature);
  if (!newton.ok()) return false;
  Eigen::VectorXd newton_step = step(network_, elim_, newton);
  if (!try_step(newton_step)) return false;
  gauss_newton_ = std::move(newton_step);
  return true;
}

// The Gauss–Newton step into gauss_newton_ (Eq. M18); false, and finished, when the normal
// equations are singular (Eq. M19).
bool GaussNewton::gauss_newton_step() {
  Factored const& f =
      last_.emplace(factorize(network_, elim_, state_.lin, state_.v, state_.w, 0.0, options_.rank_tolerance));
  if (!f.ok()) {
    undetermined_parameters(network_, elim_, f, options_.rank_tolerance, adj_.summary);
    finish(Termination::rank_deficient,
           f.points_determined
               ? fmt::format("the observations do not determine every unknown (smallest scaled pivot "
                             "{:.1e} < {:.0e})",
                             f.solver->smallest_pivot(), options_.rank_tolerance)
               : "the observations do not determine every unknown point");
    return false;
  }
  gauss_newton_ = step(network_, elim_, f);
  return true;
}

// Newton mode begins where Gauss–Newton converges linearly: a full step more than kLinearRate of
// the one before (Eq. M19''). Whether it began with this step.
bool GaussNewton::newton_mode_begins() {
  double const gauss_newton_size_m = step_size_m(network_, gauss_newton_, sight_m_);
  bool const was_newton = newton_mode_;
  if (previous_step_m_ && gauss_newton_size_m > kLinearRate * *previous_step_m_) newton_mode_ = true;
  previous_step_m_ = gauss_newton_size_m;
  return newton_mode_ && !was_newton;
}

// The full Gauss–Newton step, then halved ones down to kMinStepFraction; `fraction` ends at half
// the one taken. When none is taken, damping starts.
bool GaussNewton::try_shortened_steps(double& fraction) {
  bool accepted = false;
  for (; fraction >= kMinStepFraction && !accepted; fraction /= 2.0)
    accepted = try_step(fraction * gauss_newton_, fraction == 1.0);
  if (!accepted) damping_ = kInitialDamping;
  return accepted;
}

// Levenberg–Marquardt steps (Eq. M19'), λ ten times larger each time, until one is taken or λ
// exceeds kMaxDamping.
bool GaussNewton::try_damped_steps() {
  bool accepted = false;
  while (!accepted && damping_ <= kMaxDamping) {
    Factored const damped = factorize(network_, elim_, state_.lin, state_.v, state_.w, damping_, 0.0);
    accepted = damped.ok() && try_step(step(network_, elim_, damped));
    if (!accepted) damping_ *= 10.0;
  }
  return accepted;
}

// Moves to the accepted trial, linearized there, and relaxes the damping.
void GaussNewton::take_step() {
  adj_.x += dx_;
  if (trial_has_jacobian_) {
    std::swap(state_, trial_);
  } else {
    evaluate(state_, adj_.x, true);
  }
  damping_ = damping_ / 10.0 < kInitialDamping ? 0.0 : damping_ / 10.0;
}

// Judged on the full Gauss–Newton step, not on a shortened or damped one, which can be small far
// from the solution (Eq. M20); the weights renewed (Eq. M20'): at once while they are far from
// the iterate's (the start was far off), and at the solution until they are the solution's.
void GaussNewton::judge_convergence(int iteration) {
  double const gauss_newton_m = step_size_m(network_, gauss_newton_, sight_m_);
  converged_ = gauss_newton_m < options_.convergence_m;
  double const change = (state_.lin.sigma - sigma_fixed_).cwiseQuotient(sigma_fixed_).cwiseAbs().maxCoeff();
  if (change > kSigmaRenew || (converged_ && change > kSigmaTolerance)) {
    sigma_fixed_ = state_.lin.sigma;
    state_.w = adj_.factor.cwiseQuotient(sigma_fixed_.cwiseProduct(sigma_fixed_));
    state_.cost = state_.v.cwiseProduct(state_.v).dot(state_.w);
    converged_ = false;
  }
  if (converged_) {
    finish(Termination::converged,
           fmt::format("converged in {} iteration{}, last correction {:.1e} m < {:.1e} m", iteration,
                       iteration == 1 ? "" : "s", gauss_newton_m, options_.convergence_m));
  } else if (iteration == options_.max_iterations) {
    finish(Termination::max_iterations,
           fmt::format("not converged in {} iteration{}: the last Gauss-Newton correction {:.2e} m "
                       "is not below {:.1e} m",
                       iteration, iteration == 1 ? "" : "s", gauss_newton_m, options_.convergence_m));
  }
}

void GaussNewton::conclude() {
  adj_.computed = state_.lin.computed;
  adj_.residual = state_.v;
  adj_.sigma = sigma_fixed_;
  adj_.weight = state_.w;
  adj_.vtpv = state_.cost;
  if (converged_) {
    // Covariance at the solution (Eq. M21): the reduced inverse Q_ss = D (D S D)⁻¹ D and the point
    // factors; the blocks are formed on demand (Eqs. M21a–M21c).
    Factored f =
        options_.covariance_at_last_iterate && last_ && last_->ok()
            ? std::move(*last_)
            : factorize(network_, elim_, state_.lin, state_.v, state_.w, 0.0, options_.rank_tolerance);
    if (!f.ok()) {
      undetermined_parameters(network_, elim_, f, options_.rank_tolerance, adj_.summary);
      finish(Termination::rank_deficient, "the normal matrix became singular at the solution");
    } else {
      adj_.covariance = std::make_shared<Covariance const>(network_, shared_elim_, f.normal,
                                                           f.solver->take_inverse(f.scale));
    }
  }
  adj_.linearization = std::make_shared<model::Linearization const>(std::move(state_.lin));
}

// The adjustment's message when the reduced system exceeds kMaxReducedBytes, or empty.
std::optional<std::string> too_large(Elimination const& elim) {
  double const bytes = reduced_bytes(*elim.pattern);
  if (bytes <= kMaxReducedBytes) return std::nullopt;
  return fmt::format(
      "the stations and shared points form a reduced system of {} unknowns ({}) that would need {:.1f} GB, "
      "more than leverarm's limit of {:.0f} GB: split the survey into parts that share fewer stations",
      elim.pattern->dim, elim.pattern->sparse ? "sparse" : "every station coupled to most others",
      bytes / 1e9, kMaxReducedBytes / 1e9);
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
  auto shared_elim =
      structure ? std::move(structure)
                : std::make_shared<Elimination const>(Elimination::of(network, options.reduced_storage));
  if (auto message = too_large(*shared_elim)) {
    adj.summary.termination = Termination::too_large;
    adj.summary.message = std::move(*message);
    return adj;
  }
  GaussNewton gauss_newton(network, options, std::move(shared_elim), adj);
  gauss_newton.run();
  gauss_newton.conclude();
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
