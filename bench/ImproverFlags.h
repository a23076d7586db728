#pragma once
// The improver settings that bench_cvrplib and bench_anytime both take on their command lines
// (to tune them on the tuning sets), declared in one place.

#include <stdexcept>
#include <string>

#include "BenchOptions.h"
#include "search/Improver.h"

namespace autowpt::bench {

/// The shared improver options, applied to `settings`: --neighbours K (at every route length:
/// ImproveOptions::shortRouteNeighbours off), --threshold F, --spread F,
/// --restart-after F, --elite K, --ruin related|strings|mixed (another kind is refused),
/// --search-threads K (ImproveOptions::threads: searches side by side), --epoch S (the
/// shortest epoch), --epoch-share F (of the limit), --side-by-side-from N (the fewest IoTDs).
inline void addImproverOptions(BenchOptions& options, search::ImproveOptions& settings) {
  options.action("--neighbours", [&settings](const std::string& k) {
           settings.neighbours = parseInt(k);
           settings.shortRouteNeighbours = 0;  // K at every route length
         })
      .option("--threshold", settings.initialThreshold)
      .option("--spread", settings.spreadThreshold)
      .option("--restart-after", settings.restartAfter)
      .option("--elite", settings.eliteSize)
      .option("--search-threads", settings.threads)
      .option("--epoch", settings.epochSeconds)
      .option("--epoch-share", settings.epochShare)
      .option("--side-by-side-from", settings.fewestClientsSideBySide)
      .action("--ruin", [&settings](const std::string& kind) {
        if (kind == "related") settings.ruin = search::RuinKind::Related;
        else if (kind == "strings") settings.ruin = search::RuinKind::Strings;
        else if (kind == "mixed") settings.ruin = search::RuinKind::Mixed;
        else throw std::invalid_argument("'" + kind + "' is not related, strings or mixed");
      });
}

}  // namespace autowpt::bench
