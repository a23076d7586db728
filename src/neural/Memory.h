#pragma once
// Fresh memory is expensive on the machines we run on: writing into newly mapped pages costs
// far more than the arithmetic (docs/benchmarks.md, "What moves a timing"). Tensors of a few MB are mapped and
// unmapped by malloc on every allocation unless told otherwise; this keeps freed memory in the
// process so the next forward pass reuses warm pages.

namespace autowpt::neural {

/// Idempotent; call before heavy tensor work (planning, training, benchmarks).
void keepFreedMemoryWarm();

}  // namespace autowpt::neural
