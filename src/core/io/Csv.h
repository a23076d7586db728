#pragma once
// CSV fields as RFC 4180 writes them: a field holding a comma, a quote or a line break is
// quoted, its quotes doubled (IoTD ids come from users' files and may hold any of them).

#include <string>

namespace autowpt::io {

inline std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace autowpt::io
