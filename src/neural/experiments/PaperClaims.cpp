#include "neural/experiments/PaperClaims.h"

#include <stdexcept>

#include "io/JsonFields.h"

namespace autowpt::neural {

namespace {

/// `text` with every "{condition}" replaced by `name`.
std::string withCondition(std::string text, const std::string& name) {
  const std::string mark = "{condition}";
  for (std::size_t at = text.find(mark); at != std::string::npos; at = text.find(mark, at + name.size())) text.replace(at, mark.size(), name);
  return text;
}

}  // namespace

std::vector<PaperClaim> paperClaims(const std::string& experiment, const std::vector<double>& conditions,
                                    std::string (*conditionName)(double)) {
  // The file is part of the program: a fault in it is ours (a test reads every claim).
  const io::OrderedJson file = io::OrderedJson::parse(paperClaimsText());
  const io::OrderedJson& experiments = file.at("experiments");
  std::vector<PaperClaim> claims;
  if (!experiments.contains(experiment) || conditions.empty()) return claims;
  for (const io::OrderedJson& entry : experiments.at(experiment)) {
    PaperClaim claim;
    claim.text = entry.at("text").get<std::string>();
    claim.key = entry.at("key").get<std::string>();
    claim.bestOf = entry.at("best_of").get<bool>();
    claim.source = entry.at("source").get<std::string>();
    if (entry.contains("quote")) claim.quote = file.at("quotes").at(entry.at("quote").get<std::string>()).get<std::string>();
    for (const io::OrderedJson& cell : entry.at("cells")) claim.cells.emplace_back(cell.at(0).get<std::string>(), cell.at(1).get<std::string>());
    if (claim.cells.size() < 2) throw std::logic_error("paper-claims.json: claim " + claim.key + " names fewer than two cells");
    if (!entry.value("every_condition", false)) {
      claim.condition = conditions.front();
      claims.push_back(claim);
      continue;
    }
    for (double c : conditions) {
      PaperClaim at = claim;
      at.condition = c;
      at.text = withCondition(claim.text, conditionName(c));
      at.key = withCondition(claim.key, conditionName(c));
      claims.push_back(std::move(at));
    }
  }
  return claims;
}

}  // namespace autowpt::neural
