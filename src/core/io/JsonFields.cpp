#include "io/JsonFields.h"

#include <fmt/format.h>

#include <cmath>
#include <unordered_set>
#include <vector>

#include "system/InputError.h"

namespace autowpt::io {

namespace {

/// A SAX pass that only watches keys: nlohmann keeps the last of two equal keys without a
/// word, and a file that says a thing twice is ambiguous, so it is refused, naming the key's
/// path ("uav.speed_mps", "iotds[2].id"). (The DOM parser's callback form would do the same in
/// one pass, but its end_object scans the parent for discarded values: quadratic in the IoTDs,
/// 270 s for a million.)
class DuplicateKeyCheck : public nlohmann::json_sax<Json> {
 public:
  explicit DuplicateKeyCheck(const std::string& source) : source_(source) {}
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    frames_.push_back({true, {}, {}, 0});
    return true;
  }
  bool key(string_t& key) override {
    Frame& top = frames_.back();
    top.key = key;
    if (!top.keys.insert(key).second) throw InputError(source_, path(), "", "appears twice in one object (each key must be given once)");
    return true;
  }
  bool end_object() override { return end(); }
  bool start_array(std::size_t) override {
    frames_.push_back({false, {}, {}, 0});
    return true;
  }
  bool end_array() override { return end(); }
  // Syntax errors are the DOM parser's to report (its messages say where).
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  struct Frame {
    bool object;
    std::unordered_set<std::string> keys;
    std::string key;
    std::size_t index;
  };
  bool value() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
    return true;
  }
  bool end() {
    frames_.pop_back();
    return value();
  }
  std::string path() const {
    std::string out;
    for (const Frame& f : frames_) out += f.object ? (out.empty() ? "" : ".") + f.key : fmt::format("[{}]", f.index);
    return out;
  }
  const std::string& source_;
  std::vector<Frame> frames_;
};

}  // namespace

Json parseJson(const std::string& text, const std::string& source) {
  // nlohmann's lexer takes a NUL byte for the end of input: what follows would go unread.
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(source, "", "", fmt::format("is not valid JSON: a NUL byte at offset {}", nul));
  DuplicateKeyCheck duplicates(source);
  Json::sax_parse(text, &duplicates);
  try {
    return Json::parse(text);
  } catch (const Json::exception& error) {
    // nlohmann prefixes "[json.exception.parse_error.101] "; the rest is the useful part.
    std::string what = error.what();
    if (auto close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != std::string::npos)
      what = what.substr(close + 2);
    throw InputError(source, "", "", "is not valid JSON: " + what);
  }
}

std::string dumpReadable(const OrderedJson& value, int indent) {
  if (!value.is_structured()) return value.dump();
  const bool isObject = value.is_object();
  const char* open = isObject ? "{" : "[";
  const char* close = isObject ? "}" : "]";
  std::string out = open;
  if (value.empty()) return out.append(close);
  bool flat = true;
  for (const auto& member : value) flat = flat && !member.is_structured();
  bool first = true;
  for (const auto& [key, member] : value.items()) {
    if (!first) out.append(flat ? ", " : ",");
    if (!flat) out.append("\n").append(static_cast<std::size_t>(indent) + 1, ' ');
    if (isObject) out += OrderedJson(key).dump() + ": ";
    out += dumpReadable(member, indent + 1);
    first = false;
  }
  if (!flat) out.append("\n").append(static_cast<std::size_t>(indent), ' ');
  return out.append(close);
}

std::string jsonTypeName(const Json& value) {
  if (value.is_number()) return "a number";
  if (value.is_object()) return "an object";
  if (value.is_array()) return "an array";
  if (value.is_boolean()) return "a boolean";
  return value.is_null() ? "null" : "a string";
}

namespace {
std::string shortDump(const Json& value) {
  if (value.is_string()) return "\"" + value.get_ref<const std::string&>() + "\"";
  if (value.is_object()) return "{...}";
  if (value.is_array()) return "[...]";
  return value.dump();
}
}  // namespace

