// The column kernel (Eqs. M21c, M39), compiled for several instruction sets (target_clones).
#include "column_kernel.hpp"

namespace leverarm::solve {

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LEVERARM_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define LEVERARM_SANITIZED 1
#endif

#if defined(__x86_64__) && defined(__GNUC__) && !defined(LEVERARM_SANITIZED)
// Three builds of the loop below: the vectorizer emits 8-, 4- and 2-wide code (docs/performance.md,
// at 500 stations). This file is compiled without floating-point contraction
// (src/CMakeLists.txt), so each clone rounds o + a·q the same way: the same numbers on every
// machine. The sanitizer builds keep one, which they instrument.
#define LEVERARM_VECTOR_CLONES [[gnu::target_clones("avx512f", "avx2", "default")]]
#else
#define LEVERARM_VECTOR_CLONES
#endif

LEVERARM_VECTOR_CLONES
void add_column_combination(Columns Q, std::ptrdiff_t const* cols, int count, double const* coef,
                            std::ptrdiff_t coef_r, std::ptrdiff_t coef_c, int outputs, double* out,
                            std::ptrdiff_t out_stride) {
  if (Q.rows == 3) {  // one sensor's x, y, z rows: the vector loop's set-up would exceed its work
    for (int r = 0; r < outputs; ++r) {
      double* __restrict o = out + r * out_stride;
      for (int c = 0; c < count; ++c) {
        double const a = coef[r * coef_r + c * coef_c];
        double const* __restrict q = Q.data + cols[c] * Q.stride;
        o[0] += a * q[0];
        o[1] += a * q[1];
        o[2] += a * q[2];
      }
    }
    return;
  }
  for (int r = 0; r < outputs; ++r) {
    double* __restrict o = out + r * out_stride;
    for (int c = 0; c < count; ++c) {
      double const a = coef[r * coef_r + c * coef_c];
      double const* __restrict q = Q.data + cols[c] * Q.stride;
      for (std::ptrdiff_t i = 0; i < Q.rows; ++i) o[i] += a * q[i];
    }
  }
}

}  // namespace leverarm::solve
