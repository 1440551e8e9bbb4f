#pragma once

/// @file
/// An agent's course through a run: what it knows of the world and the allocator, the
/// rounds it bids in (paper sec. 3.1), the allocation it works through (sec. 3.2), its
/// activity and why it failed, and the motion-claim rule that keeps its arm apart from the
/// others (MotionClaims). Pure logic driven by events and a clock, in the way the
/// allocator's RunCoordinator is; nothing here knows about DDS. The agent process maps
/// topics to these events and carries out what Tick asks for.

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/agents/motion_claims.h"
#include "mrtmp/agents/task_book.h"
#include "mrtmp/agents/world_view.h"
#include "mrtmp/common/allocation_messages.h"
#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/run_messages.h"
#include "mrtmp/common/world_messages.h"

namespace mrtmp::agents {

// What the agent is doing, as its status tells the others (run_messages.h).
using mrtmp::AgentActivity;
using mrtmp::AgentActivityName;

/// The world's scene as it reached this agent (topic world/scene), decoded.
struct SceneNews {
  Scene statics;                        ///< robots, fixtures, safe regions, targets
  std::string cell;                     ///< this robot's work cell ("" for one table)
  std::vector<std::string> object_ids;  ///< every object of this robot's work cell
  std::size_t objects_expected = 0;
  std::string digest;        ///< of the whole scene (this cell's where there are cells)
  std::string fixed_digest;  ///< of what never moves
  std::uint64_t first_version = 0;
  /// The robots whose arms can meet this one (this robot's work cell and those simulated
  /// with it); empty: every robot of the scene.
  std::vector<std::string> peers;
  /// This robot's description as the world sent it, or why it is unusable.
  std::optional<RobotDescription> description;
  std::string description_error;
  /// The descriptions of the other robots whose description is not this robot's own, by
  /// robot id: their arms are obstacles of their own shape (a team may mix robot models).
  std::map<std::string, RobotDescription> arms;
};

/// What an agent reads, as DDS partitions, once the scene names its work cell. Work cells:
/// only the arms of this robot's cell and of the cells simulated with it can meet its arm,
/// so only their claims; only this cell's arms and objects can be in its way, so only their
/// states (the world writes each cell's in a scope of its own). One table: the claims and
/// the arms' states of the robots whose arms can meet this one's (ServedScene::meets; the
/// world writes each arm's states in the scope "reach/<robot>" of each), every object.
struct AgentReads {
  std::string cell;                 ///< empty: one table
  std::vector<std::string> states;  ///< objects: "world/<cell>"; empty: every cell's
  std::vector<std::string> arms;    ///< arms: "world/<cell>" or "world/reach/<robot>"; empty: all
  std::vector<std::string> claims;  ///< the robots whose claims to read; empty: all
  bool operator==(const AgentReads&) const = default;
};

/// What `robot` reads of `scene`, or nothing when the scene has no such robot. Under
/// DDS-Security (`secure`) the world writes every cell's states in one partition.
std::optional<AgentReads> ReadsFor(const ServedScene& scene, const std::string& robot,
                                   bool secure);
/// Why readers made for `was` cannot serve a scene that says `now` (a participant's
/// partitions are chosen once: changing them at run time meets a Fast DDS 2.9 deadlock),
/// or nothing when the two read the same.
std::optional<std::string> ReadsChange(const AgentReads& was, const AgentReads& now,
                                       const std::string& robot);
/// The news of `scene` for `robot`: its cell's digests and object count where it has a cell
/// of its own (`reads`), and its description parsed, or why it is unusable.
SceneNews NewsFor(ServedScene scene, const std::string& robot,
                  const std::optional<AgentReads>& reads);

/// The agent's own status fields (topic run/agent_status).
struct AgentStatusFields {
  AgentActivity activity = AgentActivity::kStarting;
  bool scene_complete = false;
  std::string scene_digest;
  std::uint64_t world_version = 0;
  std::size_t objects_known = 0;
  std::uint64_t last_round = 0;
  std::string current_target;
};

/// An agent's coordination. Not thread-safe: the agent process holds one lock around
/// every call (DDS callbacks, its coordination loop, its worker). Times are seconds on
/// any monotonic clock.
class AgentCoordinator {
 public:
  struct Options {
    /// s to wait for the world at the start, for the allocator once the scene came, for
    /// an allocator gone to come back, and for a robot of the cell never heard of (then
    /// not waited for).
    double wait = 30.0;
    /// s after which an agent whose status stopped coming is taken for hung: its grants
    /// are not waited for (MotionClaims::SetSilent).
    double silent_after = 5.0;
    /// Where the world and the allocator are looked for, for the reasons (" on domain 3").
    std::string where;
  };