ObjectReader::ObjectReader(const Json& value, const std::string& source, std::string path)
    : object_(value), source_(source), path_(std::move(path)) {
  if (!value.is_object())
    throw InputError(source_, path_.empty() ? "(top level)" : path_, shortDump(value),
                     fmt::format("must be an object, not {}", jsonTypeName(value)));
}

std::string ObjectReader::fieldPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void ObjectReader::fail(std::string_view key, const std::string& value, const std::string& why) const {
  throw InputError(source_, fieldPath(key), value, why);
}

bool ObjectReader::has(std::string_view key) const { return object_.contains(key); }

const Json& ObjectReader::required(std::string_view key) const {
  auto it = object_.find(key);
  if (it == object_.end()) fail(key, "", "is missing");
  return *it;
}

double ObjectReader::asNumber(std::string_view key, const Json& value) const {
  if (!value.is_number())
    fail(key, shortDump(value), fmt::format("must be a number, not {}", jsonTypeName(value)));
  const double number = value.get<double>();
  if (!std::isfinite(number)) fail(key, value.dump(), "must be a finite number");
  return number;
}

double ObjectReader::number(std::string_view key) const { return asNumber(key, required(key)); }

std::optional<double> ObjectReader::optionalNumber(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return asNumber(key, object_.at(key));
}

double ObjectReader::numberOrUnlimited(std::string_view key) const {
  const Json& value = required(key);
  if (value.is_null()) return std::numeric_limits<double>::infinity();
  return asNumber(key, value);
}

std::string ObjectReader::string(std::string_view key) const {
  const Json& value = required(key);
  if (!value.is_string())
    fail(key, shortDump(value), fmt::format("must be a string, not {}", jsonTypeName(value)));
  return value.get<std::string>();
}

std::optional<std::string> ObjectReader::optionalString(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return string(key);
}

bool ObjectReader::boolean(std::string_view key, bool fallback) const {
  if (!has(key)) return fallback;
  const Json& value = object_.at(key);
  if (!value.is_boolean())
    fail(key, shortDump(value), fmt::format("must be true or false, not {}", jsonTypeName(value)));
  return value.get<bool>();
}

std::int64_t ObjectReader::integer(std::string_view key) const {
  const Json& value = required(key);
  if (!value.is_number_integer())
    fail(key, shortDump(value), "must be an integer");
  if (value.is_number_unsigned() && value.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
    fail(key, value.dump(), "is too large");
  return value.get<std::int64_t>();
}

int ObjectReader::integerIn(std::string_view key, int fallback, int lo, int hi) const {
  if (!has(key)) return fallback;
  // A whole number written as a float (1e9, 5.0) is a number out of range or in it, not a
  // type error: the message says the range either way.
  const Json& value = required(key);
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (!std::isfinite(d) || d != std::floor(d) || d < lo || d > hi)
      fail(key, shortDump(value), fmt::format("must be an integer between {} and {}", lo, hi));
    return static_cast<int>(d);
  }
  const std::int64_t v = integer(key);
  if (v < lo || v > hi) fail(key, std::to_string(v), fmt::format("must be between {} and {}", lo, hi));
  return static_cast<int>(v);
}

ObjectReader ObjectReader::object(std::string_view key) const {
  return ObjectReader(required(key), source_, fieldPath(key));
}

const Json& ObjectReader::array(std::string_view key) const {
  const Json& value = required(key);
  if (!value.is_array())
    fail(key, shortDump(value), fmt::format("must be an array, not {}", jsonTypeName(value)));
  return value;
}

void ObjectReader::allowOnly(std::initializer_list<std::string_view> known) const {
  for (const auto& [key, value] : object_.items()) {
    bool isKnown = false;
    for (std::string_view k : known) isKnown = isKnown || k == key;
    if (!isKnown) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(key, "", "is not a known field (known: " + list + ")");
    }
  }
}

}  // namespace autowpt::io
