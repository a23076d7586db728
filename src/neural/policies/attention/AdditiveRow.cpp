// The additive scores of the fast CPU path, v·tanh(ref_r + q) per row: most of a pointer
// network's decoding time. Compiled on its own with -ffast-math and OpenMP SIMD (CMakeLists),
// so that tanhf is glibc's vectorised one (libmvec, within 4 ulp as the batched path's tanh is
// within 1): its own file, without LibTorch headers, so nothing else gets those flags.

#include "neural/policies/attention/AdditiveRow.h"

#include <cmath>
#include <cstddef>

namespace autowpt::neural {

void additiveRowScores(const float* ref, int rows, int d, const float* q, const float* v, float* out) {
  for (int r = 0; r < rows; ++r) {
    const float* e = ref + static_cast<std::ptrdiff_t>(r) * d;
    float total = 0.0f;
#pragma omp simd reduction(+ : total)
    for (int k = 0; k < d; ++k) total += v[k] * tanhf(e[k] + q[k]);
    out[r] = total;
  }
}

}  // namespace autowpt::neural
