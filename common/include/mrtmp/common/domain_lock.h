#pragma once

/// @file
/// Lock files that hand out DDS ids on this host: a domain id no other run uses, so that
/// runs and tests in parallel never cross-talk (shared memory is host-wide, whatever the
/// network namespace), and, within a domain, a participant id of its own per participant.

#include <optional>
#include <string>

namespace mrtmp {

/// Holds a domain id for as long as it lives: an exclusive lock on a file
/// $MRTMP_LOCK_DIR/mrtmp-domain-<id>.lock (default /tmp).
class DomainLock {
 public:
  /// Locks the first free id in [first, last]. Throws std::runtime_error when none is free.
  static DomainLock Acquire(int first = 100, int last = 232);
  DomainLock(DomainLock&& other) noexcept;
  DomainLock& operator=(DomainLock&& other) noexcept;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  ~DomainLock();

  int id() const { return id_; }

 private:
  DomainLock(int id, int fd) : id_(id), fd_(fd) {}
  int id_ = -1;
  int fd_ = -1;
};

/// Holds a DDS participant id of one domain on this host that no participant of the
/// domain had when it died, for as long as it lives.
///
/// Why: Fast DDS 2.9 gives a new participant the lowest ports free on the host, so a
/// process restarted after a crash takes its dead predecessor's shared-memory port and
/// resets it ("Port N Zombie. Reset the port"), while its peers go on writing into the
/// segment they had opened before: the new process hears nothing from them
/// (eProsima/Fast-DDS#5053). A participant id of its own gives it ports of its own.
///
/// How: an exclusive lock on $MRTMP_LOCK_DIR/mrtmp-domain-<d>-participant-<id>.lock
/// (default /tmp). A clean exit removes the file; a crash leaves it, unlocked, and that
/// id is not given again until no holder of an id of the domain on this host is alive
/// (participants whose id Fast DDS picked are not counted). A domain that never empties
/// therefore uses up one id per crash, at most id_count.
/// Acquire and release are serialised by a lock on mrtmp-domain-<d>-participants.lock.
/// Thread-safe: several holders may live in one process.
class ParticipantIdLock {
 public:
  /// Locks the lowest id in [0, id_count) that is neither held nor left by a crash.
  /// std::nullopt when there is none (more than id_count participants, or crashes) or
  /// the lock directory cannot be written: the caller then leaves the id to Fast DDS.
  static std::optional<ParticipantIdLock> Acquire(int domain_id, int id_count);
  ParticipantIdLock(ParticipantIdLock&& other) noexcept;
  ParticipantIdLock& operator=(ParticipantIdLock&& other) noexcept;
  ParticipantIdLock(const ParticipantIdLock&) = delete;
  ParticipantIdLock& operator=(const ParticipantIdLock&) = delete;
  /// Removes the lock file: the id is free again at once.
  ~ParticipantIdLock();

  int id() const { return id_; }

 private:
  ParticipantIdLock(int domain_id, int id, int fd) : domain_id_(domain_id), id_(id), fd_(fd) {}
  void Release();
  int domain_id_ = -1;
  int id_ = -1;
  int fd_ = -1;
};

}  // namespace mrtmp
