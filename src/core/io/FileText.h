#pragma once
#include <string>

namespace autowpt::io {

/// Largest input file accepted; anything larger is refused rather than read into memory.
inline constexpr std::size_t kMaxInputBytes = 256u << 20;

/// The whole content of `path`; throws InputError if it cannot be read or is too large.
std::string readTextFile(const std::string& path);

/// Writes `text` to `path` atomically (temporary file + rename); throws InputError naming the
/// path when it cannot be written.
void writeTextFile(const std::string& path, const std::string& text);

}  // namespace autowpt::io
