#include "mrtmp/common/run_messages.h"

namespace mrtmp {

const char* AgentActivityName(AgentActivity a) {
  switch (a) {
    case AgentActivity::kStarting:
      return "starting";
    case AgentActivity::kWaiting:
      return "waiting";
    case AgentActivity::kReady:
      return "ready";
    case AgentActivity::kBidding:
      return "bidding";
    case AgentActivity::kPlanning:
      return "planning";
    case AgentActivity::kExecuting:
      return "executing";
    case AgentActivity::kFailed:
      return "failed";
    case AgentActivity::kStopping:
      return "stopping";
  }
  return "unknown";
}

const char* RunPhaseName(RunPhase phase) {
  switch (phase) {
    case RunPhase::kWaitingForWorld:
      return "waiting_for_world";
    case RunPhase::kWaitingForAgents:
      return "waiting_for_agents";
    case RunPhase::kAnnounced:
      return "announced";
    case RunPhase::kAllocated:
      return "allocated";
    case RunPhase::kFinished:
      return "finished";
  }
  return "unknown";
}

}  // namespace mrtmp
