#pragma once
// Reading inputs with a hard size limit, and writing outputs without ever destroying what a
// user points us at: a regular file (or a new one) is replaced atomically, a symlink is written
// through to its target, and devices, FIFOs and "-" (stdout) are written directly.

#include <string>
#include <string_view>
#include <vector>

namespace autowpt::io {

/// Largest input file accepted; anything larger is refused rather than read into memory.
inline constexpr std::size_t kMaxInputBytes = 256u << 20;

/// The whole content of `path`; throws InputError if it cannot be read or is larger than
/// `maxBytes`. Bytes are counted as they are read, so pipes and devices are bounded too.
std::string readTextFile(const std::string& path, std::size_t maxBytes = kMaxInputBytes);

/// Throws InputError (source `option`, value `path`) unless `path` can be written: "-" is
/// stdout; an existing directory is refused; a new or regular file needs a writable directory
/// (after following symlinks); a device or FIFO needs write permission. Call it before any
/// long work, so a bad output path costs nothing.
void checkOutputPath(const std::string& path, const std::string& option);

/// Throws InputError unless `path` is a writable directory or can be made one (it does not
/// exist and its parent is a writable directory). Call it before any long work.
void checkOutputFolder(const std::string& path, const std::string& option);

/// Makes the folder checkOutputFolder accepted (nothing if it exists); throws InputError.
void makeOutputFolder(const std::string& path, const std::string& option);

/// Writes `bytes` to `path` (see the header comment for what each kind of path gets); throws
/// InputError naming the path when it cannot be written. An existing regular file keeps its
/// permissions; a crash mid-write leaves the old content, never a truncated file.
void writeTextFile(const std::string& path, std::string_view bytes);

/// Outputs that are written together or not at all: commit() first writes every regular
/// file's temporary next to its target, and only when all of them are written does anything
/// reach a target (devices and FIFOs, then the renames).
class OutputSet {
 public:
  void add(std::string path, std::string bytes);
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> outputs_;
};

}  // namespace autowpt::io
