#include "planning/DecodeOptions.h"

#include <charconv>
#include <vector>

#include "system/InputError.h"

namespace autowpt::planning {

namespace {

/// The count of "kind:K"; InputError naming the whole --decode text otherwise.
int countOf(const std::string& count, const std::string& text) {
  int k = 0;
  const auto [end, error] = std::from_chars(count.data(), count.data() + count.size(), k);
  if (error != std::errc() || end != count.data() + count.size() || k < 1 || k > 100000)
    throw InputError("--decode", "", text, "the count must be a whole number from 1 to 100000");
  return k;
}

}  // namespace

DecodeOptions parseDecode(const std::string& text) {
  const std::string forms = std::string("must be ") + kDecodeForms;
  DecodeOptions options;
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t plus = text.find('+', start);
    parts.push_back(text.substr(start, plus == std::string::npos ? std::string::npos : plus - start));
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::string& part = parts[p];
    const auto colon = part.find(':');
    const std::string kind = part.substr(0, colon), count = colon == std::string::npos ? "" : part.substr(colon + 1);
    if (colon != std::string::npos && count.empty()) throw InputError("--decode", "", text, forms);
    const bool resolving = options.resolveIterations > 0 || options.resolveSeconds > 0.0;
    if (kind == "resolve" && p > 0 && !resolving && p + 1 == parts.size()) {
      if (count.empty()) throw InputError("--decode", "", text, "resolve needs a budget (resolve:T or resolve:Xs)");
      if (count.back() == 's') {
        double seconds = 0.0;
        const auto [end, error] = std::from_chars(count.data(), count.data() + count.size() - 1, seconds);
        if (error != std::errc() || end != count.data() + count.size() - 1 || !(seconds > 0.0) || seconds > 86400.0)
          throw InputError("--decode", "", text, "resolve:Xs needs seconds between 0 and 86400");
        options.resolveSeconds = seconds;
      } else {
        options.resolveIterations = countOf(count, text);
      }
    } else if (kind == "split" && p > 0 && count.empty() && !options.split && !resolving) {
      options.split = true;
    } else if (kind == "reencode" && p > 0 && count.empty() && !options.reencode && !resolving) {
      options.reencode = true;
    } else if (kind == "multistart" && options.multistart == 0 && !options.reencode && !resolving) {
      if (count.empty()) throw InputError("--decode", "", text, "multistart needs a count (multistart:K)");
      options.multistart = countOf(count, text);
    } else if (p == 0 && (kind == "greedy" || kind == "sample" || kind == "aug")) {
      options.augment = kind == "aug";
      if (kind == "sample" && count.empty()) throw InputError("--decode", "", text, "sample needs a count (sample:K)");
      if (kind == "greedy" && !count.empty()) throw InputError("--decode", "", text, "greedy takes no count");
      if (!count.empty()) options.samples = countOf(count, text);
    } else {
      throw InputError("--decode", "", text, forms);
    }
  }
  return options;
}

}  // namespace autowpt::planning
