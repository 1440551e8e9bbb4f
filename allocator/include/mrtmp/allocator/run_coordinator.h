#pragma once

/// @file
/// The allocator's view of a run: which agents are alive and ready, when to announce the
/// targets of a round (paper sec. 3.2: allocation starts once every robot is known), and
/// when the run is over. Pure logic driven by events and a clock; nothing here knows
/// about DDS.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/allocator/allocation.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/run_messages.h"

namespace mrtmp::allocator {

/// What the allocator knows of one agent.
struct AgentInfo {
  std::string robot_id;
  std::uint64_t epoch = 0;
  bool scene_complete = false;   ///< the agent has the whole scene
  std::string scene_digest;      ///< digest of the scene the agent rebuilt
  std::uint64_t last_round = 0;  ///< newest announcement round the agent has seen
  bool bidding = false;          ///< it is bidding (for a round up to `last_round`)
};

/// A round's announcement.
struct Announcement {
  std::uint64_t round_id = 0;
  std::vector<std::string> targets;
  std::vector<std::string> robots;  ///< agents invited to bid
  std::string cell;                 ///< the work cell whose round it is ("" for one table)
};

// The run's phases, as its status tells every role (run_messages.h).
using mrtmp::RunPhase;
using mrtmp::RunPhaseName;

/// Where a target stands in the run.
struct TargetProgress {
  enum class Status {
    kPending,   ///< waits for a round to allocate it
    kAssigned,  ///< allocated to `robot`, not picked yet
    kPicked,
    kFailed,  ///< no robot can pick it (see `reason`)
  };
  Status status = Status::kPending;
  std::string robot;                ///< the robot it is (was) allocated to
  std::set<std::string> failed_by;  ///< robots that reported it impossible
  /// Per robot of `failed_by`: how many objects had been re-arranged in the run (by any
  /// robot) when it reported the failure. A failure holds for the table it was found on.
  std::map<std::string, std::size_t> failed_after;
  std::string reason;                ///< why it failed
  std::vector<std::string> removed;  ///< objects re-arranged for it
  int depth = 0;                     ///< the picker's AND/OR network depth
};

/// "pending", "assigned", "picked", "failed".
const char* TargetStatusName(TargetProgress::Status status);

/// "picked N of M targets: t1 by r1 (2 re-arranged), ...; failed: t2: why; ...": a run's
/// (or a work cell's) summary once every target is settled.
std::string TargetsSummary(const std::map<std::string, TargetProgress>& targets);

/// A target's progress as JSON: status, robot, failed_by, failed_after, reason, removed,
/// depth (the run report's and the journal's form).
nlohmann::json TargetProgressToJson(const TargetProgress& progress);

/// Assignments as JSON (the run report's and the journal's form), and back. FromJson
/// throws nlohmann::json::exception for a malformed document.
nlohmann::json AssignmentsToJson(const Assignments& assignments);
Assignments AssignmentsFromJson(const nlohmann::json& json);

/// The run's course in one work cell (the whole table when there is one; CellRuns runs one
/// per cell). Not thread-safe: the allocator process serialises events.
class RunCoordinator {
 public:
  struct Options {
    /// s to wait, once the scene is known, for an agent of every robot; after that the
    /// round starts with the agents that are ready (and the run fails if there are none).
    double agent_wait = 20.0;
    /// s the agents have to acknowledge an allocation before it is sent again. An agent
    /// is waited for as long as it is alive: overload slows a run down, it never ends it.
    /// An agent that is gone, or hung (ExpireSilentAgents), is not waited for: its targets
    /// go to a new round among the others.
    double ack_timeout = 5.0;
    /// s the invited agents have to bid for every target; past it, an agent alive that may
    /// still bid (its status shows it bidding, or not at this round yet) is waited for,
    /// and one done with the round without every bid (its bids lost, say) is left out of
    /// the round.
    double bid_timeout = 15.0;
    AllocationOptions allocation;
    /// The caller computes the allocation (TakeProblem, then Install), e.g. outside its
    /// lock; otherwise Tick computes it.
    bool defer_allocation = false;
    /// A finished course takes new targets (AddTargets) and goes on: a work cell whose
    /// targets are done while other cells still work. Otherwise the end is final.
    bool reopen = false;
  };

  /// An allocation to publish: every target's current assignment (a later round replaces
  /// only the assignments of its own targets).
  struct Allocation {
    std::uint64_t round_id = 0;
    std::uint64_t epoch = 0;
    Assignments assignments;
    /// Merged over work cells (CellRuns): the epoch of the cell allocation each target's
    /// assignment comes from. A target not listed comes from `epoch`.
    std::map<std::string, std::uint64_t> target_epochs;
  };