  /// What Tick asks the process to do.
  struct Step {
    bool publish_status = false;  ///< the status changed, or a second passed
    /// A round to bid for: its id and targets (once the scene agrees with the world). The
    /// activity is bidding from then on, until BiddingEnded.
    std::optional<std::pair<std::uint64_t, std::vector<std::string>>> bid;
    /// An allocation to acknowledge: its epoch.
    std::optional<std::uint64_t> ack;
    bool done = false;  ///< failed or finished: the coordination loop ends
    int exit_code = 0;  ///< the process's, once done (kExitOk, kExitFailure, kExitUsage)
  };

  AgentCoordinator(std::string robot_id, std::uint64_t incarnation, Options options);

  // --- Events from the world.
  void OnScene(SceneNews news, double now);
  void OnObject(ObjectView object);
  void OnArm(const std::string& robot, ArmView arm, double sim_time);
  /// The world's heartbeat (its status), from the world process `incarnation`. A new
  /// incarnation while the old one was still taken for alive is a restart whose loss was
  /// not noticed (its lease ran out after the new world spoke, or never): an outage all the
  /// same, since the restarted world knows nothing of the commands sent before.
  void OnWorldStatus(std::uint64_t world_version, double sim_time, std::uint64_t incarnation);
  /// The world process `incarnation` is gone (its status writer's lease ran out). An older
  /// incarnation's loss, noticed after its successor spoke, changes nothing.
  void OnWorldLost(std::uint64_t incarnation);

  // --- Events from the allocator. `incarnation`: the allocator's (a restarted one
  // counts its rounds and epochs from 1 again).
  void OnRunStatus(bool finished, bool success, const std::string& summary);
  void OnAllocatorLost(double now);
  void OnAnnouncement(std::uint64_t incarnation, std::uint64_t round,
                      const std::vector<std::string>& targets, const std::vector<std::string>& robots);
  /// The tasks of this robot in queue order go to the task book; a clearing task of
  /// another robot for one of this robot's picks leaves that robot's objects alone.
  void OnAssignment(std::uint64_t incarnation, const AssignmentSet& set);

  /// The same events as the wire decodes the world's and the allocator's messages.
  void On(ObjectRecord object);
  void On(ArmReport arm);
  void On(const WorldClock& status, std::uint64_t world_incarnation);
  void On(const RunStatusReport& status);
  /// The world's result of one of this arm's commands; another arm's, or one of an earlier
  /// incarnation of this agent, is not this agent's and is dropped. MotionExecution takes
  /// it from results().
  void On(ExecResult result);

  // --- Events from the other agents.
  /// Another agent's status came (its coordination loop's heartbeat).
  void OnPeerStatus(const std::string& robot, double now);

  /// The coordination loop's step: scene agreement, liveness of the world, the allocator
  /// and the peers, timeouts, what to publish.
  Step Tick(double now);
  /// Ends the run with `why` (a refused reader, a process fault): activity failed; the
  /// exit code is `code` unless one was set before. The first reason stays.
  void Fail(const std::string& why, int code);

  // --- Bidding (the process runs obstacle selection outside the lock).
  /// The scene as this agent knows it, with only what stands on the table: what can be in
  /// a grasp's way (not what an arm holds, what sits in a safe region or what has fallen).
  Scene TableScene() const;
  /// The activity is bidding (Tick starts it when it hands out a round) until it ends.
  void BiddingStarted();
  void BiddingEnded();
  /// A newer round came while bidding for `round`: that one's bidding ends.
  bool Superseded(std::uint64_t round) const;
  void RecordBid(nlohmann::json bid);

