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
#include "mrtmp/agents/agent_options.h"
#include "mrtmp/agents/agent_worker.h"
#include "mrtmp/agents/bidder.h"
#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/trace.h"

namespace mrtmp::agents {

/// The coordinator's clock: seconds on the steady clock.
inline double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class AgentNode : public Role, private AgentWorker::Link, private Bidder::Port {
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
  // A reader's callback: each sample decoded by `decode`, then given to the coordinator
  // (AgentCoordinator::On).
  template <class Decode>
  auto Feed(Decode decode);
  void OnScene(ServedScene scene);
  // Another agent's claims or grants writer is gone (after the lease): its arm stands still
  // where it stopped, an obstacle planned around like any resting arm.
  void PeerGone(const std::string& robot, std::uint64_t epoch);
  // Makes and starts the agent's participant once the scene tells its cell, or with
  // `reads`, to publish a failure before any scene came (main thread).
  void OpenTopicsOnce(std::optional<AgentReads> reads = std::nullopt);
  // The status as the coordinator has it now (any thread, never with mutex_ held).
  void PublishStatus();
  // This arm's grants when they changed, or `always` (any thread, never with mutex_ held).
  void WriteGrants(bool always);
  // Aborts the process when the worker has been silent for too long (main thread).
  void CheckWorker();
  nlohmann::json Report() const;

  // AgentWorker::Link, on the worker's thread (PublishClaim and PublishGrants on the main
  // thread too, never with mutex_ held).
  bool CommandsHeard() override;
  bool SendCommand(const ArmCommand& command) override;
  void PublishClaim() override;
  void PublishGrants() override { WriteGrants(false); }
  void Progress(const Task& task, TaskProgressReport::State state, int depth,
                const std::vector<std::string>& removed, const std::string& reason) override;
  void Pulse() override;  // also from the planner and wherever the worker waits
  bool StopRequested() const override;  // also the Bidder's
  bool Wait(double seconds) override;
  bool HoldWhileHung() override;
  double Clock() const override { return Now(); }  // also the Bidder's

  // Bidder::Port, on the main thread.
  bool PublishBid(const ObstacleBid& bid) override;
  void Alive() override { PublishStatus(); }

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
  // claims, the results of this arm's commands).
  mutable std::mutex mutex_;
  std::optional<AgentCoordinator> coord_;  // made in the constructor
  std::condition_variable cv_;
  std::optional<AgentReads> scene_reads_;  // what the latest scene says to read
  std::optional<AgentWorker> worker_;      // made by Run; the report reads it under mutex_
  std::optional<Bidder> bidder_;           // made in the constructor, main thread

  std::mutex publish_mutex_;  // serialises PublishClaim and PublishGrants

  // The main thread alone makes and resets these; the worker uses topics_ only once a task
  // came through it.
  std::unique_ptr<SceneTopics> scene_topics_;
  std::unique_ptr<Topics> topics_;
};

}  // namespace mrtmp::agents
