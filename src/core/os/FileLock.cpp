#include "os/FileLock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "system/InputError.h"

namespace autowpt::os {

bool FileLock::acquire(const std::string& lockFile, const std::string& subject, std::string& owner) {
  fd_ = ::open(lockFile.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(subject, "", "", std::string("cannot be locked: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char text[32] = {};
    const ssize_t got = ::pread(fd_, text, sizeof text - 1, 0);
    owner = got > 0 ? std::string(text, static_cast<std::size_t>(got)) : std::string();
    while (!owner.empty() && (owner.back() == '\n' || owner.back() == ' ')) owner.pop_back();
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) return false;
    throw InputError(subject, "", "", std::string("cannot be locked: ") + std::strerror(error));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t wrote = ::pwrite(fd_, pid.data(), pid.size(), 0);
  }
  return true;
}

FileLock::FileLock(const std::string& lockFile, const std::string& subject) {
  std::string owner;
  if (!acquire(lockFile, subject, owner))
    throw InputError(subject, "", "",
                     owner.empty() ? std::string("is in use by another autowpt process")
                                   : "is in use by another autowpt process (pid " + owner + ")");
}

std::unique_ptr<FileLock> FileLock::tryLock(const std::string& lockFile, const std::string& subject) {
  std::unique_ptr<FileLock> lock(new FileLock());
  std::string owner;
  if (!lock->acquire(lockFile, subject, owner)) return nullptr;
  return lock;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the lock
}

}  // namespace autowpt::os
