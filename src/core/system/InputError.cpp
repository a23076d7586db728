#include "system/InputError.h"

#include <fmt/format.h>

namespace autowpt {

namespace {
std::string composeMessage(const std::string& source, const std::string& field,
                           const std::string& value, const std::string& problem) {
  std::string message = printableValue(source, 200) + ": ";
  if (!field.empty()) message += printableValue(field, 120) + ": ";
  message += problem;
  if (!value.empty()) message += " (value " + printableValue(value) + ")";
  return message;
}
}  // namespace

InputError::InputError(std::string source, std::string field, std::string value,
                       std::string problem)
    : std::runtime_error(composeMessage(source, field, value, problem)),
      source_(std::move(source)),
      field_(std::move(field)) {}

std::string printableValue(const std::string& text, std::size_t maxLength) {
  std::string out;
  for (unsigned char c : text) {
    const bool continuationByte = (c & 0xC0) == 0x80;  // never cut a UTF-8 character
    if (out.size() >= maxLength && !continuationByte) {
      out += fmt::format("... ({} bytes)", text.size());
      break;
    }
    if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace autowpt
