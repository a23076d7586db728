#include "system/EnergyModel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "system/Random.h"

namespace autowpt {
namespace {

/// Direct numerical minimisation of P1, independent of the closed form: for spectral efficiency
/// x the constraint is tight at T^C = D/(B x), T^E = T^C (2^x − 1)/γ, so the energy is
/// D/(B x)·(a (2^x − 1)/γ + b); golden-section search over ln x in long double.
struct NumericOptimum {
  long double x;
  long double energy;
};

NumericOptimum minimiseNumerically(const UavSpec& uav, const RadioSpec& radio, double dataBits) {
  const long double gain = std::pow(10.0L, radio.refGainDb / 10.0L) / (uav.altitudeM * (long double)uav.altitudeM);
  const long double noise = std::pow(10.0L, (radio.noiseDbm - 30.0L) / 10.0L);
  const long double gamma = radio.ehEfficiency * gain * gain * uav.wptPowerW / noise;
  const long double a = uav.wptPowerW + (long double)uav.hoverPowerW;
  const long double b = uav.collectPowerW + (long double)uav.hoverPowerW;
  auto energy = [&](long double lnX) {
    const long double x = std::exp(lnX);
    return dataBits / (radio.bandwidthHz * x) * (a * std::expm1(x * std::log(2.0L)) / gamma + b);
  };
  long double lo = std::log(1e-12L), hi = std::log(2000.0L);
  const long double ratio = (std::sqrt(5.0L) - 1.0L) / 2.0L;
  long double c = hi - ratio * (hi - lo), d = lo + ratio * (hi - lo);
  long double fc = energy(c), fd = energy(d);
  for (int iteration = 0; iteration < 400; ++iteration) {
    if (fc < fd) {
      hi = d; d = c; fd = fc; c = hi - ratio * (hi - lo); fc = energy(c);
    } else {
      lo = c; c = d; fc = fd; d = lo + ratio * (hi - lo); fd = energy(d);
    }
  }
  const long double lnX = (lo + hi) / 2.0L;
  return {std::exp(lnX), energy(lnX)};
}

void expectMatchesNumeric(const UavSpec& uav, const RadioSpec& radio, double dataBits) {
  const EnergyModel model(uav, radio);
  const NumericOptimum numeric = minimiseNumerically(uav, radio, dataBits);
  const double closedForm = model.hoverEnergy(dataBits);
  EXPECT_NEAR(closedForm / static_cast<double>(numeric.energy), 1.0, 1e-9)
      << "D=" << dataBits << " H=" << uav.altitudeM << " PT=" << uav.wptPowerW << " PH=" << uav.hoverPowerW
      << " PC=" << uav.collectPowerW << " B=" << radio.bandwidthHz << " noise=" << radio.noiseDbm
      << " beta0=" << radio.refGainDb << " eta=" << radio.ehEfficiency;
  // The optimum is flat, so x* is only pinned to about √ε of the long double search.
  EXPECT_NEAR(model.spectralEfficiency() / static_cast<double>(numeric.x), 1.0, 1e-6);
  // The hover time split is consistent with the energy: e = a T^E + b T^C.
  const ServiceTimes s = model.service(dataBits);
  const double a = uav.wptPowerW + uav.hoverPowerW, b = uav.collectPowerW + uav.hoverPowerW;
  EXPECT_NEAR((a * s.wptSeconds + b * s.collectSeconds) / s.energyJ, 1.0, 1e-12);
  // And it meets the data constraint T^C B log2(1 + γ T^E / T^C) ≥ D with equality.
  const double uploaded = s.collectSeconds * radio.bandwidthHz *
                          std::log2(1.0 + model.snrFactor() * s.wptSeconds / s.collectSeconds);
  EXPECT_NEAR(uploaded / dataBits, 1.0, 1e-9);
}

TEST(EnergyModel, GivesTheSpecValuesForThePaperPreset) {
  const EnergyModel model(UavSpec{}, RadioSpec{});
  EXPECT_NEAR(model.hoverEnergy(units::mbToBits(0.2)), 9.400337, 1e-6);
  EXPECT_NEAR(model.hoverEnergy(units::mbToBits(0.85)), 39.951433, 1e-6);
  EXPECT_NEAR(model.hoverEnergy(units::mbToBits(1.5)), 70.502528, 1e-6);
}

TEST(EnergyModel, ComputesGammaFromTheChannel) {
  // g = 1e-3 / 20² = 2.5e-6; γ = 0.5 · g² · 0.5 / 1e-14 W = 156.25.
  const EnergyModel model(UavSpec{}, RadioSpec{});
  EXPECT_NEAR(model.snrFactor(), 156.25, 1e-9);
  EXPECT_DOUBLE_EQ(model.flightEnergy(100.0), 750.0);  // 75 W / 10 m/s · 100 m
}

TEST(EnergyModel, MatchesNumericalMinimisationOverDataSizes) {
  for (double kb = 1.0; kb <= 1e5 * 1.0001; kb *= std::sqrt(10.0))  // 1 kB … 100 MB
    expectMatchesNumeric(UavSpec{}, RadioSpec{}, kb * 8e3);
}

TEST(EnergyModel, MatchesNumericalMinimisationAtParameterExtremes) {
  const double data = units::mbToBits(0.85);
  auto check = [&](auto mutate) {
    UavSpec uav;
    RadioSpec radio;
    mutate(uav, radio);
    expectMatchesNumeric(uav, radio, data);
  };
  for (double h : {1.0, 5.0, 100.0, 500.0}) check([&](UavSpec& u, RadioSpec&) { u.altitudeM = h; });
  for (double p : {0.001, 0.1, 10.0, 100.0}) check([&](UavSpec& u, RadioSpec&) { u.wptPowerW = p; });
  for (double p : {0.1, 10.0, 1000.0}) check([&](UavSpec& u, RadioSpec&) { u.hoverPowerW = p; });
  for (double p : {0.0, 0.01, 10.0, 500.0}) check([&](UavSpec& u, RadioSpec&) { u.collectPowerW = p; });
  for (double b : {1e3, 1e5, 1e8, 1e9}) check([&](UavSpec&, RadioSpec& r) { r.bandwidthHz = b; });
  for (double n : {-170.0, -130.0, -80.0, -60.0}) check([&](UavSpec&, RadioSpec& r) { r.noiseDbm = n; });
  for (double g : {-60.0, -45.0, -20.0, -5.0}) check([&](UavSpec&, RadioSpec& r) { r.refGainDb = g; });
  for (double e : {0.01, 0.2, 1.0}) check([&](UavSpec&, RadioSpec& r) { r.ehEfficiency = e; });
}

TEST(EnergyModel, MatchesNumericalMinimisationOverRandomParameterSets) {
  Rng rng(2024);
  auto logUniform = [&](double lo, double hi) { return std::exp(rng.uniform(std::log(lo), std::log(hi))); };
  for (int trial = 0; trial < 300; ++trial) {
    UavSpec uav;
    RadioSpec radio;
    uav.altitudeM = logUniform(2.0, 300.0);
    uav.wptPowerW = logUniform(0.01, 50.0);
    uav.hoverPowerW = logUniform(1.0, 800.0);
    uav.collectPowerW = logUniform(0.001, 20.0);
    radio.bandwidthHz = logUniform(1e4, 1e9);
    radio.noiseDbm = rng.uniform(-150.0, -70.0);
    radio.refGainDb = rng.uniform(-50.0, -10.0);
    radio.ehEfficiency = rng.uniform(0.05, 1.0);
    expectMatchesNumeric(uav, radio, logUniform(8e3, 8e8));
  }
}

TEST(EnergyModel, ScalesLinearlyWithData) {
  const EnergyModel model(UavSpec{}, RadioSpec{});
  const ServiceTimes one = model.service(1e6), ten = model.service(1e7);
  EXPECT_NEAR(ten.energyJ / one.energyJ, 10.0, 1e-12);
  EXPECT_NEAR(ten.wptSeconds / one.wptSeconds, 10.0, 1e-12);
  EXPECT_EQ(model.service(0.0).energyJ, 0.0);
}

}  // namespace
}  // namespace autowpt
