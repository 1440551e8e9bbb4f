#pragma once

/// @file
/// How the run stands, on the wire: each agent's status (topic agent/status,
/// msg::AgentStatus), which the allocator and the world read, and the allocator's run
/// status (run/status, msg::RunStatus), which every role reads. Headers are left to the
/// writers, which stamp them; strings longer than their bound are cut.

#include "mrtmp/common/run_messages.h"
#include "mrtmp/msg/run.h"

namespace mrtmp::wire {

msg::AgentStatus EncodeAgentStatus(const AgentStatusReport& status);
/// Every field as sent; an unknown activity reads as kFailed.
AgentStatusReport DecodeAgentStatus(const msg::AgentStatus& message);

msg::RunStatus EncodeRunStatus(const RunStatusReport& status);
/// Every field as sent; an unknown state reads as kFinished (a reader stops rather than
/// waits for a run it cannot follow).
RunStatusReport DecodeRunStatus(const msg::RunStatus& message);

}  // namespace mrtmp::wire
