#pragma once
// The benchmarks' command lines, read one way. Each bench names its options: `--name VALUE`
// sets one, `--name` alone is a switch, and a word that is not an option is a file where the
// bench takes files. An unknown option, a missing value or a value that does not parse whole
// ("10x", a ruin kind not in its list) is one line on stderr and exit code 2: a figure must never
// be measured under settings other than the ones typed. `--help` lists the options.

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace autowpt::bench {

/// `text`, all of it, as a whole number; else std::invalid_argument.
inline long long parseWhole(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE) throw std::invalid_argument("'" + text + "' is not a whole number");
  return value;
}
inline int parseInt(const std::string& text) {
  const long long value = parseWhole(text);
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
    throw std::invalid_argument("'" + text + "' is out of range");
  return static_cast<int>(value);
}
/// A count: a whole number ≥ 0.
inline std::size_t parseCount(const std::string& text) {
  const long long value = parseWhole(text);
  if (value < 0) throw std::invalid_argument("'" + text + "' is negative");
  return static_cast<std::size_t>(value);
}
/// `text`, all of it, as a finite real number; else std::invalid_argument.
inline double parseReal(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value))
    throw std::invalid_argument("'" + text + "' is not a finite number");
  return value;
}
/// "a,b,c" → each item through `parse`; an empty list or item is refused.
template <class T>
std::vector<T> parseList(const std::string& text, T (*parse)(const std::string&)) {
  std::vector<T> items;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    if (item.empty()) throw std::invalid_argument("'" + text + "' has an empty item");
    items.push_back(parse(item));
    if (comma == std::string::npos) return items;
    begin = comma + 1;
  }
}

class BenchOptions {
 public:
  /// `--name VALUE` calls `set(VALUE)`, which throws (any std::exception) on a bad value.
  BenchOptions& action(std::string name, std::function<void(const std::string&)> set) {
    options_.push_back({std::move(name), std::move(set), nullptr});
    return *this;
  }
  BenchOptions& option(std::string name, int& target) {
    return action(std::move(name), [&target](const std::string& v) { target = parseInt(v); });
  }
  BenchOptions& option(std::string name, std::size_t& target) {
    return action(std::move(name), [&target](const std::string& v) { target = parseCount(v); });
  }
  BenchOptions& option(std::string name, double& target) {
    return action(std::move(name), [&target](const std::string& v) { target = parseReal(v); });
  }
  BenchOptions& option(std::string name, std::string& target) {
    return action(std::move(name), [&target](const std::string& v) { target = v; });
  }
  /// `--name` alone sets `target`.
  BenchOptions& flag(std::string name, bool& target) {
    options_.push_back({std::move(name), nullptr, &target});
    return *this;
  }
  /// Words that are not options are appended to `target` (without this, they are refused).
  BenchOptions& files(std::vector<std::string>& target) {
    files_ = &target;
    return *this;
  }

  /// Reads argv[1…]. −1: go on; else main's exit code (0 after --help, 2 after an error, said
  /// on stderr as "PROGRAM: --name: what is wrong").
  int parse(int argc, char** argv) const {
    const std::string program = programName(argc > 0 ? argv[0] : "bench");
    for (int i = 1; i < argc; ++i) {
      const std::string word = argv[i];
      if (word == "--help" || word == "-h") {
        std::cout << usage(program) << "\n";
        return 0;
      }
      const Option* known = find(word);
      if (!known) {
        if (files_ && word.rfind("-", 0) != 0) {
          files_->push_back(word);
          continue;
        }
        std::cerr << program << ": unknown option " << word << " (--help lists them)\n";
        return 2;
      }
      if (known->flag) {
        *known->flag = true;
        continue;
      }
      if (i + 1 >= argc) {
        std::cerr << program << ": " << word << " needs a value\n";
        return 2;
      }
      try {
        known->set(argv[++i]);
      } catch (const std::exception& e) {
        // The project's InputError already names the option ("--device: …").
        const std::string why = e.what();
        std::cerr << program << ": " << (why.rfind(word + ":", 0) == 0 ? "" : word + ": ") << why << "\n";
        return 2;
      }
    }
    return -1;
  }

  std::string usage(const std::string& program) const {
    std::string text = "usage: " + program;
    for (const Option& o : options_) text += " [" + o.name + (o.flag ? "]" : " VALUE]");
    if (files_) text += " [FILE]...";
    return text + "\n(the top of the bench's source file says what each does)";
  }

 private:
  struct Option {
    std::string name;
    std::function<void(const std::string&)> set;  ///< null for a switch
    bool* flag;                                   ///< the switch's target, else null
  };
  const Option* find(const std::string& name) const {
    for (const Option& o : options_)
      if (o.name == name) return &o;
    return nullptr;
  }
  static std::string programName(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
  }

  std::vector<Option> options_;
  std::vector<std::string>* files_ = nullptr;
};

}  // namespace autowpt::bench
