#pragma once
// The closed-form time allocation of problem P1 (docs/system-model.md) and the UAV's energy accounting.
//
//   g = β0 / H²,  γ = η g² P^T / σ²,  a = P^T + P^H,  b = P^C + P^H
//   x*    = (1 + W0((b·γ/a − 1)/e)) / ln 2          spectral efficiency, bit/s/Hz
//   T^C_i = D_i / (B·x*),  T^E_i = T^C_i·(2^{x*} − 1)/γ,  e_i = a·T^E_i + b·T^C_i
//
// Every time and energy is linear in D_i, so the model stores per-bit factors.

#include "system/Scenario.h"

namespace autowpt {

/// How long the UAV hovers at one IoTD and what that costs.
struct ServiceTimes {
  double wptSeconds = 0.0;      ///< T^E, energy transfer to the IoTD
  double collectSeconds = 0.0;  ///< T^C, data upload from the IoTD
  double energyJ = 0.0;         ///< e_i = (P^T + P^H)·T^E + (P^C + P^H)·T^C
};

class EnergyModel {
 public:
  EnergyModel(const UavSpec& uav, const RadioSpec& radio);

  /// Optimal spectral efficiency x* (bit/s/Hz) of the uplink.
  double spectralEfficiency() const { return spectralEfficiency_; }
  /// Uplink SNR per unit of T^E/T^C, γ.
  double snrFactor() const { return gamma_; }
  /// Hover time split and energy for an IoTD with `dataBits` to upload.
  ServiceTimes service(double dataBits) const;
  /// e_i alone.
  double hoverEnergy(double dataBits) const { return dataBits * energyPerBit_; }
  /// P^F·L/v for a flight of `distanceM`.
  double flightEnergy(double distanceM) const { return distanceM * flightJoulesPerMetre_; }
  double flightJoulesPerMetre() const { return flightJoulesPerMetre_; }
  double flightSeconds(double distanceM) const { return distanceM / speedMps_; }

 private:
  double gamma_;
  double spectralEfficiency_;
  double collectSecondsPerBit_;
  double wptSecondsPerBit_;
  double energyPerBit_;
  double flightJoulesPerMetre_;
  double speedMps_;
};

}  // namespace autowpt
