#include "neural/training/Distributed.h"

#include <fmt/format.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#ifdef AUTOWPT_WITH_NCCL
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include <chrono>
#include <cstdlib>
#include <stdexcept>

#include "neural/TorchCompat.h"
#include "system/InputError.h"

namespace autowpt::neural {

namespace {

int integerFrom(const std::string& text, const std::string& what, int lo, int hi) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || value < lo || value > hi)
    throw InputError(what, "", text, fmt::format("must be an integer from {} to {}", lo, hi));
  return static_cast<int>(value);
}

const char* environment(const char* name) {
  const char* value = std::getenv(name);
  return value && *value ? value : nullptr;
}

std::chrono::milliseconds millis(double seconds) { return std::chrono::milliseconds(static_cast<long long>(seconds * 1000.0)); }

/// W > 1: a c10d process group. Gloo moves CPU tensors (CUDA ones through the host); NCCL,
/// where the build has it, moves CUDA tensors where they are.
class GroupCommunicator : public Communicator {
 public:
  GroupCommunicator(const DistributedOptions& o, torch::Device device, bool nccl) : options_(o), device_(device), nccl_(nccl) {
    c10d::TCPStoreOptions storeOptions;
    storeOptions.port = static_cast<std::uint16_t>(o.masterPort);
    storeOptions.isServer = o.rank == 0;
    storeOptions.numWorkers = static_cast<std::size_t>(o.worldSize);
    storeOptions.waitWorkers = true;
    storeOptions.timeout = millis(o.timeoutSeconds);
    try {
      store_ = c10::make_intrusive<c10d::TCPStore>(o.masterAddress, storeOptions);
      if (nccl_) {
#ifdef AUTOWPT_WITH_NCCL
        auto groupOptions = c10d::ProcessGroupNCCL::Options::create();
        groupOptions->timeout = millis(o.timeoutSeconds);
        group_ = c10::make_intrusive<c10d::ProcessGroupNCCL>(store_, o.rank, o.worldSize, groupOptions);
#endif
      } else {
        auto groupOptions = c10d::ProcessGroupGloo::Options::create(millis(o.timeoutSeconds));
        groupOptions->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(o.rank == 0 ? o.masterAddress : hostForPeers()));
        groupOptions->threads = 1;
        group_ = c10::make_intrusive<c10d::ProcessGroupGloo>(store_, o.rank, o.worldSize, groupOptions);
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("rank {} of {}: the ranks did not all meet at {}:{} within {} s ({}); start every rank "
                                           "with the same --world-size and --master",
                                           o.rank, o.worldSize, o.masterAddress, o.masterPort, o.timeoutSeconds, firstLine(e.what())));
    }
  }
  int rank() const override { return options_.rank; }
  int worldSize() const override { return options_.worldSize; }

  void allReduceSum(std::vector<torch::Tensor>& tensors) override {
    if (nccl_) {  // NCCL sums device tensors in place
      for (auto& t : tensors) {
        std::vector<torch::Tensor> one{t};
        collective("all-reduce", [&] { return group_->allreduce(one); });
      }
      return;
    }
    // Gloo's CPU path: CUDA tensors are summed on the host and copied back.
    std::vector<torch::Tensor> host;
    for (const auto& t : tensors) host.push_back(t.device().is_cpu() ? t.contiguous() : t.to(torch::kCPU).contiguous());
    for (auto& t : host) {  // Gloo wants one dtype per call: one call per tensor
      std::vector<torch::Tensor> one{t};
      collective("all-reduce", [&] { return group_->allreduce(one); });
    }
    for (std::size_t i = 0; i < tensors.size(); ++i)
      if (!tensors[i].device().is_cpu() || !tensors[i].is_contiguous()) tensors[i].copy_(host[i]);
  }

  std::string shareFromRankZero(const std::string& bytes, const std::string& key) override {
    const std::string name = "autowpt/" + key;
    try {
      if (options_.rank == 0) store_->set(name, std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
      const std::vector<std::uint8_t> got = store_->get(name);  // waits for rank 0's set
      return std::string(got.begin(), got.end());
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("rank {}: rank 0 did not share {} ({})", options_.rank, key, firstLine(e.what())));
    }
  }

  void barrier() override {
    std::vector<torch::Tensor> one{torch::ones({1}, torch::TensorOptions(torch::kFloat64).device(nccl_ ? device_ : torch::Device(torch::kCPU)))};
    collective("barrier", [&] { return group_->allreduce(one); });
  }

 private:
  template <typename Start>
  void collective(const char* what, Start&& start) {
    try {
      start()->wait(millis(options_.timeoutSeconds));
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("rank {} of {}: the {} failed, most likely because another rank stopped ({}); restart "
                                           "every rank with --resume to continue from the last checkpoint",
                                           options_.rank, options_.worldSize, what, firstLine(e.what())));
    }
  }
  /// This machine's name as the other ranks reach it: the master's own address when it is the
  /// loopback (one machine), else the host name.
  std::string hostForPeers() const {
    if (options_.masterAddress == "127.0.0.1" || options_.masterAddress == "localhost") return options_.masterAddress;
    char name[256] = {};
    return ::gethostname(name, sizeof name - 1) == 0 ? std::string(name) : options_.masterAddress;
  }
  static std::string firstLine(const std::string& text) { return text.substr(0, text.find('\n')); }

  DistributedOptions options_;
  torch::Device device_;
  bool nccl_;
  c10::intrusive_ptr<c10d::Store> store_;
  c10::intrusive_ptr<compat::CollectiveBackend> group_;
};

}  // namespace

