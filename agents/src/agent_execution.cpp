// The worker's link to the topics (AgentWorker::Link): commands, motion claims and
// grants, progress.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "agent_topics.h"
#include "fault_injection.h"
#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"

namespace mrtmp::agents {

// What the worker asks of the process (AgentWorker::Link).
bool AgentNode::StopRequested() const { return stop_->stop_requested(); }
bool AgentNode::Wait(double seconds) {
  return !stop_->WaitFor(std::chrono::duration<double>(seconds));
}
bool AgentNode::HoldWhileHung() { return WaitWhileHung(*stop_, "worker", true); }

void AgentNode::PublishClaim() {
  std::lock_guard<std::mutex> publishing(publish_mutex_);
  msg::MotionReservation r;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    r = wire::EncodeClaim(coord_->claims().own());
  }
  if (!topics_->claim.Write(r)) spdlog::error("could not publish the motion claim");
}

void AgentNode::WriteGrants(bool always) {
  std::lock_guard<std::mutex> publishing(publish_mutex_);  // the newest go out last
  std::optional<MotionGrants> g;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    g = coord_->claims().GrantsToPublish(always);
  }
  if (!g) return;
  const bool sent = topics_->grants.Write(wire::EncodeGrants(*g));  // Write stamps its header
  if (!sent) spdlog::error("could not publish the grants");
  std::lock_guard<std::mutex> lock(mutex_);
  coord_->claims().GrantsPublished(*g, sent);
}

bool AgentNode::CommandsHeard() { return topics_->command.matched() > 0; }

bool AgentNode::SendCommand(const ArmCommand& command) {
  return topics_->command.Write(wire::EncodeCommand(command));
}

void AgentNode::Progress(const Task& task, TaskProgressReport::State state, int depth,
                         const std::vector<std::string>& removed, const std::string& reason) {
  if (task.kind != Task::Kind::kPick) return;  // progress is the picker's to tell
  TaskProgressReport p{task.target, robot_id_, 0, state, removed,
                       static_cast<std::uint32_t>(depth), reason};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    p.allocation_epoch = coord_->allocation_epoch();
  }
  msg::TaskProgress m = wire::EncodeProgress(p);  // Write stamps its header
  if (!topics_->progress.Write(m))
    spdlog::error("could not publish the progress of {}", task.target);
}

}  // namespace mrtmp::agents
