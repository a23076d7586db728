#pragma once
// An advisory lock that says "a process is working here": held while the object lives and
// released by the kernel when the process ends, however it ends (a crash included), so no
// stale lock survives. Two runs in one folder would interleave their files.

#include <memory>
#include <string>

namespace autowpt::os {

class FileLock {
 public:
  /// Locks `lockFile` (created if missing; it holds the owner's process id). If another process
  /// holds it, throws InputError naming `subject` and that process.
  FileLock(const std::string& lockFile, const std::string& subject);
  /// The same without throwing when another process holds it: null then (a file that cannot be
  /// opened still throws).
  static std::unique_ptr<FileLock> tryLock(const std::string& lockFile, const std::string& subject);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  FileLock() = default;
  /// Takes the lock: false when another process holds it (fd_ closed); throws on other errors.
  /// `owner`: the holder's process id as its file says, when there is one.
  bool acquire(const std::string& lockFile, const std::string& subject, std::string& owner);
  int fd_ = -1;
};

}  // namespace autowpt::os