DistributedOptions resolveDistributed(DistributedOptions o, bool worldSizeGiven, bool rankGiven, const std::string& master) {
  const bool masterGiven = !master.empty();
  if (masterGiven) {
    const auto colon = master.rfind(':');
    if (colon == std::string::npos || colon == 0) throw InputError("--master", "", master, "must be ADDR:PORT");
    o.masterAddress = master.substr(0, colon);
    try {
      o.masterPort = integerFrom(master.substr(colon + 1), "--master", 1, 65535);
    } catch (const InputError&) {
      throw InputError("--master", "", master, "must be ADDR:PORT with a port from 1 to 65535");
    }
  }
  if (!worldSizeGiven)
    if (const char* w = environment("WORLD_SIZE")) o.worldSize = integerFrom(w, "WORLD_SIZE", 1, 65536);
  if (!rankGiven)
    if (const char* r = environment("RANK")) o.rank = integerFrom(r, "RANK", 0, 65535);
  if (!masterGiven) {
    const char* address = environment("MASTER_ADDR");
    const char* port = environment("MASTER_PORT");
    if (address) o.masterAddress = address;
    if (port) o.masterPort = integerFrom(port, "MASTER_PORT", 1, 65535);
  }
  if (o.worldSize < 1) throw InputError("--world-size", "", std::to_string(o.worldSize), "must be at least 1");
  if (o.rank < 0 || o.rank >= o.worldSize)
    throw InputError("--rank", "", std::to_string(o.rank), fmt::format("must be from 0 to {} (world size {})", o.worldSize - 1, o.worldSize));
  if (o.worldSize > 1 && (o.masterAddress.empty() || o.masterPort < 1 || o.masterPort > 65535))
    throw InputError("--master", "", o.masterAddress.empty() ? "" : fmt::format("{}:{}", o.masterAddress, o.masterPort),
                     "is required with more than one rank: ADDR:PORT of rank 0 (or MASTER_ADDR and MASTER_PORT)");
  if (!(o.timeoutSeconds > 0.0 && o.timeoutSeconds <= 86400.0))
    throw InputError("--dist-timeout", "", fmt::format("{}", o.timeoutSeconds), "must be from 0 to 86400 seconds");
  if (o.backend != "auto" && o.backend != "gloo" && o.backend != "nccl")
    throw InputError("--backend", "", o.backend, "must be auto, gloo or nccl");
  return o;
}

