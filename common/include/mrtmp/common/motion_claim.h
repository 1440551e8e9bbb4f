#pragma once

/// @file
/// What agents tell each other so that no two arms sweep the same space at once: each
/// arm's claim on the space its next motion sweeps, and the other agents' claims it lets
/// go ahead (grants). The messages (msg::MotionReservation, msg::MotionGrants) are made
/// and read by mrtmp::wire (wire/motion_claims.h); the rule is agents::MotionClaims.

#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

namespace mrtmp {

/// One claim of one incarnation of one robot's agent.
struct ClaimRef {
  std::string robot;
  std::uint64_t epoch = 0;    ///< the agent's incarnation
  std::uint64_t request = 0;  ///< increasing per incarnation
  friend bool operator==(const ClaimRef& a, const ClaimRef& b) {
    return std::tie(a.robot, a.epoch, a.request) == std::tie(b.robot, b.epoch, b.request);
  }
  friend bool operator<(const ClaimRef& a, const ClaimRef& b) {
    return std::tie(a.robot, a.epoch, a.request) < std::tie(b.robot, b.epoch, b.request);
  }
};

/// An arm's claim: keyed by robot, the newest replaces the one before. `request` 0 (or
/// `released`): the arm claims nothing, it rests.
struct MotionClaim {
  ClaimRef ref;
  /// Lamport time of the claim: later than every claim and grant its agent had seen.
  std::uint64_t stamp = 0;
  bool released = true;
  bool executing = false;  ///< the arm may be moving inside `boxes`
  std::vector<Eigen::AlignedBox3d> boxes;  ///< in W, holding everything the motion sweeps
  /// The most `boxes` a claim carries (the message's bound, motion.idl).
  static constexpr std::size_t kMaxBoxes = 1024;
  double valid_from = 0;   ///< s of simulated time (for those who draw it)
  double valid_until = 0;
  /// Released: the world version of the arm state in which its agent saw its arm at rest.
  /// Another agent that yielded to this claim plans again only on a view of that arm at
  /// least that new.
  std::uint64_t world_version = 0;
};

/// The claims of other arms one agent lets go ahead, all at once: keyed by robot, the
/// newest replaces the one before.
struct MotionGrants {
  std::string robot;
  std::uint64_t epoch = 0;
  std::uint64_t clock = 0;  ///< its agent's Lamport clock when written
  std::vector<ClaimRef> grants;
};

}  // namespace mrtmp
