#include "io/FileText.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "system/InputError.h"

namespace autowpt::io {

namespace fs = std::filesystem;

namespace {

std::string errnoText() { return std::strerror(errno); }

/// Closes a descriptor when it goes out of scope.
struct Descriptor {
  int fd = -1;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

/// The path a write to `path` really reaches: symlinks followed (relative links against the
/// link's own directory), a dangling link's target included, so the target gets created.
fs::path resolveTarget(const std::string& path) {
  fs::path target = path;
  for (int hop = 0; hop < 40; ++hop) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(target, ec))) return target;
    const fs::path link = fs::read_symlink(target, ec);
    if (ec) throw InputError(path, "", "", "is a symlink that cannot be read: " + ec.message());
    target = link.is_absolute() ? link : target.parent_path() / link;
  }
  throw InputError(path, "", "", "cannot be written: too many levels of symbolic links");
}

fs::path directoryOf(const fs::path& target) {
  return target.has_parent_path() ? target.parent_path() : fs::path(".");
}

void writeAll(int fd, std::string_view bytes, const std::string& path) {
  while (!bytes.empty()) {
    const ssize_t written = ::write(fd, bytes.data(), bytes.size());
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) throw InputError(path, "", "", "writing failed: " + errnoText());
    bytes.remove_prefix(static_cast<std::size_t>(written));
  }
}

/// Writes straight into an existing device or FIFO (never replaces it).
void writeSpecial(const fs::path& target, std::string_view bytes, const std::string& path) {
  Descriptor out{::open(target.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC)};
  if (out.fd < 0) throw InputError(path, "", "", "cannot be written: " + errnoText());
  writeAll(out.fd, bytes, path);
}

/// A regular file's replacement, written beside it and renamed over it by commit().
struct Staged {
  fs::path temporary;
  fs::path target;
};

/// The temporaries on disk right now, so that SIGINT, SIGTERM or SIGHUP mid-write removes them
/// too (a fixed table: the handler may only call async-signal-safe functions).
constexpr std::size_t kMaxTemporaries = 64;
char temporaries[kMaxTemporaries][4096];
volatile std::sig_atomic_t temporaryUsed[kMaxTemporaries];

/// Threads that write files take turns at the table (the handler reads it without a lock: a
/// slot is marked used only once its path is complete).
std::mutex& temporariesLock() {
  static std::mutex lock;
  return lock;
}

void removeTemporariesAndDie(int signal) {
  for (std::size_t k = 0; k < kMaxTemporaries; ++k)
    if (temporaryUsed[k]) ::unlink(temporaries[k]);
  ::signal(signal, SIG_DFL);
  ::raise(signal);
}

void registerTemporary(const fs::path& path) {
  static const bool installed = [] {
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction current {};
      // A signal the caller ignores stays ignored (nohup).
      if (::sigaction(signal, nullptr, &current) == 0 && current.sa_handler == SIG_IGN) continue;
      ::signal(signal, removeTemporariesAndDie);
    }
    return true;
  }();
  (void)installed;
  const std::lock_guard<std::mutex> guard(temporariesLock());
  const std::string text = path.string();
  if (text.size() >= sizeof temporaries[0]) return;
  for (std::size_t k = 0; k < kMaxTemporaries; ++k)
    if (!temporaryUsed[k]) {
      std::memcpy(temporaries[k], text.c_str(), text.size() + 1);
      temporaryUsed[k] = 1;
      return;
    }
}

void forgetTemporary(const fs::path& path) {
  const std::lock_guard<std::mutex> guard(temporariesLock());
  for (std::size_t k = 0; k < kMaxTemporaries; ++k)
    if (temporaryUsed[k] && path.string() == temporaries[k]) temporaryUsed[k] = 0;
}

void removeTemporary(const fs::path& path) {
  ::unlink(path.c_str());
  forgetTemporary(path);
}

