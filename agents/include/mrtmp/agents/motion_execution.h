#pragma once

/// @file
/// One motion of this agent's arm carried out under the motion-claim rule (MotionClaims),
/// from the world's presence to the claim's release: the agent's half of execution that
/// keeps arms apart (no arm-arm contact, ever). Driven by events and a clock; nothing here
/// knows about DDS. The agent's worker calls Advance whenever something changed or a
/// second passed, and carries out what each Step asks (publish, send the command).
///
/// The course:
/// 1. The motion waits for the world (a restarted world goes on from its journal) and for
///    it to hear this agent's commands, so that a granted claim moves at once.
/// 2. It claims boxes holding everything the motion sweeps (planned against the other arms
///    where they stood), and waits until every other agent of its work cell grants them.
///    Deciding and taking the space are one step (MotionClaims::TryExecute).
/// 3. Where an overlapping claim executes or comes first, it withdraws, waits until that
///    one is released and the releasing arm is seen at rest, and ends as kConflict: the
///    caller plans again from the new state. Without every grant within the grant
///    timeout, it withdraws and ends as kConflict too.
/// 4. Granted, the plan is checked against the arms where they stand now (one may have
///    moved and stopped meanwhile); then the command goes out, and the claim holds until
///    the world's result comes and the arm's states show it where the motion ends. While
///    the world is gone the claim holds too (up to the world wait): the world that speaks
///    next may have the command. A restarted world has it only if it was made against
///    that world (its version of the same multiple of 2^32); otherwise, or when that world
///    refuses it as made against its predecessor, the motion ends as kConflict.
///
/// Not thread-safe: the agent calls it under the lock it holds around its coordinator.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mrtmp/agents/motion_claims.h"
#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/agents/tmp_loop.h"
#include "mrtmp/agents/world_view.h"
#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/run_messages.h"

namespace mrtmp::agents {

class MotionExecution {
 public:
  struct Options {
    double world_wait = 30.0;     ///< s to wait for a world that is gone
    double grant_timeout = 5.0;   ///< s to wait for every grant
    double yield_wait = 60.0;     ///< s to wait for the claim yielded to
    double rest_wait = 3.0;       ///< s to wait to see the yielded-to arm at rest
    double arrive_wait = 3.0;     ///< s to wait for the arm's states to show it arrived
    /// The motion is overdue once the world's simulated clock has gone this far past its
    /// end (the world may run far slower than real time).
    double result_sim_margin = 30.0;
    /// The wall-clock bound of a world whose clock stands still: this, plus
    /// `result_wall_per_second` per second of motion.
    double result_wall_base = 600.0;
    double result_wall_per_second = 20.0;
  };

  enum class Phase {
    kAwaitWorld,   ///< the world is gone: waiting for it before claiming
    kAwaitGrants,  ///< claimed, waiting for every grant
    kYielding,     ///< withdrawn for a claim that goes first: waiting for its release
    kAwaitRest,    ///< that claim is released: waiting to see its arm at rest
    kExecuting,    ///< granted, the command sent: waiting for the world's result
    kArriving,     ///< done: waiting for the arm's states to show its end
    kDone,         ///< the outcome is out
  };

  /// What the agent knows now. `results` holds the world's results by request id; this
  /// motion takes its own out of it.
  struct Inputs {
    const WorldView& view;
    MotionClaims& claims;
    bool world_alive = false;
    /// The world reads this agent's commands (its reader matched the command writer): a
    /// command sent before it does is lost (the topic keeps no history for late readers).
    bool world_hears_commands = false;
    bool stopping = false;  ///< a stop was asked for, or the run finished
    std::uint64_t world_version = 0;
    std::map<std::uint64_t, ExecResult>& results;
    /// Whether the plan holds against the arms where they stand now (asked once granted).
    std::function<bool()> still_valid;
    /// How often the world went away so far (AgentCoordinator::world_outages): a command
    /// sent before it grew gets no result, unless it was made against the world that
    /// came back (`world_version` of the same multiple of 2^32 as now).
    std::uint64_t world_outages = 0;
  };

  /// What the agent has to do after an Advance, in this order.
  struct Step {
    bool publish_claim = false;   ///< this arm's claim changed
    bool publish_grants = false;  ///< the grants may have changed
    std::optional<ArmCommand> command;  ///< send it; CommandNotSent() if that fails
    std::optional<AgentActivity> activity;  ///< the agent's activity from now on
    std::string note;  ///< worth a log line
    std::optional<WorldPort::ExecOutcome> outcome;  ///< the motion's end
    bool Idle() const {
      return !publish_claim && !publish_grants && !command && !activity && !outcome;
    }
  };

  /// `motion` and `description` must outlive this. `swept`: boxes holding everything the
  /// motion sweeps (MotionLayer::SweptVolume), merged pairwise into fewer, larger ones
  /// beyond MotionClaim::kMaxBoxes. `robot_id`, `epoch`: this agent's.
  MotionExecution(const ArmMotion& motion, std::vector<Eigen::AlignedBox3d> swept,
                  const RobotDescription& description, std::string robot_id, std::uint64_t epoch,
                  Options options, double now);

  /// Goes as far as `in` allows at `now` (s, any monotonic clock). Once the outcome is out,
  /// further calls do nothing.
  Step Advance(const Inputs& in, double now);
  /// The command of the last Step could not be sent: the next Advance withdraws the claim
  /// and ends the motion as failed.
  void CommandNotSent();

  Phase phase() const { return phase_; }
  /// The claim's request id (0 before it is made); the command carries it.
  std::uint64_t request() const { return request_; }
  /// When Advance must be called again at the latest, whatever happens before.
  double deadline() const { return deadline_; }

 private:
  using Outcome = WorldPort::ExecOutcome;
  using Status = WorldPort::ExecStatus;
  // Withdraws or ends the claim (this arm at rest at its latest state) and ends.
  Step Finish(const Inputs& in, Outcome outcome, bool withdraw);
  ArmCommand Command(std::uint64_t world_version) const;
  bool Arrived(const WorldView& view) const;

  const ArmMotion& motion_;
  std::vector<Eigen::AlignedBox3d> swept_;
  const RobotDescription& description_;
  std::string robot_id_;
  std::uint64_t epoch_;
  Options options_;
  Phase phase_ = Phase::kAwaitWorld;
  double deadline_ = 0;
  std::uint64_t request_ = 0;
  ClaimRef first_;  // kYielding, kAwaitRest: the claim yielded to
  // kExecuting: the world's clock and ours when the command went out.
  double sim_start_ = 0;
  double sent_at_ = 0;
  std::uint64_t outages_at_command_ = 0;
  std::uint64_t command_version_ = 0;  // the world version the command carries
  std::optional<double> lost_since_;   // kExecuting: since when no world speaks
  bool command_lost_ = false;
  Outcome result_;  // kArriving: the world's result
};

}  // namespace mrtmp::agents
