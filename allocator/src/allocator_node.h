#pragma once

// The allocator process's DDS adapter: feeds the work cells' RunCoordinators (CellRuns) with the world's scene and
// the agents' status, and publishes its announcements and the run status.

#include <chrono>
#include <memory>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>

#include "mrtmp/allocator/cell_runs.h"
#include "mrtmp/common/dds.h"
#include "mrtmp/common/journal.h"
#include "mrtmp/common/process.h"
#include "mrtmp/common/trace.h"
#include "mrtmp/msg/allocation.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/world.h"
#include "mrtmp/msg/worldPubSubTypes.h"

namespace mrtmp::allocator {

struct AllocatorOptions {
  RunCoordinator::Options coordinator;
  double linger = 5.0;  ///< s to wait, once finished, for the other roles to leave
  /// s without a status sample after which a live agent counts as hung and is treated as
  /// gone (its status comes every second); 0: never.
  double hang_timeout = 5.0;
  /// Append-only journal of the run's state; read back at start (a restart goes on from
  /// it). Empty: none.
  std::string journal;
};

class AllocatorNode : public Role {
 public:
  AllocatorNode(const CommonOptions& common, const AllocatorOptions& options);
  ~AllocatorNode() override;
  int Run(StopSignal& stop) override;

 private:
  double Now() const;
  // Precondition: mutex_ held.
  msg::RunStatus RunStatusMessage() const;
  nlohmann::json Report() const;

  CommonOptions common_;
  AllocatorOptions options_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  mutable std::mutex mutex_;
  CellRuns runs_;  // one course of rounds per work cell
  std::string scene_name_;
  nlohmann::json announcements_ = nlohmann::json::array();
  nlohmann::json bids_ = nlohmann::json::array();
  nlohmann::json allocations_ = nlohmann::json::array();
  std::uint64_t bids_refused_ = 0;
  std::uint64_t progress_refused_ = 0;
  std::uint64_t hung_agents_ = 0;  // agents found hung (ExpireSilentAgents)
  nlohmann::json target_requests_ = nlohmann::json::array();
  std::vector<msg::TargetReply> replies_;  // to write from the run loop
  std::unique_ptr<Journal> journal_;
  std::string journaled_state_;  // the last state written, to write only changes
  bool resumed_ = false;         // restored from the journal
  // Report entries not yet journaled: (report key, entry).
  std::vector<std::pair<std::string, nlohmann::json>> unjournaled_;
  void Journalise();                       // caller holds mutex_
  std::uint64_t allocation_stamp_ns_ = 0;  // wall clock when the newest allocation went out
  std::string started_at_;
  std::unique_ptr<TraceWriter> trace_;  // thread-safe; used by the readers' callbacks

  dds::Identity identity_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::Writer<msg::RunStatusPubSubType>> run_writer_;
  std::unique_ptr<dds::Writer<msg::TargetAnnouncementPubSubType>> announce_writer_;
  std::unique_ptr<dds::Reader<msg::SceneInfoPubSubType>> scene_reader_;
  std::unique_ptr<dds::Reader<msg::AgentStatusPubSubType>> agent_reader_;
  std::unique_ptr<dds::Writer<msg::AssignmentSetPubSubType>> assignment_writer_;
  std::unique_ptr<dds::Reader<msg::BidPubSubType>> bid_reader_;
  std::unique_ptr<dds::Reader<msg::AssignmentAckPubSubType>> ack_reader_;
  std::unique_ptr<dds::Reader<msg::TaskProgressPubSubType>> progress_reader_;
  std::unique_ptr<dds::Writer<msg::TargetReplyPubSubType>> reply_writer_;
  std::unique_ptr<dds::Reader<msg::TargetRequestPubSubType>> request_reader_;
};

}  // namespace mrtmp::allocator
