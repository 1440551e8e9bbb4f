#pragma once

/// @file
/// The TMP loop of one agent (paper sec. 3.4-3.5, Fig. 3): the AND/OR graph network
/// chooses a hyper-arc, the TMP interface turns its actions into motion-planning queries
/// (MotionLayer), feasible motions go to the world for execution, and what the world then
/// reports becomes the next augmented graph. Which object to move next is found by the
/// motion layer (what is in the way of the grasp), not scripted: the number of
/// re-arrangements is discovered while running.
///
/// The world is reached through WorldPort, the swap point between this loop and the
/// transport (DDS in the agent process, a simulation in tests).

#include <functional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/task/and_or_graph.h"

namespace mrtmp::agents {

/// The world as the TMP loop needs it. One loop uses one port from one thread.
class WorldPort {
 public:
  virtual ~WorldPort() = default;

  /// The world as it is now (the newest state the agent has).
  virtual WorldSnapshot Sense() = 0;

  enum class ExecStatus {
    kDone,
    kFailed,    ///< rejected or aborted by the world (see reason)
    kConflict,  ///< another arm holds the space: nothing moved; sense and plan again
    kStopped,   ///< the agent is stopping
  };
  struct ExecOutcome {
    ExecStatus status = ExecStatus::kFailed;
    std::string reason;
    double sim_seconds = 0;  ///< simulated time the execution took
  };
  /// Executes `motion` and blocks until the world reports its end.
  virtual ExecOutcome Execute(const ArmMotion& motion) = 0;

