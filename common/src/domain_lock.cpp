#include "mrtmp/common/domain_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace mrtmp {
namespace {

std::string LockDir() {
  const char* env = std::getenv("MRTMP_LOCK_DIR");
  return env && *env ? env : "/tmp";
}

std::string ParticipantLockPath(int domain_id, int id) {
  return LockDir() + "/mrtmp-domain-" + std::to_string(domain_id) + "-participant-" +
         std::to_string(id) + ".lock";
}

// Opens a lock file, creating it if need be. Read-only and readable by all: flock needs
// no more, and the runs of other users on this host must be able to test it too.
int OpenLockFile(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0 || errno != ENOENT) return fd;
  fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0666);
  if (fd >= 0) ::fchmod(fd, 0666);  // whatever the umask
  return fd;
}

// Serialises the participant-id files of one domain: taking, testing and removing them.
class RegistryLock {
 public:
  explicit RegistryLock(int domain_id) {
    const std::string path =
        LockDir() + "/mrtmp-domain-" + std::to_string(domain_id) + "-participants.lock";
    fd_ = OpenLockFile(path);
    if (fd_ < 0) return;
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR) {
        ::close(fd_);
        fd_ = -1;
        return;
      }
    }
  }
  ~RegistryLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  RegistryLock(const RegistryLock&) = delete;
  RegistryLock& operator=(const RegistryLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

enum class IdState { kFree, kHeld, kLeftByCrash };

IdState StateOf(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  // A file it cannot test counts as held: giving its id could be giving a live one.
  if (fd < 0) return errno == ENOENT ? IdState::kFree : IdState::kHeld;
  // A holder keeps its lock until it removes the file; a file nobody locks was left by a
  // process that died. (Our own test lock is dropped again with the descriptor.)
  const bool locked_by_other = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  return locked_by_other ? IdState::kHeld : IdState::kLeftByCrash;
}

}  // namespace

DomainLock DomainLock::Acquire(int first, int last) {
  const std::string dir = LockDir();
  for (int id = first; id <= last; ++id) {
    const std::string path = dir + "/mrtmp-domain-" + std::to_string(id) + ".lock";
    const int fd = OpenLockFile(path);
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

std::optional<ParticipantIdLock> ParticipantIdLock::Acquire(int domain_id, int id_count) {
  RegistryLock registry(domain_id);
  if (!registry.held()) return std::nullopt;
  std::vector<IdState> states;
  bool any_held = false;
  for (int id = 0; id < id_count; ++id) {
    states.push_back(StateOf(ParticipantLockPath(domain_id, id)));
    any_held = any_held || states.back() == IdState::kHeld;
  }
  // With nobody of the domain left alive, nobody holds a dead participant's port open.
  if (!any_held) {
    for (int id = 0; id < id_count; ++id) {
      // Another user's file stays (a sticky /tmp), and its id unused.
      if (states[id] == IdState::kLeftByCrash &&
          ::unlink(ParticipantLockPath(domain_id, id).c_str()) == 0)
        states[id] = IdState::kFree;
    }
  }
  for (int id = 0; id < id_count; ++id) {
    if (states[id] != IdState::kFree) continue;
    const std::string path = ParticipantLockPath(domain_id, id);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    ::fchmod(fd, 0666);
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return ParticipantIdLock(domain_id, id, fd);
    ::unlink(path.c_str());  // else it would look left by a crash
    ::close(fd);
  }
  return std::nullopt;
}

ParticipantIdLock::ParticipantIdLock(ParticipantIdLock&& other) noexcept
    : domain_id_(other.domain_id_), id_(other.id_), fd_(other.fd_) {
  other.fd_ = -1;
}

ParticipantIdLock& ParticipantIdLock::operator=(ParticipantIdLock&& other) noexcept {
  if (this != &other) {
    Release();
    domain_id_ = other.domain_id_;
    id_ = other.id_;
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

ParticipantIdLock::~ParticipantIdLock() { Release(); }

void ParticipantIdLock::Release() {
  if (fd_ < 0) return;
  RegistryLock registry(domain_id_);
  ::unlink(ParticipantLockPath(domain_id_, id_).c_str());
  ::close(fd_);
  fd_ = -1;
}

}  // namespace mrtmp
