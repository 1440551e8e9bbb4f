#pragma once

// The agent process's DDS adapter: maps the topics to an AgentCoordinator's events, runs
// the TMP loop on a worker thread, and publishes what the coordinator asks for.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "mrtmp/agents/agent_coordinator.h"
#include "mrtmp/agents/agent_worker.h"
#include "mrtmp/agents/motion_claims.h"
#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/agents/obstacle_selection.h"
#include "mrtmp/agents/task_book.h"
#include "mrtmp/agents/tmp_loop.h"
#include "mrtmp/agents/world_view.h"
#include "mrtmp/common/arm_command.h"
#include "mrtmp/common/dds.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/trace.h"
#include "mrtmp/msg/allocation.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/execution.h"
#include "mrtmp/msg/executionPubSubTypes.h"
#include "mrtmp/msg/motion.h"
#include "mrtmp/msg/motionPubSubTypes.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/world.h"
#include "mrtmp/msg/worldPubSubTypes.h"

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
  /// (0: never); see AgentNode::CheckWorker.
  double worker_timeout = 30.0;
};

class AgentNode : public Role, private AgentWorker::Link {
 public:
  AgentNode(const CommonOptions& common, const AgentOptions& options);
  ~AgentNode() override;
  int Run(StopSignal& stop) override;

 private:
  msg::AgentStatus StatusMessage() const;  // precondition: mutex_ held
  nlohmann::json Report() const;
  void OnScene(const msg::SceneInfo& info);
  // A DDS callback's event: `event(coordinator)` under the lock, then the waiting threads
  // are woken.
  template <class F>
  void Event(F&& event);
  // Obstacle selection for every target of a round, published as bids (main thread).
  void Bid(std::uint64_t round, const std::vector<std::string>& targets, const StopSignal& stop);
  AgentWorker::Options WorkerOptions() const;
  WorldPort::ExecOutcome ExecuteMotion(const ArmMotion& motion, MotionLayer& layer,
                                       StopSignal& stop);
  void PublishProgress(const Task& task, TaskProgressReport::State state, int depth,
                       const std::vector<std::string>& removed, const std::string& reason);
  // This arm's claim and its grants as the coordinator has them now (any thread; never
  // with mutex_ held). Grants only when they changed, unless `always`.
  void PublishClaim();
  void PublishGrants(bool always = false);
  // AgentWorker::Link, on the worker's thread.
  WorldPort::ExecOutcome Execute(const ArmMotion& motion, MotionLayer& layer) override;
  void Progress(const Task& task, TaskProgressReport::State state, int depth,
                const std::vector<std::string>& removed, const std::string& reason) override;
  void Pulse() override;  // also from the planner and wherever the worker waits
  bool StopRequested() const override;
  bool Wait(double seconds) override;
  void HoldWhileHung() override;
  // Main thread: aborts the process when the worker has not pulsed for worker_timeout.
  void CheckWorker();
  // Main thread: makes and starts the agent's participant once the scene tells its cell
  // (or with `reads`, to publish a failure before any scene came); a half-made one goes.
  void OpenParticipantOnce(std::optional<AgentReads> reads = std::nullopt);
  void CloseParticipant();

  CommonOptions common_;
  AgentOptions options_;
  std::string robot_id_;
  std::string started_at_;
  TraceWriter trace_;  // thread-safe
  dds::Identity identity_;

  // State shared with the DDS callbacks, declared before the DDS entities so that it
  // outlives them: the coordination (the run's course, the world as seen, the motion
  // claims) and the results of this arm's commands.
  mutable std::mutex mutex_;
  std::optional<AgentCoordinator> coord_;  // made in the constructor
  std::map<std::uint64_t, ExecResult> results_;  // by request id
  std::condition_variable cv_;
  // What this robot reads (partitions), from the latest scene, for the main thread to open.
  std::optional<AgentReads> cell_reads_;
  // Creates object_reader_, robot_reader_, reservation_reader_, grant_reader_ and
  // peer_status_reader_ (main thread).
  void OpenCellReaders(const AgentReads& reads);
  // Makes participant_ with every reader and writer, and starts it.
  void OpenParticipant(const AgentReads& reads);

  // Main thread only.
  std::unique_ptr<ObstacleSelector> selector_;  // once the scene and the description are known
  double worker_longest_silence_s_ = 0;
  std::chrono::steady_clock::duration last_check_{};  // of CheckWorker

  task::Domain domain_;
  // The worker, made by Run; its thread runs it, the report reads it under mutex_.
  std::optional<AgentWorker> worker_;
  StopSignal* stop_ = nullptr;  // Run's
  std::mutex publish_mutex_;  // serialises PublishClaim and PublishGrants
  std::vector<ClaimRef> published_grants_;  // guarded by publish_mutex_
  std::uint64_t grants_revision_ = ~0ull;   // claims().revision() they were made at; ditto
  std::thread worker_thread_;
  std::atomic<std::int64_t> worker_pulse_ns_{0};  // steady clock, the worker's last pulse
  std::atomic<bool> worker_done_{false};          // the worker has returned

  // Until the agent's own participant is made: one that reads only the scene.
  std::unique_ptr<dds::Participant> first_participant_;
  std::unique_ptr<dds::Reader<msg::SceneInfoPubSubType>> first_scene_reader_;
  // Made by OpenParticipant on the main thread, which alone reads and resets these
  // pointers; the worker uses the writers only once a task came through them.
  std::unique_ptr<dds::Participant> participant_;
  std::optional<AgentReads> cell_readers_;  // what the cell's readers read
  std::unique_ptr<dds::Writer<msg::AgentStatusPubSubType>> status_writer_;
  std::unique_ptr<dds::Reader<msg::SceneInfoPubSubType>> scene_reader_;
  std::unique_ptr<dds::Reader<msg::ObjectStatePubSubType>> object_reader_;
  std::unique_ptr<dds::Reader<msg::RobotStatePubSubType>> robot_reader_;
  std::unique_ptr<dds::Reader<msg::WorldStatusPubSubType>> world_status_reader_;
  std::unique_ptr<dds::Reader<msg::RunStatusPubSubType>> run_reader_;
  std::unique_ptr<dds::Reader<msg::TargetAnnouncementPubSubType>> announce_reader_;
  std::unique_ptr<dds::Reader<msg::AssignmentSetPubSubType>> assignment_reader_;
  std::unique_ptr<dds::Writer<msg::BidPubSubType>> bid_writer_;
  std::unique_ptr<dds::Writer<msg::AssignmentAckPubSubType>> ack_writer_;
  std::unique_ptr<dds::Writer<msg::TrajectoryCommandPubSubType>> command_writer_;
  std::unique_ptr<dds::Reader<msg::ExecutionResultPubSubType>> result_reader_;
  std::unique_ptr<dds::Writer<msg::MotionReservationPubSubType>> reservation_writer_;
  std::unique_ptr<dds::Reader<msg::MotionReservationPubSubType>> reservation_reader_;
  std::unique_ptr<dds::Writer<msg::MotionGrantsPubSubType>> grant_writer_;
  std::unique_ptr<dds::Reader<msg::MotionGrantsPubSubType>> grant_reader_;
  std::unique_ptr<dds::Reader<msg::AgentStatusPubSubType>> peer_status_reader_;
  std::unique_ptr<dds::Writer<msg::TaskProgressPubSubType>> progress_writer_;
};

}  // namespace mrtmp::agents
