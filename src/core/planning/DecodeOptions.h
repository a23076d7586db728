#pragma once
// How a neural planner decodes (docs/model.md, `--decode`): torch-free, so the command line checks a
// --decode before it loads the neural part.

#include <atomic>
#include <cstdint>
#include <string>

namespace autowpt::planning {

struct DecodeOptions {
  bool augment = false;  ///< decode all 8 symmetric transforms of the instance
  int samples = 0;       ///< 0: greedy; K: sample K plans (per transform)
  /// Each view's greedy plan is also decoded route by route (decodeRouteByRoute) and joins the
  /// candidates.
  bool reencode = false;
  /// K > 0: per view, K greedy plans each forced to start at another IoTD (the K the policy
  /// rates highest at the first step, so its own greedy plan is one of them).
  int multistart = 0;
  /// Every candidate plan is cut into routes again by the optimal split of its visiting order
  /// (search/Split.h): never worse. Always on for a model with forced returns.
  bool split = false;
  /// Neural improvement after the plan is built (+resolve:T or +resolve:Xs): T times (or for X
  /// seconds) a random route and the routes whose centroids lie nearest it (about 100 IoTDs
  /// together) are planned again as an instance of their own with the same decode, kept only
  /// when their energy drops.
  int resolveIterations = 0;
  double resolveSeconds = 0.0;
  std::uint64_t seed = 1;
  /// Once true (Ctrl-C), +reencode and +resolve stop and the best plan so far is returned.
  const std::atomic<bool>* stop = nullptr;
};

/// The options of a trained model that `model set` may change (they act at decode time, the
/// weights stay), each with the values it takes: the one list both `model set` and its --help use.
struct ChangeableModelKey {
  const char* key;
  const char* values;
};
inline constexpr ChangeableModelKey kChangeableModelKeys[] = {
    {"local_term", "none|lin|log"},       {"local_k", "K, 1 … 100000"},           {"local_weight", "W, -1000 … 1000"},
    {"esf_n_train", "N, 0 … 10000000"},   {"esf_decoder", "true|false"},          {"sparse_k", "K, 0 … 4096"},
    {"sparse_from_n", "N, 1 … 100000000"}, {"returns", "chosen|forced|implied"},
};

/// Every --decode form in one line: the help of each command that takes --decode and the error
/// of a form that does not parse.
inline constexpr const char* kDecodeForms =
    "greedy, sample:K, aug, aug:K or multistart:K, optionally followed by +multistart:K, +reencode, +split and "
    "+resolve:T (or +resolve:Xs)";

/// "greedy", "sample:K", "aug", "aug:K" or "multistart:K", then optionally "+multistart:K"
/// (after sample/aug), "+reencode" and "+resolve:T" or "+resolve:Xs", in this order, and
/// "+split" anywhere before +resolve (e.g. "aug+multistart:16+reencode", "greedy+split",
/// "aug+resolve:30"); throws InputError naming --decode otherwise.
DecodeOptions parseDecode(const std::string& text);

}  // namespace autowpt::planning
