#include "mrtmp/wire/run_status.h"

#include <array>
#include <utility>

#include "mrtmp/wire/convert.h"

namespace mrtmp::wire {

namespace {

constexpr std::array<std::pair<AgentActivity, msg::AgentActivity>, 8> kActivities{{
    {AgentActivity::kStarting, msg::AGENT_STARTING},
    {AgentActivity::kWaiting, msg::AGENT_WAITING},
    {AgentActivity::kReady, msg::AGENT_READY},
    {AgentActivity::kBidding, msg::AGENT_BIDDING},
    {AgentActivity::kPlanning, msg::AGENT_PLANNING},
    {AgentActivity::kExecuting, msg::AGENT_EXECUTING},
    {AgentActivity::kFailed, msg::AGENT_FAILED},
    {AgentActivity::kStopping, msg::AGENT_STOPPING},
}};

constexpr std::array<std::pair<RunPhase, msg::RunState>, 5> kPhases{{
    {RunPhase::kWaitingForWorld, msg::RUN_WAITING_FOR_WORLD},
    {RunPhase::kWaitingForAgents, msg::RUN_WAITING_FOR_AGENTS},
    {RunPhase::kAnnounced, msg::RUN_ANNOUNCED},
    {RunPhase::kAllocated, msg::RUN_ALLOCATED},
    {RunPhase::kFinished, msg::RUN_FINISHED},
}};

// The message's value of `ours`; `fallback` for a value off the table.
template <class A, class B, std::size_t N>
B ToWire(const std::array<std::pair<A, B>, N>& table, A ours, B fallback) {
  for (const auto& [a, b] : table) {
    if (a == ours) return b;
  }
  return fallback;
}

template <class A, class B, std::size_t N>
A FromWire(const std::array<std::pair<A, B>, N>& table, B theirs, A fallback) {
  for (const auto& [a, b] : table) {
    if (b == theirs) return a;
  }
  return fallback;
}

}  // namespace

msg::AgentStatus EncodeAgentStatus(const AgentStatusReport& s) {
  msg::AgentStatus m;
  m.robot_id(s.robot_id);
  m.agent_epoch(s.epoch);
  m.activity(ToWire(kActivities, s.activity, msg::AGENT_FAILED));
  m.scene_complete(s.scene_complete);
  m.scene_digest(s.scene_digest);
  m.world_version(s.world_version);
  m.objects_known(s.objects_known);
  m.last_round(s.last_round);
  m.current_target(s.current_target);
  m.pid(s.pid);
  m.host(s.host);
  return m;
}

AgentStatusReport DecodeAgentStatus(const msg::AgentStatus& m) {
  AgentStatusReport s;
  s.robot_id = m.robot_id().to_string();
  s.epoch = m.agent_epoch();
  s.activity = FromWire(kActivities, m.activity(), AgentActivity::kFailed);
  s.scene_complete = m.scene_complete();
  s.scene_digest = m.scene_digest().to_string();
  s.world_version = m.world_version();
  s.objects_known = m.objects_known();
  s.last_round = m.last_round();
  s.current_target = m.current_target().to_string();
  s.pid = m.pid();
  s.host = m.host().to_string();
  return s;
}

msg::RunStatus EncodeRunStatus(const RunStatusReport& s) {
  msg::RunStatus m;
  m.state(ToWire(kPhases, s.phase, msg::RUN_FINISHED));
  m.success(s.success);
  m.summary(s.summary);
  m.round_id(s.round);
  m.allocation_epoch(s.allocation_epoch);
  for (const auto& a : s.live_agents) m.live_agents().push_back(a);
  for (const auto& t : s.targets_done) m.targets_done().push_back(t);
  for (const auto& t : s.targets_failed) m.targets_failed().push_back(t);
  return m;
}

RunStatusReport DecodeRunStatus(const msg::RunStatus& m) {
  RunStatusReport s;
  s.phase = FromWire(kPhases, m.state(), RunPhase::kFinished);
  s.success = m.success();
  s.summary = m.summary().to_string();
  s.round = m.round_id();
  s.allocation_epoch = m.allocation_epoch();
  s.live_agents = Strings(m.live_agents());
  s.targets_done = Strings(m.targets_done());
  s.targets_failed = Strings(m.targets_failed());
  return s;
}

}  // namespace mrtmp::wire
