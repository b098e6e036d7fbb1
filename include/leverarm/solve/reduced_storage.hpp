#pragma once
/// @file
/// How the reduced normal system of an adjustment is stored and factorized (Eq. M18d): the one
/// choice of the solver's internals that a caller may force (SolveOptions::reduced_storage).

namespace leverarm::solve {

/// How the reduced system is factorized: by the predicted cost (docs/performance.md), or forced.
enum class ReducedStorage { automatic, dense, sparse };

}  // namespace leverarm::solve
