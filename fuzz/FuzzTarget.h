#pragma once
// What every harness shares: the input as text, and the rule that bad input may only ever be
// refused with an InputError (exit code 2 in the CLI). Any other exception is a finding: the
// CLI would report it as an internal error (exit 3), so the harness aborts and libFuzzer
// keeps the input. Crashes, hangs and sanitizer reports are findings by themselves.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "system/InputError.h"

namespace autowpt::fuzz {

template <typename Body>
int refuseOnlyWithInputError(const std::uint8_t* data, std::size_t size, Body body) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    body(text);
  } catch (const InputError&) {
    // the expected refusal
  } catch (const std::exception& error) {
    std::fprintf(stderr, "not an InputError: %s\n", error.what());
    std::abort();
  }
  return 0;
}

}  // namespace autowpt::fuzz