Staged stageRegular(const fs::path& target, std::string_view bytes, const std::string& path) {
  const fs::path directory = directoryOf(target);
  std::string pattern = (directory / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  // The file itself must be one the user could write: renaming over it would replace a
  // read-only file that the folder's permission alone lets us unlink.
  if (::access(target.c_str(), F_OK) == 0 && ::access(target.c_str(), W_OK) != 0)
    throw InputError(path, "", "", "cannot be written: " + errnoText());
  Descriptor out{::mkstemp(pattern.data())};
  if (out.fd < 0) throw InputError(path, "", "", "cannot be written: " + errnoText());
  Staged staged{pattern, target};
  registerTemporary(staged.temporary);
  try {
    // An existing file keeps its mode; a new one gets what open(2) would give it (0666 − umask).
    struct stat existing {};
    mode_t mode;
    if (::stat(target.c_str(), &existing) == 0) {
      mode = existing.st_mode & 07777;
    } else {
      const mode_t mask = ::umask(0);
      ::umask(mask);
      mode = 0666 & ~mask;
    }
    if (::fchmod(out.fd, mode) != 0) throw InputError(path, "", "", "cannot be written: " + errnoText());
    writeAll(out.fd, bytes, path);
    if (::fsync(out.fd) != 0) throw InputError(path, "", "", "writing failed: " + errnoText());
  } catch (...) {
    removeTemporary(staged.temporary);
    throw;
  }
  return staged;
}

void renameStaged(const Staged& staged, const std::string& path) {
  if (::rename(staged.temporary.c_str(), staged.target.c_str()) != 0) {
    const std::string why = errnoText();
    removeTemporary(staged.temporary);
    throw InputError(path, "", "", "cannot be written: " + why);
  }
  forgetTemporary(staged.temporary);
}

enum class TargetKind { Stdout, Regular, Special };

TargetKind kindOf(const std::string& path, const fs::path& target) {
  if (path == "-") return TargetKind::Stdout;
  struct stat info {};
  if (::stat(target.c_str(), &info) != 0) return TargetKind::Regular;  // a new file
  if (S_ISDIR(info.st_mode)) throw InputError(path, "", "", "is a directory, not a file");
  return S_ISREG(info.st_mode) ? TargetKind::Regular : TargetKind::Special;
}

}  // namespace

