#pragma once
// CSV fields as RFC 4180 writes them: a field holding a comma, a quote or a line break is
// quoted, its quotes doubled (IoTD ids come from users' files and may hold any of them).

#include <string>
#include <vector>

namespace autowpt::io {

inline std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

/// The fields of one line of numbers and plain names (no quoted fields: the files autowpt
/// writes itself, such as a training log or an experiment's results).
inline std::vector<std::string> splitPlainCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t from = 0;
  for (std::size_t comma; (comma = line.find(',', from)) != std::string::npos; from = comma + 1) fields.push_back(line.substr(from, comma - from));
  fields.push_back(line.substr(from));
  return fields;
}

}  // namespace autowpt::io
