#pragma once
// A module holder of an abstract interface (Encoder, Decoder, Glimpse, …) around one of its
// implementations. ModuleHolder's forwarding constructor would try to construct the abstract
// type from a shared_ptr of the derived one, so the pointer is converted first.

#include <torch/torch.h>

#include <memory>
#include <utility>

namespace autowpt::neural {

template <typename Holder, typename Impl, typename... Args>
Holder holderOf(Args&&... args) {
  std::shared_ptr<typename Holder::ContainedType> module = std::make_shared<Impl>(std::forward<Args>(args)...);
  return Holder(std::move(module));
}

}  // namespace autowpt::neural
