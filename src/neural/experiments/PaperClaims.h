#pragma once
// The paper's claims that each experiment tests, as data: experiments/paper-claims.json, built
// into the program (PaperClaimsText.cpp.in), read here. Torch-free.

#include <string>
#include <utility>
#include <vector>

namespace autowpt::neural {

struct PaperClaim {
  std::string text;                                        ///< the paper's claim, as the table states it
  std::string key;                                         ///< its entry in summary.json
  double condition = 0.0;                                  ///< the battery it is tested at (0: the preset's)
  std::vector<std::pair<std::string, std::string>> cells;  ///< (name, cell label), the claimed order, least energy first
  bool bestOf = false;                                     ///< the first is claimed best of all, not an order
  std::string source;                                      ///< where the paper makes it (section, table or figure)
  std::string quote;                                       ///< the paper's own words, where its text says it
};

/// The claims `experiment` tests, in the file's order, each at `conditions.front()` or, marked
/// every_condition, once per condition (named by `conditionName`). None for an experiment the
/// file does not list.
std::vector<PaperClaim> paperClaims(const std::string& experiment, const std::vector<double>& conditions,
                                    std::string (*conditionName)(double));

/// The built-in file's text (paper-claims.json).
const char* paperClaimsText();

}  // namespace autowpt::neural