std::unique_ptr<Communicator> connectRanks(const DistributedOptions& o, torch::Device device) {
  // NCCL needs a CUDA LibTorch built with it and cmake -DAUTOWPT_WITH_NCCL=ON; without it,
  // `nccl` is refused and `auto` with CUDA tensors sums them through the host with Gloo.
#ifdef AUTOWPT_WITH_NCCL
  const bool haveNccl = true;
#else
  const bool haveNccl = false;
#endif
  if (o.backend == "nccl" && !haveNccl)
    throw InputError("--backend", "", "nccl", "is not in this build (configure a CUDA LibTorch with -DAUTOWPT_WITH_NCCL=ON): use gloo");
  if (o.backend == "nccl" && !device.is_cuda()) throw InputError("--backend", "", "nccl", "needs --device cuda");
  if (o.worldSize == 1) return std::make_unique<Communicator>();
  const bool nccl = o.backend == "nccl" || (o.backend == "auto" && haveNccl && device.is_cuda());
  return std::make_unique<GroupCommunicator>(o, device, nccl);
}

int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t length = sizeof address;
  const bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok) throw std::runtime_error("no free loopback port");
  return ntohs(address.sin_port);
}

std::pair<int, int> shardOf(int count, int rank, int worldSize) {
  const auto first = static_cast<long long>(count) * rank / worldSize, last = static_cast<long long>(count) * (rank + 1) / worldSize;
  return {static_cast<int>(first), static_cast<int>(last)};
}

std::vector<double> sumStepOverRanks(Communicator& ranks, std::vector<torch::Tensor> parameters, double share, std::vector<double> figures) {
  if (ranks.worldSize() == 1) return figures;  // one process: its gradients are the batch's
  // One flat buffer of every gradient, weighted by this rank's share (zero after a non-finite
  // loss), and the step's figures beside it: two tensors summed over the ranks.
  const bool finite = figures.back() == 0.0;
  std::vector<torch::Tensor> flat;
  for (torch::Tensor& p : parameters) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    flat.push_back(finite ? p.grad().reshape({-1}) * share : torch::zeros({p.numel()}, p.options()));
  }
  std::vector<torch::Tensor> buffers{torch::cat(flat), torch::tensor(figures, torch::kFloat64)};
  ranks.allReduceSum(buffers);
  std::int64_t offset = 0;
  for (torch::Tensor& p : parameters) {
    p.mutable_grad().copy_(buffers[0].narrow(0, offset, p.numel()).view_as(p));
    offset += p.numel();
  }
  std::vector<double> summed(figures.size());
  for (std::size_t i = 0; i < summed.size(); ++i) summed[i] = buffers[1][static_cast<std::int64_t>(i)].item<double>();
  return summed;
}

void checkRanksAgree(Communicator& ranks, const std::vector<torch::Tensor>& parameters, int epoch) {
  if (ranks.worldSize() == 1) return;
  // Each rank's weight checksum c, and c²: the ranks agree when W·Σc² = (Σc)², i.e. every c is the same.
  torch::NoGradGuard noGrad;
  double c = 0.0;
  for (const torch::Tensor& p : parameters) {
    const torch::Tensor wide = p.to(torch::kFloat64);
    c += wide.square().sum().item<double>() + wide.sum().item<double>();
  }
  std::vector<torch::Tensor> sums{torch::tensor({c, c * c}, torch::kFloat64)};
  ranks.allReduceSum(sums);
  const double W = ranks.worldSize(), total = sums[0][0].item<double>(), squares = sums[0][1].item<double>();
  if (W * squares - total * total > 1e-12 * (W * squares + 1.0))
    throw std::logic_error(fmt::format("rank {}: the ranks' weights differ after epoch {} (a bug: please report it)", ranks.rank(), epoch));
}

}  // namespace autowpt::neural