  /// Round ids and allocation epochs, shared by the coordinators of several work cells so
  /// that both stay unique and increasing across the run.
  struct Counters {
    std::uint64_t round = 0;
    std::uint64_t epoch = 0;
  };

  explicit RunCoordinator(Options options) : options_(options) {}

  /// Numbers rounds and epochs from `counters` (which must outlive this) instead of its own.
  /// An acknowledgement of a later epoch than this coordinator's own then counts: that
  /// epoch's assignment set carries this one's assignments too.
  void ShareCounters(Counters* counters) { counters_ = counters; }

  /// The world's scene (or this work cell's share of it): its robots, targets and digest;
  /// `objects`, every object a bid may name. A round invites every ready agent. Times are
  /// seconds on any monotonic clock.
  void OnScene(const std::vector<std::string>& robots, const std::vector<std::string>& targets,
               const std::set<std::string>& objects, const std::string& digest, double now);
  /// An agent's bid for a target of the current round. Fails, saying why, when it is
  /// refused (another round, an agent not invited, a target not announced, an unknown
  /// object).
  Check OnBid(const std::string& robot_id, std::uint64_t round_id, const std::string& target,
              const Bid& bid);
  /// An agent (process `agent_epoch`) accepts an allocation epoch.
  void OnAck(const std::string& robot_id, std::uint64_t epoch, std::uint64_t agent_epoch);
  /// A robot's progress on a target it was allocated; `removed` are the objects it has
  /// re-arranged for it so far. kPicked is final. A failed target goes to a new round
  /// among the robots that have not failed it, and those that failed it on a table from
  /// which objects have been re-arranged since (a robot that found every grasp blocked
  /// from its side may succeed once another robot cleared the middle). The run's count of
  /// re-arranged objects only grows, so the retries end. Fails, saying why, when the
  /// report is refused (unknown target, not this robot's).
  enum class Progress { kActive, kPicked, kFailed };
  Check OnProgress(const std::string& robot_id, const std::string& target, Progress progress,
                   const std::string& reason, const std::vector<std::string>& removed, int depth,
                   double now);
  /// Targets that arrive while the run goes on (paper sec. 3.2 allocates once; here a new
  /// round starts for them as soon as the allocation in force is accepted). Each id must
  /// be an object of the scene and not a target yet; the run must have its scene and not
  /// have finished. Returns, per refused id, why; the others are targets from now on.
  std::vector<std::pair<std::string, std::string>> AddTargets(const std::vector<std::string>& ids,
                                                              double now);
  const std::map<std::string, TargetProgress>& targets() const { return progress_; }
  /// The targets of the current round.
  const std::vector<std::string>& round_targets() const { return round_targets_; }

  /// The allocation went out now: the agents' time to accept it starts.
  void MarkPublished(double now);
  /// A status sample of an agent (alive).
  void OnAgent(const AgentInfo& agent, double now);
  /// An agent stopped being alive (crash, partition or exit).
  void OnAgentLost(const std::string& robot_id, double now);
  /// The agents whose last status sample is older than `timeout` s: alive for DDS (their
  /// participant and writers are), yet their coordination loop, which writes the status
  /// every second, has stopped. Each is treated as lost (OnAgentLost) and returned; a
  /// status sample later brings it back like an agent whose partition healed. Called
  /// more than `timeout` after the previous call (the allocator stood still), it only
  /// starts counting again.
  std::vector<std::string> ExpireSilentAgents(double now, double timeout);
  /// Advances time. Returns the announcement to publish, if one is due now.
  std::optional<Announcement> Tick(double now);
  /// With defer_allocation: the round's problem once its bids are in (once), to hand to
  /// Allocate; then Install its result. An answer for a round that has moved on is dropped.
  std::optional<std::pair<std::uint64_t, AllocationProblem>> TakeProblem();
  void Install(std::uint64_t round, const std::vector<std::string>& robots, AllocationResult result,
               double now);
  /// The allocation the last Tick computed, once.
  std::optional<Allocation> TakeAllocation();
  /// The newest allocation, if any.
  const std::optional<Allocation>& allocation() const { return allocation_; }
  /// When the current round was announced, allocated and accepted (the clock of the
  /// calls; negative: not yet).
  struct RoundTimes {
    double announced = -1, allocated = -1, accepted = -1;
  };
  const RoundTimes& round_times() const { return times_; }
  /// The bids of the current round.
  const std::map<std::pair<std::string, std::string>, Bid>& bids() const { return bids_; }

