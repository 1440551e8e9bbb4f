#pragma once

/// @file
/// Picking a DDS domain id that no other run on this host uses, so that runs and tests
/// in parallel never cross-talk (shared memory is host-wide, whatever the network
/// namespace).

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

}  // namespace mrtmp
