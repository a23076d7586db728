#pragma once
// The improver settings that bench_cvrplib and bench_anytime both take on their command lines
// (to tune them on the tuning sets), parsed in one place.

#include <cstring>
#include <string>

#include "search/Improver.h"

namespace autowpt::bench {

/// Applies `flag value` to `options` when it is one of the shared improver flags: --neighbours K,
/// --threshold F, --ruin related|strings|mixed, --spread F, --restart-after F, --elite K.
/// False for any other flag (the caller's own).
inline bool parseImproverFlag(const char* flag, const char* value, search::ImproveOptions& options) {
  if (!std::strcmp(flag, "--neighbours")) options.neighbours = std::stoi(value);
  else if (!std::strcmp(flag, "--threshold")) options.initialThreshold = std::stod(value);
  else if (!std::strcmp(flag, "--spread")) options.spreadThreshold = std::stod(value);
  else if (!std::strcmp(flag, "--restart-after")) options.restartAfter = std::stod(value);
  else if (!std::strcmp(flag, "--elite")) options.eliteSize = std::stoi(value);
  else if (!std::strcmp(flag, "--ruin")) {
    const std::string kind = value;
    options.ruin = kind == "strings" ? search::RuinKind::Strings : kind == "mixed" ? search::RuinKind::Mixed : search::RuinKind::Related;
  } else {
    return false;
  }
  return true;
}

}  // namespace autowpt::bench
