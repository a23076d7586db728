#pragma once
// The one error type for bad input: a file (or other source), the field inside it, the value
// found there and what is wrong. The CLI prints what() as one line and exits with code 2.

#include <stdexcept>
#include <string>

namespace autowpt {

class InputError : public std::runtime_error {
 public:
  /// source: file name; field: path inside it ("uav.speed_mps", "iotds[3].id"), may be empty;
  /// value: the offending value as text, may be empty; problem: what is wrong with it.
  InputError(std::string source, std::string field, std::string value, std::string problem);

  const std::string& source() const { return source_; }
  const std::string& field() const { return field_; }

 private:
  std::string source_;
  std::string field_;
};

/// Makes a value printable on one line: control characters escaped, long text shortened.
std::string printableValue(const std::string& text, std::size_t maxLength = 60);

}  // namespace autowpt
