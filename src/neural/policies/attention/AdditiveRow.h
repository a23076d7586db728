#pragma once
// The fast path's additive scores (AdditiveRow.cpp), torch-free.

namespace autowpt::neural {

/// out[r] = v·tanh(ref_r + q) for `rows` rows of ref (rows × d, row-major).
void additiveRowScores(const float* ref, int rows, int d, const float* q, const float* v, float* out);

}  // namespace autowpt::neural
