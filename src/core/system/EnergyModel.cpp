#include "system/EnergyModel.h"

#include <boost/math/special_functions/lambert_w.hpp>
#include <cmath>
#include <numbers>

namespace autowpt {

EnergyModel::EnergyModel(const UavSpec& uav, const RadioSpec& radio) {
  const double gain = units::dbToLinear(radio.refGainDb) / (uav.altitudeM * uav.altitudeM);
  const double noiseW = units::dbmToWatts(radio.noiseDbm);
  gamma_ = radio.ehEfficiency * gain * gain * uav.wptPowerW / noiseW;
  const double a = uav.wptPowerW + uav.hoverPowerW;
  const double b = uav.collectPowerW + uav.hoverPowerW;

  // KKT optimum of min a·T^E + b·T^C s.t. T^C·B·log2(1 + γ·T^E/T^C) ≥ D. The argument is
  // ≥ −1/e for every b·γ/a > 0, so the principal branch is always defined.
  const double w = boost::math::lambert_w0((b * gamma_ / a - 1.0) / std::numbers::e);
  spectralEfficiency_ = (1.0 + w) / std::numbers::ln2;

  collectSecondsPerBit_ = 1.0 / (radio.bandwidthHz * spectralEfficiency_);
  // 2^x − 1 via expm1 keeps precision when x* is small (weak channels).
  wptSecondsPerBit_ =
      collectSecondsPerBit_ * std::expm1(spectralEfficiency_ * std::numbers::ln2) / gamma_;
  energyPerBit_ = a * wptSecondsPerBit_ + b * collectSecondsPerBit_;
  flightJoulesPerMetre_ = uav.flightPowerW / uav.speedMps;
  speedMps_ = uav.speedMps;
}

ServiceTimes EnergyModel::service(double dataBits) const {
  return ServiceTimes{dataBits * wptSecondsPerBit_, dataBits * collectSecondsPerBit_,
                      dataBits * energyPerBit_};
}

}  // namespace autowpt