std::string readTextFile(const std::string& path, std::size_t maxStreamBytes) {
  const bool standardInput = path == "-";
  std::error_code ec;
  if (!standardInput && fs::is_directory(path, ec)) throw InputError(path, "", "", "is a directory, not a file");
  Descriptor in{standardInput ? ::dup(STDIN_FILENO) : ::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (in.fd < 0) throw InputError(path, "", "", fmt::format("cannot be opened: {}", errnoText()));
  struct stat info {};
  const bool regular = ::fstat(in.fd, &info) == 0 && S_ISREG(info.st_mode);
  const std::size_t maxBytes = regular ? kMaxFileBytes : maxStreamBytes;
  if (regular && static_cast<std::size_t>(info.st_size) > maxBytes)
    throw InputError(path, "", "", fmt::format("is larger than {} bytes", maxBytes));
  std::string content;
  if (regular) content.reserve(static_cast<std::size_t>(info.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(in.fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw InputError(path, "", "", "could not be read: " + errnoText());
    if (got == 0) break;
    // Counted as read: /dev/zero or an endless pipe stops here instead of filling memory.
    if (content.size() + static_cast<std::size_t>(got) > maxBytes)
      throw InputError(path, "", "", fmt::format("is larger than {} bytes", maxBytes));
    content.append(buffer, static_cast<std::size_t>(got));
  }
  return content;
}

void checkOutputPath(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError(option, "", path, "is empty: name a file, or - for stdout");
  if (path == "-") return;
  fs::path target;
  TargetKind kind;
  try {
    target = resolveTarget(path);
    kind = kindOf(path, target);
  } catch (const InputError& error) {
    throw InputError(option, "", path, error.what());
  }
  if (kind == TargetKind::Special) {
    if (::access(target.c_str(), W_OK) != 0) throw InputError(option, "", path, "cannot be written: " + errnoText());
    return;
  }
  const fs::path directory = directoryOf(target);
  struct stat info {};
  if (::stat(directory.c_str(), &info) != 0)
    throw InputError(option, "", path, fmt::format("cannot be written: directory {} does not exist", directory.string()));
  if (!S_ISDIR(info.st_mode))
    throw InputError(option, "", path, fmt::format("cannot be written: {} is not a directory", directory.string()));
  if (::access(directory.c_str(), W_OK) != 0)
    throw InputError(option, "", path, fmt::format("cannot be written: directory {}: {}", directory.string(), errnoText()));
  if (::access(target.c_str(), F_OK) == 0 && ::access(target.c_str(), W_OK) != 0)
    throw InputError(option, "", path, "cannot be written: " + errnoText());
}

void DistinctPaths::input(const std::string& option, const std::string& path) { add(option, path, false); }
void DistinctPaths::output(const std::string& option, const std::string& path) { add(option, path, true); }

void DistinctPaths::add(const std::string& option, const std::string& path, bool isOutput) {
  Entry entry{option, path, isOutput, false, 0, 0, {}};
  if (path == "-") {
    // Standard input is read, never written; standard output takes one output at most.
    if (isOutput)
      for (const Entry& other : entries_)
        if (other.output && other.path == "-")
          throw InputError(option, "", path, fmt::format("is standard output, and so is {}: only one output can go there", other.option));
    entries_.push_back(entry);
    return;
  }
  fs::path target;
  try {
    target = resolveTarget(path);
  } catch (const InputError&) {
    target = path;  // reported by the path's own check
  }
  struct stat info {};
  if (::stat(target.c_str(), &info) == 0) {
    entry.exists = true;
    entry.device = info.st_dev;
    entry.inode = info.st_ino;
    // Discarding twice harms nothing: /dev/null may take every output.
    if (S_ISCHR(info.st_mode) && target == "/dev/null") return;
  }
  std::error_code ec;
  entry.canonical = fs::weakly_canonical(fs::absolute(target, ec), ec).string();
  for (const Entry& other : entries_) {
    if (other.path == "-" || (!isOutput && !other.output)) continue;  // two inputs may be one file
    const bool same = entry.exists && other.exists ? entry.device == other.device && entry.inode == other.inode
                                                   : entry.canonical == other.canonical;
    if (same)
      throw InputError(option, "", path,
                       fmt::format("is the same file as {} {}: {}", other.option, other.path,
                                   other.output ? "two outputs cannot share a file" : "an output cannot replace an input"));
  }
  entries_.push_back(entry);
}

void checkOutputFolder(const std::string& path, const std::string& option) {
  if (path.empty()) throw InputError(option, "", path, "is empty: name a folder");
  std::error_code ec;
  const fs::path folder(path);
  if (fs::exists(folder, ec)) {
    if (!fs::is_directory(folder, ec)) throw InputError(option, "", path, "is not a folder");
    if (::access(folder.c_str(), W_OK) != 0) throw InputError(option, "", path, "cannot be written: " + errnoText());
    return;
  }
  const fs::path parent = folder.has_parent_path() ? folder.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec))
    throw InputError(option, "", path, fmt::format("cannot be made: folder {} does not exist", parent.string()));
  if (::access(parent.c_str(), W_OK) != 0)
    throw InputError(option, "", path, fmt::format("cannot be made: folder {}: {}", parent.string(), errnoText()));
}

void makeOutputFolder(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return;
  if (!fs::create_directory(path, ec) && !fs::is_directory(path))
    throw InputError(option, "", path, "cannot be made: " + ec.message());
}

void writeTextFile(const std::string& path, std::string_view bytes) {
  OutputSet one;
  one.add(path, std::string(bytes));
  one.commit();
}

void OutputSet::add(std::string path, std::string bytes) { outputs_.emplace_back(std::move(path), std::move(bytes)); }

void OutputSet::commit() {
  struct Resolved {
    const std::string* path;
    const std::string* bytes;
    fs::path target;
    TargetKind kind;
  };
  std::vector<Resolved> resolved;
  for (const auto& [path, bytes] : outputs_) {
    const fs::path target = path == "-" ? fs::path() : resolveTarget(path);
    resolved.push_back({&path, &bytes, target, kindOf(path, target)});
  }
  std::vector<Staged> staged;
  std::size_t next = 0;  // staged[next …] are still temporaries
  try {
    for (const Resolved& r : resolved)
      if (r.kind == TargetKind::Regular) staged.push_back(stageRegular(r.target, *r.bytes, *r.path));
    // Every regular file is on disk beside its target: now the outputs themselves.
    for (const Resolved& r : resolved) {
      if (r.kind == TargetKind::Stdout) {
        std::cout << *r.bytes << std::flush;
        if (!std::cout) throw InputError("-", "", "", "writing to stdout failed");
      } else if (r.kind == TargetKind::Special) {
        writeSpecial(r.target, *r.bytes, *r.path);
      }
    }
    for (const Resolved& r : resolved)
      if (r.kind == TargetKind::Regular) renameStaged(staged[next++], *r.path);
  } catch (...) {
    // No temporary outlives a failed commit (a closed pipe, a full device, a failed rename).
    for (std::size_t k = next; k < staged.size(); ++k) removeTemporary(staged[k].temporary);
    throw;
  }
  outputs_.clear();
}

}  // namespace autowpt::io
