#pragma once

/// @file
/// The rule that keeps arms apart (no arm-arm contact, ever), for one agent: before its
/// arm moves, the agent claims the space the motion sweeps (MotionClaim), and the arm
/// moves only once every other agent of its work cell grants that claim (MotionGrants).
/// It is Ricart and Agrawala's mutual exclusion, one lock per overlapping space:
///
/// - A claim carries a Lamport stamp, later than every claim and grant its agent has
///   seen; claims are ordered by (stamp, robot id).
/// - An agent grants every other claim, except one that overlaps its own claim while its
///   own is executing or comes first.
/// - An agent whose claim overlaps another that is executing or comes first yields: it
///   withdraws its claim, waits until that one is gone, and plans again (the other arm
///   has moved).
///
/// Safe under any delay, loss or reordering of messages that leaves each writer's newest
/// message to arrive (DDS reliable, KEEP_LAST 1): of two overlapping claims, the later
/// agent saw the earlier one before it could grant anything after it, so the earlier
/// agent never grants the later one while it holds its own. Deadlock-free: the first
/// claim in (stamp, robot) order is granted by everyone and waits for no one. A crashed
/// agent stops mattering when its writers are gone (OnGone); one that restarts is waited
/// for again once heard.
///
/// The peers an agent waits for are those it has heard from plus those it expects (the
/// other robots of its work cell): a robot it has never heard of might be moving. Not
/// those gone, nor those silent (alive to DDS, no progress): one side's wait is enough,
/// and a silent agent still waits for this one's grant.
///
/// Driven by events, no clock, no DDS (the agent's DDS adapter maps it to the topics
/// mrtmp/motion/reservation and mrtmp/motion/grant). Not thread-safe.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mrtmp/common/motion_claim.h"

namespace mrtmp::agents {

/// Whether two claims' volumes meet.
bool Overlap(const MotionClaim& a, const MotionClaim& b);

class MotionClaims {
 public:
  MotionClaims(std::string robot, std::uint64_t epoch);

  /// Robots to wait for even before anything of theirs is heard. One that is heard and
  /// then gone is not waited for again until it is heard again.
  void Expect(const std::vector<std::string>& robots);
  /// No longer expected (it never came).
  void Forget(const std::string& robot);
  /// The expected robots nothing was heard from yet.
  std::vector<std::string> Unheard() const;
  /// A robot whose agent is alive to DDS but makes no progress (its heartbeat stopped):
  /// its grants are not waited for. Safe: it still waits for this agent's grants before
  /// its own arm moves, and its claims are still yielded to.
  void SetSilent(const std::string& robot, bool silent);

  // This arm's claim.
  /// A new claim (request ids increase); replaces the one before.
  const MotionClaim& Claim(std::vector<Eigen::AlignedBox3d> boxes, double valid_from = 0,
                           double valid_until = 0);
  /// Decide(), and where it says kGo the claim executes from then on (no overlapping
  /// claim is granted any more): deciding and taking the space are one step, so nothing
  /// is granted between them.
  struct Decision;
  Decision TryExecute();
  /// `world_version`: that of the arm state in which this arm is seen at rest.
  void Release(std::uint64_t world_version = 0);
  const MotionClaim& own() const { return own_; }
  /// The other arms' claims this agent lets go ahead now.
  MotionGrants Grants() const;
  /// Changes whenever Grants() may have: a claim of this arm's or another's, or one gone.
  std::uint64_t revision() const { return revision_; }
  /// The grants to publish: Grants() when they differ from the last ones published, or
  /// `always` (a first message, a heartbeat). GrantsPublished says whether they went out;
  /// ones that did not are offered again.
  std::optional<MotionGrants> GrantsToPublish(bool always = false);
  void GrantsPublished(const MotionGrants& grants, bool sent);

  // What the other agents say.
  void OnClaim(const MotionClaim& claim);
  void OnGrants(const MotionGrants& grants);
  /// That robot's agent (incarnation `epoch`) is gone: its arm stands still.
  void OnGone(const std::string& robot, std::uint64_t epoch);

  enum class Verdict {
    kGo,     ///< every peer granted the claim: the arm may move
    kWait,   ///< some have not granted it yet
    kYield,  ///< an overlapping claim executes or comes first: withdraw, let it go
  };
  struct Decision {
    Verdict verdict = Verdict::kWait;
    ClaimRef first;                        ///< kYield: the claim that goes first
    std::vector<std::string> waiting_for;  ///< kWait: who has not granted
  };
  /// What the current claim may do. Precondition: a claim is held (not released).
  Decision Decide() const;
  /// Whether `ref` is still claimed (not released, replaced or gone).
  bool Holds(const ClaimRef& ref) const;
  /// The arm-state version `robot`'s agent last released a claim at (0: none known).
  std::uint64_t ReleasedAt(const std::string& robot) const;

  /// The others' claims, by robot.
  const std::map<std::string, MotionClaim>& claims() const { return claims_; }

 private:
  // (stamp, robot) order.
  static bool First(const MotionClaim& a, const MotionClaim& b);
  bool Grants(const MotionClaim& theirs) const;
  void See(std::uint64_t stamp) { clock_ = std::max(clock_, stamp); }

  std::string robot_;
  std::uint64_t epoch_;
  std::uint64_t clock_ = 0;
  MotionClaim own_;
  std::map<std::string, MotionClaim> claims_;   // others', by robot
  std::map<std::string, MotionGrants> grants_;  // others', by robot
  std::set<std::string> expected_;
  std::set<std::string> silent_;
  // Per robot, the incarnations of its agent that were replaced or gone: their messages,
  // arriving late, are ignored.
  std::map<std::string, std::set<std::uint64_t>> retired_;
  // Whether a message of `robot`'s incarnation `epoch` counts; a new incarnation retires
  // the one known before.
  bool Current(const std::string& robot, std::uint64_t epoch);
  std::uint64_t revision_ = 0;
  std::optional<std::uint64_t> offered_at_;  // the revision GrantsToPublish last looked at
  std::vector<ClaimRef> published_;          // the grants last sent
};

}  // namespace mrtmp::agents
