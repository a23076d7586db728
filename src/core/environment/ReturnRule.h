#pragma once
// Who decides when a UAV goes back to the depot: part of the environment's rule (the mask and
// the step), chosen by a model (ModelConfig::returns) or by Python's Env (the paper's).

namespace autowpt {

enum class ReturnRule {
  Chosen,  ///< the paper's: the depot is a choice whenever the UAV is away from it
  Forced,  ///< the depot only when no unserved IoTD fits the storage and battery left
  Implied  ///< never chosen: an IoTD that does not fit is reached through the depot (a fresh UAV)
};

}  // namespace autowpt
