#pragma once
#include <cstdint>

#include "generate/Presets.h"

namespace autowpt::generate {

/// A random scenario from `settings`: IoTD positions uniform over the region (rounded to 1 cm,
/// or 1e-7° for geodetic presets), data uniform in [dataMbMin, dataMbMax] (rounded to 100 bytes).
/// The same settings and seed give the same scenario on every machine. Throws InputError if the
/// settings make an invalid or unservable scenario.
Scenario generateScenario(const GeneratorSettings& settings, std::uint64_t seed);

}  // namespace autowpt::generate
