#include "mrtmp/common/domain_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>

namespace mrtmp {

DomainLock DomainLock::Acquire(int first, int last) {
  const char* env = std::getenv("MRTMP_LOCK_DIR");
  const std::string dir = env && *env ? env : "/tmp";
  for (int id = first; id <= last; ++id) {
    const std::string path = dir + "/mrtmp-domain-" + std::to_string(id) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return DomainLock(id, fd);
    ::close(fd);
  }
  throw std::runtime_error("no free DDS domain id in [" + std::to_string(first) + ", " +
                           std::to_string(last) + "] (lock files in " + dir + ")");
}

DomainLock::DomainLock(DomainLock&& other) noexcept : id_(other.id_), fd_(other.fd_) {
  other.fd_ = -1;
}

DomainLock& DomainLock::operator=(DomainLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    id_ = other.id_;
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace mrtmp
