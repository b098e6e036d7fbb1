#pragma once
/// @file
/// The two independent choices behind `options.estimator`: the strategy that turns the
/// least-squares adjustment into the reported one (keep it, data snooping, reweighting), and the
/// loss function a reweighting uses (Huber, Danish).

#include <optional>

#include "leverarm/core/survey.hpp"

namespace leverarm::estimate {

/// What happens after the least-squares adjustment: kept as it is, every observation tested
/// (least_squares); observations removed one by one while one fails (snooping, Eq. M36);
/// iteratively reweighted by a robust loss (reweighting, Eq. M40').
enum class Strategy { least_squares, snooping, reweighting };

/// The robust loss of a reweighting: Huber's (Eq. M40) or the Danish method's (Eq. M41).
enum class Loss { huber, danish };

[[nodiscard]] constexpr Strategy strategy(Estimator estimator) {
  switch (estimator) {
    case Estimator::lsq:
      return Strategy::least_squares;
    case Estimator::snooping:
      return Strategy::snooping;
    case Estimator::huber:
    case Estimator::danish:
      return Strategy::reweighting;
  }
  return Strategy::least_squares;
}

/// The loss of a reweighting estimator; empty for lsq and snooping.
[[nodiscard]] constexpr std::optional<Loss> loss(Estimator estimator) {
  if (estimator == Estimator::huber) return Loss::huber;
  if (estimator == Estimator::danish) return Loss::danish;
  return std::nullopt;
}

}  // namespace leverarm::estimate
