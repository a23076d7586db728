#pragma once
// Data-parallel training over torch's c10d: W processes, one per rank, meet through
// a TCP store at rank 0's address; each computes the gradients of its shard of the global
// batch, and a sum all-reduce (Gloo for CPU tensors, NCCL for CUDA ones where the build has
// it) gives every rank the global batch's gradient, so all ranks hold the same weights. The
// header keeps c10d out: only Distributed.cpp includes it.

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

namespace autowpt::neural {

struct DistributedOptions {
  int worldSize = 1;
  int rank = 0;
  std::string masterAddress;  ///< rank 0's host (it serves the store there) …
  int masterPort = 0;         ///< … and port
  std::string backend = "auto";  ///< auto | gloo | nccl
  /// How long a rank waits for the others: at the rendezvous and in every collective. A rank
  /// that dies closes its connections, so the others usually stop at once; this bounds a hang.
  double timeoutSeconds = 600.0;
};

/// W and the rendezvous from the flags (`master`: --master ADDR:PORT, empty when not given),
/// else from torchrun's WORLD_SIZE, RANK, MASTER_ADDR, MASTER_PORT; InputError (naming the
/// flag or variable) for a bad or missing value.
DistributedOptions resolveDistributed(DistributedOptions flags, bool worldSizeGiven, bool rankGiven, const std::string& master);

/// The collectives the trainer needs. With one process every call is the identity.
class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const { return 0; }
  virtual int worldSize() const { return 1; }
  /// Sums each tensor over the ranks, in place (float64 or float32; any device).
  virtual void allReduceSum(std::vector<torch::Tensor>& tensors) { (void)tensors; }
  /// Rank 0's bytes on every rank (a checkpoint, a config): ranks need not share a disk.
  virtual std::string shareFromRankZero(const std::string& bytes, const std::string& key) { (void)key; return bytes; }
  /// Every rank gets here before any goes on.
  virtual void barrier() {}
};

/// One process: the identity communicator. Otherwise joins the group (blocking until all W
/// ranks arrived or the timeout passed: then std::runtime_error naming who is missing).
std::unique_ptr<Communicator> connectRanks(const DistributedOptions& options, torch::Device device);

/// A loopback TCP port nobody listens on now (the kernel's pick for a socket bound to port 0),
/// for a local launch of several ranks; another process may take it before the ranks do.
int freeLoopbackPort();

/// The half-open range [first, last) of `count` items that rank `rank` of `worldSize` takes:
/// contiguous, sizes differ by at most one.
std::pair<int, int> shardOf(int count, int rank, int worldSize);

/// One training step over the ranks: sums the gradients of `parameters` (each rank's weighted by
/// `share`, its part of the global rows; none from a rank whose loss was not finite, marked by
/// figures.back() ≠ 0) and the step's `figures`, which it returns summed. One process: the
/// figures as they are.
std::vector<double> sumStepOverRanks(Communicator& ranks, std::vector<torch::Tensor> parameters, double share, std::vector<double> figures);
/// Throws std::logic_error if the ranks' `parameters` differ after epoch `epoch` (they never
/// should: a safety net, once an epoch).
void checkRanksAgree(Communicator& ranks, const std::vector<torch::Tensor>& parameters, int epoch);

}  // namespace autowpt::neural
