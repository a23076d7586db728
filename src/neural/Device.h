#pragma once
// The compute device a command names (--device cpu|cuda).

#include <torch/torch.h>

#include <string>

namespace autowpt::neural {

/// cpu, or cuda when this LibTorch and machine have it; InputError naming --device otherwise.
torch::Device deviceByName(const std::string& name);

/// T compute threads for this process's planning and training (0: leave the defaults): LibTorch's
/// intra-op threads and the BLAS's own pool. OpenBLAS keeps one pool for the process, sized to
/// the cores unless told: callers on several threads (Python threads each planning) then fight
/// over it (4 threads: 30× slower than one), so T = 1 makes every call single-threaded.
void useComputeThreads(int threads);

/// Drops LibTorch's "is in beta" notices from stderr (once per process; other warnings pass).
void quietBetaNotices();

}  // namespace autowpt::neural
