#pragma once
/// @file
/// Robust M-estimation by iteratively reweighted least squares (docs/method.md Eqs. M40–M41):
/// each observation's weight factor follows a loss function of its standardized residual, scaled
/// by a robust σ0 per observation group, until the factors settle.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "leverarm/estimate/strategy.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"

namespace leverarm::estimate {

/// Weight factor of a standardized residual ū = v / (σ·sqrt(r)) with tuning constant k:
/// Huber 1 for |ū| ≤ k, else k/|ū| (Eq. M40); Danish 1 for |ū| ≤ k, else exp(1 − (ū/k)²) (Eq. M41).
[[nodiscard]] double robust_factor(Loss loss, double standardized, double k);

struct RobustStep {
  int iteration = 0;
  double max_factor_change = 0.0;
};

/// What a reweighting did; `used` is false for the other strategies.
struct RobustSummary {
  bool used = false;
  Loss loss = Loss::huber;
  double k = 0.0;
  /// Robust σ0 per observation group (1.4826 · median |ū|) at the last iteration (Eq. M40'').
  std::vector<std::pair<std::string, double>> scales;
  /// ū_i / s_g at the last iteration: what each weight factor was computed from.
  Eigen::VectorXd normalized;
  int iterations = 0;
  bool converged = false;
  std::vector<RobustStep> steps;
  std::string message;
};

/// IRLS from `start` (a converged least-squares adjustment): re-adjusts with robust weight factors
/// until no factor changes by more than 1e-6 (Eq. M40'). `start.factor` holds the fixed factors
/// (0 for excluded observations; they stay 0). Fills `summary`; returns the final adjustment.
[[nodiscard]] solve::Adjustment robust_adjust(model::Network const& network, solve::Adjustment const& start,
                                              solve::SolveOptions const& options, Loss loss, double k,
                                              RobustSummary& summary);

}  // namespace leverarm::estimate
