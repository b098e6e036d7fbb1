#pragma once
/// @file
/// The one vector kernel of the covariance's column work (Eqs. M21c, M39): sums of a few scaled
/// columns of a tall column-major matrix. Compiled for AVX-512, AVX2 and the baseline x86-64,
/// and chosen when the program starts (GCC's and Clang's target_clones), so that a binary built
/// for any x86-64 uses the vector units of the machine it runs on. A private header of the solver.

#include <cstddef>

namespace leverarm::solve {

/// A column-major matrix's storage: `rows` rows, `stride` between columns.
struct Columns {
  double const* data = nullptr;
  std::ptrdiff_t rows = 0;
  std::ptrdiff_t stride = 0;
};

/// out(:, r) += Σ_c coef(r, c) · Q(:, cols[c]) for r < outputs and c < count, where
/// coef(r, c) = coef[r·coef_r + c·coef_c] and out's columns are `out_stride` apart (Q.rows long).
/// out must not overlap Q.
void add_column_combination(Columns Q, std::ptrdiff_t const* cols, int count, double const* coef,
                            std::ptrdiff_t coef_r, std::ptrdiff_t coef_c, int outputs, double* out,
                            std::ptrdiff_t out_stride);

}  // namespace leverarm::solve
