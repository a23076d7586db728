#pragma once
// Strict reading of JSON objects: every field is checked for presence and type, unknown fields
// are refused, and every error is an InputError naming the file and the field path.

#include <nlohmann/json.hpp>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace autowpt::io {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

/// Parses `text`; a syntax error becomes an InputError with line and column.
Json parseJson(const std::string& text, const std::string& source);

/// Dumps `value` for people and diffs: an object or array whose members are all scalars goes on
/// one line, anything else one member per line (one space of indent per level).
std::string dumpReadable(const OrderedJson& value, int indent = 0);

/// Name of a JSON value's type for messages ("string", "number", ...).
std::string jsonTypeName(const Json& value);

class ObjectReader {
 public:
  /// `path` is where the object sits in the file ("uav", "iotds[3]"); empty for the top level.
  ObjectReader(const Json& value, const std::string& source, std::string path);

  bool has(std::string_view key) const;
  const Json& required(std::string_view key) const;
  double number(std::string_view key) const;
  std::optional<double> optionalNumber(std::string_view key) const;
  /// A number, or +infinity where the file has `null` (an unlimited quantity).
  double numberOrUnlimited(std::string_view key) const;
  std::string string(std::string_view key) const;
  std::optional<std::string> optionalString(std::string_view key) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::int64_t integer(std::string_view key) const;
  /// An integer in [lo, hi], or `fallback` where the key is absent.
  int integerIn(std::string_view key, int fallback, int lo, int hi) const;
  ObjectReader object(std::string_view key) const;
  const Json& array(std::string_view key) const;
  /// Refuses any key not in `known`.
  void allowOnly(std::initializer_list<std::string_view> known) const;

  std::string fieldPath(std::string_view key) const;
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  [[noreturn]] void fail(std::string_view key, const std::string& value, const std::string& why) const;

 private:
  double asNumber(std::string_view key, const Json& value) const;
  const Json& object_;
  std::string source_;
  std::string path_;
};

}  // namespace autowpt::io
