#include "mrtmp/allocator/run_coordinator.h"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace mrtmp::allocator {

const char* RunPhaseName(RunPhase phase) {
  switch (phase) {
    case RunPhase::kWaitingForWorld:
      return "waiting_for_world";
    case RunPhase::kWaitingForAgents:
      return "waiting_for_agents";
    case RunPhase::kAnnounced:
      return "announced";
    case RunPhase::kFinished:
      return "finished";
  }
  return "unknown";
}

void RunCoordinator::OnScene(const std::vector<std::string>& robots,
                             const std::vector<std::string>& targets, const std::string& digest,
                             double now) {
  if (phase_ != RunPhase::kWaitingForWorld) return;
  robots_ = robots;
  targets_ = targets;
  digest_ = digest;
  scene_time_ = now;
  phase_ = RunPhase::kWaitingForAgents;
  ++revision_;
  // Agents that arrived before the scene may be strangers after all.
  for (auto it = agents_.begin(); it != agents_.end();) {
    if (std::find(robots_.begin(), robots_.end(), it->first) == robots_.end()) {
      strangers_.insert(it->first);
      it = agents_.erase(it);
    } else {
      ++it;
    }
  }
}

void RunCoordinator::OnAgent(const AgentInfo& agent, double) {
  if (phase_ != RunPhase::kWaitingForWorld &&
      std::find(robots_.begin(), robots_.end(), agent.robot_id) == robots_.end()) {
    if (strangers_.insert(agent.robot_id).second) ++revision_;
    return;
  }
  auto it = agents_.find(agent.robot_id);
  const bool changed = it == agents_.end() || it->second.epoch != agent.epoch ||
                       Ready(it->second) != Ready(agent) ||
                       it->second.last_round != agent.last_round;
  agents_[agent.robot_id] = agent;
  if (changed) ++revision_;
}

void RunCoordinator::OnAgentLost(const std::string& robot_id, double) {
  if (agents_.erase(robot_id) == 0) return;
  ++revision_;
}

bool RunCoordinator::Ready(const AgentInfo& a) const {
  return a.scene_complete && !digest_.empty() && a.scene_digest == digest_;
}

std::vector<std::string> RunCoordinator::LiveAgents() const {
  std::vector<std::string> out;
  for (const auto& [id, a] : agents_) out.push_back(id);
  return out;
}

std::vector<std::string> RunCoordinator::ReadyAgents() const {
  std::vector<std::string> out;
  for (const auto& [id, a] : agents_) {
    if (Ready(a)) out.push_back(id);
  }
  return out;
}

void RunCoordinator::Finish(bool success, std::string summary) {
  phase_ = RunPhase::kFinished;
  success_ = success;
  summary_ = std::move(summary);
  ++revision_;
}

std::optional<Announcement> RunCoordinator::Tick(double now) {
  if (phase_ == RunPhase::kWaitingForAgents) {
    const auto ready = ReadyAgents();
    const bool all = ready.size() == robots_.size();
    const bool waited = now - scene_time_ >= options_.agent_wait;
    if (!all && !waited) return std::nullopt;
    if (ready.empty()) {
      Finish(false, fmt::format("no agent with the scene joined within {} s (robots: {})",
                                options_.agent_wait, fmt::join(robots_, ", ")));
      return std::nullopt;
    }
    Announcement a{++round_id_, targets_, ready};
    invited_ = ready;
    announce_time_ = now;
    phase_ = RunPhase::kAnnounced;
    ++revision_;
    return a;
  }
  if (phase_ == RunPhase::kAnnounced) {
    std::vector<std::string> acked, lost, silent;
    for (const auto& id : invited_) {
      auto it = agents_.find(id);
      if (it == agents_.end()) {
        lost.push_back(id);
      } else if (it->second.last_round >= round_id_) {
        acked.push_back(id);
      } else {
        silent.push_back(id);
      }
    }
    const bool timed_out = now - announce_time_ >= options_.ack_timeout;
    if (!silent.empty() && !timed_out) return std::nullopt;
    if (lost.empty() && silent.empty()) {
      Finish(true, fmt::format("{} agent(s) ({}) have the scene {} and acknowledged round {} "
                               "(targets {}); allocation and planning are not part of this build",
                               acked.size(), fmt::join(acked, ", "), digest_, round_id_,
                               fmt::join(targets_, ", ")));
    } else {
      std::string why;
      if (!lost.empty()) why += fmt::format("lost before acknowledging: {}", fmt::join(lost, ", "));
      if (!silent.empty()) {
        why += fmt::format("{}no acknowledgement within {} s: {}", why.empty() ? "" : "; ",
                           options_.ack_timeout, fmt::join(silent, ", "));
      }
      Finish(false, fmt::format("round {} failed: {}", round_id_, why));
    }
  }
  return std::nullopt;
}

}  // namespace mrtmp::allocator