  /// What a restarted allocator needs to go on from where this one stands: the scene's
  /// robots, targets and objects, every target's progress, the round and epoch counters
  /// and the allocation in force (its journal keeps it; see allocator_node).
  nlohmann::json DurableState() const;
  /// Takes up a DurableState of an allocator that died, before any other event. The
  /// allocation in force is handed out again (TakeAllocation) for the agents to accept
  /// anew; targets that wait for a round get one once the agents are there; epochs and
  /// rounds go on from the journal's. Throws std::runtime_error for a malformed state.
  void Restore(const nlohmann::json& state, double now);

  RunPhase phase() const { return phase_; }
  bool success() const { return success_; }
  const std::string& summary() const { return summary_; }
  std::uint64_t round_id() const { return round_id_; }
  /// The epoch of this coordinator's newest allocation (0: none yet).
  std::uint64_t epoch() const { return epoch_; }
  /// The robots of the scene (of this cell).
  const std::vector<std::string>& robots() const { return robots_; }
  /// Agents alive now, by robot id.
  std::vector<std::string> LiveAgents() const;
  /// Agents alive, with the whole and the right scene.
  std::vector<std::string> ReadyAgents() const;
  const std::map<std::string, AgentInfo>& agents() const { return agents_; }
  /// Agents the world's scene has no robot for (they are ignored).
  const std::set<std::string>& strangers() const { return strangers_; }
  /// The agents that had not acknowledged the newest allocation within the ack timeout
  /// since the last call, each with its epoch: it is being sent again (TakeAllocation).
  std::vector<std::pair<std::string, std::uint64_t>> TakeUnacknowledged();
  /// How often an allocation was sent again for want of an acknowledgement.
  std::uint64_t resent() const { return resent_; }
  /// Bumped on every change worth publishing.
  std::uint64_t revision() const { return revision_; }

 private:
  bool Ready(const AgentInfo& a) const;
  /// The robot's agent is gone: its unfinished targets go back to a new round.
  void Release(const std::string& robot_id, double now);
  void Finish(bool success, std::string summary);
  std::optional<Announcement> Announce(double now);
  /// Alive, and the same process that was invited.
  bool Counts(const std::string& robot_id) const;
  /// `robot_id` failed the target, and nothing was re-arranged since.
  bool HasFailed(const TargetProgress& p, const std::string& robot_id) const;
  void Allocate(double now);
  /// Starts a new round at once when targets wait for one; finishes the run when every
  /// target is picked or failed.
  void Advance(double now);

  Options options_;
  RunPhase phase_ = RunPhase::kWaitingForWorld;
  Counters* counters_ = nullptr;
  std::vector<std::string> robots_;
  std::vector<std::string> targets_;
  std::vector<std::string> round_targets_;
  std::map<std::string, TargetProgress> progress_;
  bool accepted_ = false;  // every agent of the newest allocation acknowledged it
  std::string digest_;
  double scene_time_ = 0;
  std::uint64_t round_id_ = 0;
  std::vector<std::string> invited_;
  std::set<std::string> objects_;
  std::set<std::string> rearranged_;  // every object a robot reported re-arranged
  std::map<std::string, std::uint64_t> invited_epochs_;
  std::optional<AllocationProblem> pending_problem_;
  bool computing_ = false;
  std::map<std::pair<std::string, std::string>, Bid> bids_;
  std::optional<Allocation> allocation_;
  bool allocation_taken_ = true;
  std::uint64_t epoch_ = 0;
  std::vector<std::string> allocated_to_;  // agents whose bids the allocation used
  std::set<std::string> acked_;
  double allocation_time_ = 0;
  RoundTimes times_;
  std::vector<std::pair<std::string, std::uint64_t>> unacknowledged_;  // not taken yet
  std::uint64_t resent_ = 0;
  std::map<std::string, AgentInfo> agents_;   // alive agents only
  std::map<std::string, double> last_heard_;  // per alive agent: its last status sample
  double last_expiry_check_ = -1;             // when ExpireSilentAgents last ran
  std::set<std::string> strangers_;
  bool success_ = false;
  std::string summary_;
  std::uint64_t revision_ = 0;
  std::optional<double> restored_at_;  // when Restore took up a dead allocator's state
};

}  // namespace mrtmp::allocator
