#pragma once

/// @file
/// An agent's worker: the tasks of its share one at a time, from the coordinator
/// (AgentCoordinator::StartNext, paper sec. 3.2) through the TMP loop (TaskRunner, sec.
/// 3.4-3.5) to their booking, and what the hand still holds when a task is taken away.
/// Nothing here knows about DDS: the process gives the worker its coordinator behind the
/// lock it holds around it, and a Link for what leaves the agent.

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/agents/agent_coordinator.h"
#include "mrtmp/agents/motion_execution.h"
#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/agents/tmp_loop.h"
#include "mrtmp/common/allocation_messages.h"
#include "mrtmp/common/trace.h"
#include "mrtmp/task/and_or_graph.h"

namespace mrtmp::agents {

class AgentWorker {
 public:
  /// What the worker asks of its process: the topics, the clock, the stop and the fault
  /// injection. Called on the worker's thread, never with the coordinator's lock held
  /// (Clock aside).
  class Link {
   public:
    virtual ~Link() = default;
    /// The world reads this arm's commands (MotionExecution::Inputs::world_hears_commands).
    virtual bool CommandsHeard() = 0;
    /// Sends `command` to the world; false when it could not be sent.
    virtual bool SendCommand(const ArmCommand& command) = 0;
    /// Publishes this arm's motion claim, and its grants when they changed (MotionClaims).
    virtual void PublishClaim() = 0;
    virtual void PublishGrants() = 0;
    /// Tells the allocator where a pick stands.
    virtual void Progress(const Task& task, TaskProgressReport::State state, int depth,
                          const std::vector<std::string>& removed, const std::string& reason) = 0;
    /// The worker's sign of life for the process's watchdog: it pulses wherever it waits.
    virtual void Pulse() = 0;
    /// A stop was asked for (a signal).
    virtual bool StopRequested() const = 0;
    /// Waits about `seconds`; false when a stop was asked for.
    virtual bool Wait(double seconds) = 0;
    /// Fault injection: holds the worker while a hang of it is asked for; true when it held.
    virtual bool HoldWhileHung() = 0;
    /// The coordinator's clock (s, monotonic); also with the lock held.
    virtual double Clock() const = 0;
  };

  struct Options {
    /// The motion layer's; its planner's heartbeat is the Link's Pulse. The acceleration
    /// and jerk limits come from the robot YAML the world shipped (ArmDynamicLimits).
    MotionLayerOptions motion;
    /// Each motion's course under the motion-claim rule.
    MotionExecution::Options execution;
  };

  /// `mutex` guards `coord`; `cv` is notified whenever the coordinator changes. All of them
  /// must outlive the worker.
  AgentWorker(const task::Domain& domain, Options options, std::mutex& mutex,
              std::condition_variable& cv, AgentCoordinator& coord, TraceWriter& trace, Link& link);

  /// Joins the worker's thread if one runs (it must be stopping: JoinWithin).
  ~AgentWorker();

  /// Works until a stop is asked for or the run is over (the worker's thread).
  void Run();
  /// Runs Run on a thread of the worker's own.
  void Start();
  /// Waits up to `seconds` for that thread to end; false when it did not. Nothing can stop
  /// a stuck thread: the process then exits without it.
  bool JoinWithin(double seconds);

  /// The report's "tmp" section: the TMP loop's statistics, every task and the robot model
  /// ("robot_model": its hand, the link pairs never checked, the SRDF's). Caller holds
  /// the lock.
  nlohmann::json Report() const;

 private:
  class Port;
  // The motion layer once the scene and this robot's description are known, or null.
  std::unique_ptr<MotionLayer> MakeMotionLayer();
  // One task from its start to its booking; false when the worker is to stop.
  bool RunTask(const AllocatedTask& allocated, MotionLayer& motion);
  // Carries `motion` out in the world under the motion-claim rule (MotionExecution).
  WorldPort::ExecOutcome Execute(const ArmMotion& motion, MotionLayer& layer);

  const task::Domain& domain_;
  Options options_;
  std::mutex& mutex_;
  std::condition_variable& cv_;
  AgentCoordinator& coord_;
  TraceWriter& trace_;
  Link& link_;
  // Under mutex_: the report's.
  TmpStats stats_;
  nlohmann::json task_reports_ = nlohmann::json::array();
  // The robot the motion layer was made for: its robot YAML's hand, the pairs never
  // checked and the SRDF's disabled ones (the report's "robot_model").
  nlohmann::json robot_report_;
  double last_done_sim_time_ = 0;  // simulated time when this robot's last task ended
  std::thread thread_;
  std::atomic<bool> done_{false};
};

/// The watchdog of a worker thread: the worker pulses wherever it makes progress or waits,
/// and the coordination loop checks about every 10 ms whether it has been silent for longer
/// than `timeout`. Nothing can unstick a stuck thread (a deadlock, a planner that never
/// returns), so the process then gives itself up, and its targets go to the others.
/// Pulse is thread-safe; Check and longest_silence belong to one thread (the checker's).
/// Times are seconds on any monotonic clock.
class WorkerWatchdog {
 public:
  /// `timeout` s of silence (0: never); a gap of more than `loop_gap` s between two checks
  /// means the checking loop itself stood still (SIGSTOP, a hang, starvation), and so did
  /// the worker most likely: its silence counts from then.
  explicit WorkerWatchdog(double timeout, double loop_gap = 1.0)
      : timeout_(timeout), loop_gap_(loop_gap) {}

  void Pulse(double now) { pulse_.store(now, std::memory_order_relaxed); }
  /// The worker's silence in s when it is over the timeout, else nothing.
  std::optional<double> Check(double now);
  double timeout() const { return timeout_; }
  /// The longest silence any check saw.
  double longest_silence() const { return longest_silence_; }

 private:
  double timeout_, loop_gap_;
  std::atomic<double> pulse_{0};
  std::optional<double> last_check_;
  double longest_silence_ = 0;
};

}  // namespace mrtmp::agents
