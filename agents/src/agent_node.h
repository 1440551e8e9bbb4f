#pragma once

// The agent process's DDS adapter: maps the topics to an AgentCoordinator's events, runs
// the TMP loop on a worker thread (AgentWorker), and publishes what the coordinator asks for.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "mrtmp/agents/agent_coordinator.h"
#include "mrtmp/agents/agent_worker.h"
#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/agents/obstacle_selection.h"
#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/trace.h"

namespace mrtmp::agents {

/// The coordinator's clock: seconds on the steady clock.
inline double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct AgentOptions {
  double wait = 30.0;  ///< s to wait for the world and the allocator before giving up
  std::string task_domain = "mrtmp://domains/clutter.yaml";  ///< the AND/OR graph domain
  /// s a motion claim waits for the other agents' grants before it is withdrawn and the
  /// motion planned again (MotionClaims).
  double grant_timeout = 5.0;
  double plan_budget = 2.0;  ///< s per transit plan
  /// The grasp families the hand tries: all (side, then from above) or the paper's side
  /// grasps only. Obstacle selection (the bids) always uses side grasps (paper sec. 3.1).
  motion::GraspSet grasps = motion::GraspSet::kAll;
  std::string checker = "fcl";  ///< MotionLayerOptions::checker
  double corner_deviation = 0.05;  ///< MotionLayerOptions::corner_deviation
  std::string ik = "closed";       ///< closed (closed form where the arm has one) or numeric
  /// s the worker thread may show no sign of progress before the agent gives itself up
  /// (0: never); see WorkerWatchdog.
  double worker_timeout = 30.0;
};

class AgentNode : public Role, private AgentWorker::Link {
 public:
  AgentNode(const CommonOptions& common, const AgentOptions& options);
  ~AgentNode() override;
  int Run(StopSignal& stop) override;

 private:
  struct SceneTopics;  // the first participant's: the scene only
  struct Topics;       // the agent's own participant with everything it reads and writes

  // A DDS callback's event: `event(coordinator)` under the lock, then the waiting threads
  // are woken.
  template <class F>
  void Event(F&& event);
  void OnScene(ServedScene scene);
  // Another agent's claims or grants writer is gone (after the lease): its arm stands still
  // where it stopped, an obstacle planned around like any resting arm.
  void PeerGone(const std::string& robot, std::uint64_t epoch);
  // Makes and starts the agent's participant once the scene tells its cell, or with
  // `reads`, to publish a failure before any scene came (main thread).
  void OpenTopicsOnce(std::optional<AgentReads> reads = std::nullopt);
  // Obstacle selection for every target of a round, published as bids (main thread).
  void Bid(std::uint64_t round, const std::vector<std::string>& targets, const StopSignal& stop);
  // The status as the coordinator has it now (any thread, never with mutex_ held).
  void PublishStatus();
  // This arm's claim, and its grants when they changed (or `always`): any thread, never
  // with mutex_ held.
  void PublishClaim();
  void PublishGrants(bool always = false);
  // Aborts the process when the worker has been silent for too long (main thread).
  void CheckWorker();
  nlohmann::json Report() const;
  AgentWorker::Options WorkerOptions() const;

  // AgentWorker::Link, on the worker's thread.
  WorldPort::ExecOutcome Execute(const ArmMotion& motion, MotionLayer& layer) override;
  void Progress(const Task& task, TaskProgressReport::State state, int depth,
                const std::vector<std::string>& removed, const std::string& reason) override;
  void Pulse() override;  // also from the planner and wherever the worker waits
  bool StopRequested() const override;
  bool Wait(double seconds) override;
  void HoldWhileHung() override;

  CommonOptions common_;
  AgentOptions options_;
  std::string robot_id_;
  std::uint64_t incarnation_;
  std::string started_at_;
  TraceWriter trace_;  // thread-safe
  task::Domain domain_;
  WorkerWatchdog watchdog_;
  StopSignal* stop_ = nullptr;  // Run's

  // State shared with the DDS callbacks, declared before the DDS entities so that it
  // outlives them: the coordination (the run's course, the world as seen, the motion
  // claims) and the results of this arm's commands.
  mutable std::mutex mutex_;
  std::optional<AgentCoordinator> coord_;        // made in the constructor
  std::map<std::uint64_t, ExecResult> results_;  // by request id
  std::condition_variable cv_;
  std::optional<AgentReads> scene_reads_;  // what the latest scene says to read
  std::optional<AgentWorker> worker_;      // made by Run; the report reads it under mutex_
  std::thread worker_thread_;
  std::atomic<bool> worker_done_{false};

  std::mutex publish_mutex_;  // serialises PublishClaim and PublishGrants
  std::unique_ptr<ObstacleSelector> selector_;  // main thread, once the scene is known

  // The main thread alone makes and resets these; the worker uses topics_ only once a task
  // came through it.
  std::unique_ptr<SceneTopics> scene_topics_;
  std::unique_ptr<Topics> topics_;
};

}  // namespace mrtmp::agents