  // --- The worker: one task at a time.
  /// The next task of the share, now this agent's current one (activity planning), or
  /// none (nothing to do, or the run is over).
  std::optional<AllocatedTask> StartNext();
  /// Whether a newer allocation took the current task away.
  bool Revoked() const;
  /// The run finished or this agent failed: the worker stops.
  bool Over() const { return run_finished_ || !failure_.empty(); }
  /// The current task ran to its end (`success`) or was given up: the book says so.
  void Finish(const AllocatedTask& task, bool success);
  /// The current task is over (finished, or dropped because it is another robot's now).
  void EndCurrent();
  void SetActivity(AgentActivity activity);

  /// The world as this agent sees it, for planning: every object, its status, every arm
  /// (its joints in the order of its own description: `model`'s, or the world's
  /// description of an arm of another), what this hand holds.
  WorldSnapshot Snapshot(const RobotModel& model) const;
  AgentStatusFields Status() const;
  /// The report's fields of this agent's course ("activity", "failure", "received").
  nlohmann::json Report() const;

  const WorldView& view() const { return view_; }
  std::uint64_t incarnation() const { return incarnation_; }
  MotionClaims& claims() { return claims_; }
  /// The world's results of this arm's commands not yet taken, by request id.
  std::map<std::uint64_t, ExecResult>& results() { return results_; }
  const MotionClaims& claims() const { return claims_; }
  const std::optional<RobotDescription>& description() const { return description_; }
  /// The other robots' descriptions as the world sent them, by robot id, where they are
  /// not this robot's own (SceneNews::arms).
  const std::map<std::string, RobotDescription>& arm_descriptions() const { return arms_; }
  bool world_alive() const { return world_alive_; }
  /// How often the world went away (lost, or restarted unnoticed): a command sent before
  /// the count grew has no result to wait for.
  std::uint64_t world_outages() const { return world_outages_; }
  bool run_finished() const { return run_finished_; }
  bool ready() const { return !digest_.empty(); }
  AgentActivity activity() const { return activity_; }
  const std::string& failure() const { return failure_; }
  std::uint64_t world_version() const { return world_version_; }
  std::uint64_t allocation_epoch() const { return allocation_epoch_; }
  const std::optional<AllocatedTask>& current() const { return current_; }
  /// Grows with every change the status tells.
  std::uint64_t revision() const { return revision_; }

 private:
  void NoteAllocator(std::uint64_t incarnation);

  std::string robot_id_;
  std::uint64_t incarnation_;
  Options options_;
  WorldView view_;
  MotionClaims claims_;
  std::optional<RobotDescription> description_;
  std::map<std::string, RobotDescription> arms_;
  AgentActivity activity_ = AgentActivity::kWaiting;
  AgentActivity bidding_over_ = AgentActivity::kReady;  // the activity bidding interrupted
  std::string failure_;
  bool failure_logged_ = false;
  std::string cell_;
  int exit_code_ = 0;
  std::uint64_t revision_ = 0;
  std::optional<double> last_status_at_;
  std::uint64_t status_revision_ = ~0ull;
  double started_at_ = -1;   // the first Tick
  std::string digest_;       // the world's, once the scene rebuilt here agrees with it
  std::uint64_t world_version_ = 0;
  std::uint64_t world_status_samples_ = 0;
  std::map<std::string, std::uint64_t> arm_samples_;
  bool world_alive_ = false, world_seen_ = false;
  std::uint64_t world_incarnation_ = 0;
  std::uint64_t world_outages_ = 0;
  bool allocator_seen_ = false, allocator_alive_ = false;
  double allocator_lost_at_ = 0;
  std::uint64_t allocator_incarnation_ = 0;
  bool run_finished_ = false;
  nlohmann::json run_outcome_;
  std::uint64_t last_round_ = 0;
  std::optional<std::pair<std::uint64_t, std::vector<std::string>>> pending_round_;
  nlohmann::json announcements_ = nlohmann::json::array();
  nlohmann::json bids_ = nlohmann::json::array();
  std::uint64_t allocation_epoch_ = 0;
  bool ack_pending_ = false;
  nlohmann::json assignment_;
  std::vector<std::string> queue_;
  TaskBook book_;
  std::optional<AllocatedTask> current_;
  std::optional<double> scene_at_;  // when the first scene came
  bool expected_checked_ = false;
  std::map<std::string, double> heartbeats_;
  std::set<std::string> silent_peers_;
  std::map<std::uint64_t, ExecResult> results_;
};

}  // namespace mrtmp::agents
