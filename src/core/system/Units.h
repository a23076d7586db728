#pragma once
// Unit conversions between the file units named in field names (MB, mAh, dBm, dB) and the SI
// units used everywhere inside the code (bit, J, W).

#include <cmath>

namespace autowpt::units {

/// 1 MB = 10^6 bytes = 8·10^6 bit (docs/system-model.md, "Units").
inline constexpr double kBitsPerMb = 8e6;
/// 1 mAh at V volts = 3.6·V J.
inline constexpr double kJoulesPerMahVolt = 3.6;

inline double mbToBits(double mb) { return mb * kBitsPerMb; }
inline double bitsToMb(double bits) { return bits / kBitsPerMb; }
inline double batteryJoules(double mah, double volts) { return mah * volts * kJoulesPerMahVolt; }
/// dBm → W: P[W] = 10^((dBm − 30)/10).
inline double dbmToWatts(double dbm) { return std::pow(10.0, (dbm - 30.0) / 10.0); }
/// dB → linear power ratio.
inline double dbToLinear(double db) { return std::pow(10.0, db / 10.0); }

}  // namespace autowpt::units