  /// Waits about `seconds` (for the world to change); false when the agent is stopping.
  virtual bool Wait(double seconds) = 0;
  virtual bool Stopped() const = 0;
};

/// The TMP interface's action names and their argument counts, for Domain::Parse.
const std::map<std::string, int>& KnownActions();

/// One task of an agent's queue.
struct Task {
  enum class Kind {
    kPick,   ///< clear what blocks `target`, then pick it
    kClear,  ///< remove `objects` so that another robot can pick `target`
  };
  Kind kind = Kind::kPick;
  std::string target;
  std::vector<std::string> objects;  ///< kClear: the blockers this robot removes
  std::set<std::string> leave;       ///< kPick: blockers other robots remove
};

/// The paper's Table 1 and Table 2 quantities, summed over tasks.
struct TmpStats {
  int depth = 0;            ///< augmented graphs instantiated (d)
  double graph_s = 0;       ///< building augmented graphs, finding the blockers included
  double search_s = 0;      ///< network search
  int motion_attempts = 0;  ///< motion-planning queries (each action planned)
  int motion_failures = 0;
  /// Queries asked again against an unchanged world: answered from the motion layer's
  /// cache, not planned (not in motion_attempts).
  int cached_queries = 0;
  double motion_s = 0;  ///< motion planning
  int executions = 0;   ///< motions sent to the world
  int execution_failures = 0;
  int conflicts = 0;            ///< executions deferred because another arm held the space
  double execution_sim_s = 0;   ///< simulated time executing
  double execution_wall_s = 0;  ///< wall time waiting for executions (reservations included)
  int rearranged = 0;           ///< objects re-arranged
  /// Objects grasped from above (upright) and lying, beyond the paper's side grasps
  /// (MotionLayerOptions::grasps): what the other grasp families add.
  int top_grasps = 0;
  int lying_grasps = 0;
  double task_planning_s() const { return graph_s + search_s; }
  void Add(const TmpStats& o);
};

/// The stats under the names of the run report (`mrtmp run`'s robots[]): network_depth,
/// task_planning_s, and_or_graph_s, network_search_s, motion_planning_attempts,
/// motion_failures, motion_queries_cached, motion_planning_s, execution_attempts,
/// execution_failures, conflicts_waited, execution_sim_s, execution_wall_s,
/// objects_rearranged, top_grasps, lying_grasps. The agent reports them so and the
/// launcher copies them as they are.
nlohmann::json TmpStatsToJson(const TmpStats& stats);

struct TaskOutcome {
  bool success = false;
  bool stopped = false;
  std::string reason;                ///< why it failed
  std::vector<std::string> removed;  ///< objects this robot re-arranged for the task
  TmpStats stats;
  /// The network as it ended: per graph, its reason and its arcs with their states.
  std::vector<std::string> trace;
};

struct TaskRunnerOptions {
  /// Fresh graphs after no hyper-arc was feasible, before giving up. Each looks wider;
  /// a pick gives up sooner when every object that blocks its target, directly or
  /// through others, was offered and none could be moved.
  int max_dead_ends = 6;
  int max_conflicts = 200;  ///< executions deferred for other arms, before giving up
  /// Objects whose grasps an augmented graph looks into for what blocks them (the target,
  /// its blockers, theirs, ...: breadth first, to any depth); times (1 + dead ends).
  int max_explored = 16;
  int max_candidates = 8;  ///< objects an augmented graph offers to move; times (1 + dead ends)
  /// Re-arrangements per object and task: an object set aside on the table that blocks
  /// again may be moved once more, then it is left where it is (no moving back and forth).
  int max_moves_per_object = 2;
  /// s the picker waits for other robots' share of the blockers to change; then the rest
  /// of it is its own.
  double wait_for_helpers = 20.0;
  /// s a pick waits while its target is in another arm's hand (see Run).
  double held_elsewhere_wait = 60.0;
};

/// What one augmented graph offers to move for a pick (ClearingCandidates).
struct ClearingWalk {
  /// In the order offered: those nothing blocks first (graspable as far as the grasp poses
  /// tell), in the order found; then those found but not looked into; then those blocked
  /// in their turn. Never the target.
  std::vector<std::string> candidates;
  /// Every object that blocks the target, directly or through others, was looked into and
  /// offered: a wider walk would offer nothing new.
  bool exhausted = false;
};

/// The objects to clear for `target` (paper sec. 3.1, deepened at run time): what blocks
/// its grasps (`blockers_of`), then what blocks theirs, breadth first and to any depth,
/// skipping what `may_move` refuses and what `seen` already holds (the hand's object, say).
/// At most `max_explored` objects are looked into and `max_candidates` offered.
/// `blockers_of` is called once per object looked into, in breadth-first order.
ClearingWalk ClearingCandidates(
    const std::string& target,
    const std::function<std::vector<std::string>(const std::string&)>& blockers_of,
    const std::function<bool(const std::string&)>& may_move, int max_explored,
    int max_candidates, std::set<std::string> seen = {});

/// Runs tasks one at a time. Not thread-safe.
class TaskRunner {
 public:
  TaskRunner(task::Domain domain, MotionLayer& motion, WorldPort& world,
             TaskRunnerOptions options = {});

  /// Progress: the network's depth, the objects removed so far, a line of what happened.
  using Progress = std::function<void(int depth, const std::vector<std::string>& removed,
                                      const std::string& what)>;
  /// A pick waits while its target is in another arm's hand (an agent whose task was
  /// allocated elsewhere while it held the target puts it away, see PutAway) for up to
  /// `held_elsewhere_wait` s, then fails.
  TaskOutcome Run(const Task& task, const Progress& progress = {});

  /// Puts away what the hand holds, if anything: a task of kind `kind` cut short by a newer
  /// allocation may leave an object in the hand. It goes where that task's objects go (a
  /// target to a safe region, where the robot it is allocated to now finds it picked; what
  /// a clearing task holds to a safe-region slot). `removed` of the outcome names what was
  /// put away into a safe region. Fails when the hand holds something it cannot put away.
  TaskOutcome PutAway(Task::Kind kind = Task::Kind::kPick);

 private:
  // How far RunTask goes: the whole task, or only putting away what the hand holds.
  enum class Until { kDone, kPutAway };
  TaskOutcome RunTask(const Task& task, const Progress& progress, Until until);

  task::Domain domain_;
  MotionLayer& motion_;
  WorldPort& world_;
  TaskRunnerOptions options_;
};

}  // namespace mrtmp::agents
