#pragma once
// Reading inputs with a hard size limit, and writing outputs without ever destroying what a
// user points us at: a regular file (or a new one) is replaced atomically, a symlink is written
// through to its target, and devices, FIFOs and "-" (stdout) are written directly.

#include <string>
#include <string_view>
#include <vector>

namespace autowpt::io {

/// Largest input read from a pipe, a device or stdin ("-"): counted as it is read, so an
/// endless stream stops here instead of filling memory.
inline constexpr std::size_t kMaxStreamBytes = 256u << 20;
/// Largest regular file accepted (its size is known before reading). What autowpt writes it
/// reads back: the plan of the largest scenario `generate` writes (1 000 000 IoTDs, about
/// 140 MB) is far below it, and so is a plan of 10 million IoTDs (about 1.4 GB).
inline constexpr std::size_t kMaxFileBytes = std::size_t{2} << 30;

/// The whole content of `path` ("-": standard input); throws InputError if it cannot be read
/// or is larger than its bound: kMaxFileBytes for a regular file, else `maxStreamBytes`.
std::string readTextFile(const std::string& path, std::size_t maxStreamBytes = kMaxStreamBytes);

/// Throws InputError (source `option`, value `path`) unless `path` can be written: "-" is
/// stdout; an existing directory is refused; a new or regular file needs a writable directory
/// (after following symlinks); a device or FIFO needs write permission. Call it before any
/// long work, so a bad output path costs nothing.
void checkOutputPath(const std::string& path, const std::string& option);

/// Throws InputError unless `path` is a writable directory or can be made one (it does not
/// exist and its parent is a writable directory). Call it before any long work.
void checkOutputFolder(const std::string& path, const std::string& option);

/// The files one command reads and writes, registered before any work: an output that names an
/// input (the scenario a plan would overwrite) or another output (the last one would silently
/// win), after links are resolved, is refused with InputError, as is a second output to
/// stdout ("-"). /dev/null may take any number of outputs.
class DistinctPaths {
 public:
  void input(const std::string& option, const std::string& path);
  void output(const std::string& option, const std::string& path);

 private:
  struct Entry {
    std::string option, path;
    bool output = false, exists = false;
    unsigned long device = 0, inode = 0;
    std::string canonical;
  };
  void add(const std::string& option, const std::string& path, bool isOutput);
  std::vector<Entry> entries_;
};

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
