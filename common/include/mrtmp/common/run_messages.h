#pragma once

/// @file
/// How the run stands, as every role sees it: each agent's status (topic agent/status),
/// the allocator's run status (run/status), and the liveness both carry. mrtmp::wire makes
/// the messages (msg::AgentStatus, msg::RunStatus) and reads them back
/// (wire/run_status.h).

#include <cstdint>
#include <string>
#include <vector>

namespace mrtmp {

/// What an agent is doing.
enum class AgentActivity {
  kStarting,
  kWaiting,
  kReady,
  kBidding,
  kPlanning,
  kExecuting,
  kFailed,
  kStopping
};

/// "starting", "waiting", "ready", "bidding", "planning", "executing", "failed", "stopping".
const char* AgentActivityName(AgentActivity activity);

/// One agent's status, published periodically; its writer's liveness is the agent's.
struct AgentStatusReport {
  std::string robot_id;
  std::uint64_t epoch = 0;  ///< the agent process's incarnation
  AgentActivity activity = AgentActivity::kStarting;
  bool scene_complete = false;  ///< scene, every object and its own arm received
  std::string scene_digest;
  std::uint64_t world_version = 0;  ///< newest world version seen
  std::uint32_t objects_known = 0;
  std::uint64_t last_round = 0;  ///< newest announcement round seen
  std::string current_target;
  std::uint32_t pid = 0;
  std::string host;

  bool operator==(const AgentStatusReport&) const = default;
};

/// Where the allocator's run stands (paper sec. 3.2: rounds, then their allocations).
enum class RunPhase { kWaitingForWorld, kWaitingForAgents, kAnnounced, kAllocated, kFinished };

/// "waiting_for_world", "waiting_for_agents", "announced", "allocated", "finished".
const char* RunPhaseName(RunPhase phase);

/// The allocator's run status; every role stops once it reads kFinished.
struct RunStatusReport {
  RunPhase phase = RunPhase::kWaitingForWorld;
  bool success = false;  ///< meaningful once phase is kFinished
  std::string summary;
  std::uint64_t round = 0;
  std::uint64_t allocation_epoch = 0;
  std::vector<std::string> live_agents;
  std::vector<std::string> targets_done;
  std::vector<std::string> targets_failed;

  bool operator==(const RunStatusReport&) const = default;
};

}  // namespace mrtmp
