// The agent's half that moves the arm: the worker's link to the topics, motion claims
// and grants, and the execution of each motion under the claim rule.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "agent_topics.h"
#include "fault_injection.h"
#include "mrtmp/agents/motion_execution.h"
#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"

namespace mrtmp::agents {

// What the worker asks of the process (AgentWorker::Link).
bool AgentNode::StopRequested() const { return stop_->stop_requested(); }
bool AgentNode::Wait(double seconds) {
  return !stop_->WaitFor(std::chrono::duration<double>(seconds));
}
void AgentNode::HoldWhileHung() { WaitWhileHung(*stop_, "worker", true); }

void AgentNode::PublishClaim() {
  std::lock_guard<std::mutex> publishing(publish_mutex_);
  msg::MotionReservation r;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    r = wire::EncodeClaim(coord_->claims().own());
  }
  if (!topics_->claim.Write(r)) spdlog::error("could not publish the motion claim");
}

void AgentNode::PublishGrants(bool always) {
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

// Motion claims keep the arms apart (no arm-arm contact, ever): MotionExecution carries
// the motion through claim, grants, command and release; this maps its steps to the
// topics and waits for what it waits for.
WorldPort::ExecOutcome AgentNode::Execute(const ArmMotion& m, MotionLayer& motion) {
  StopSignal& stop = *stop_;
  Pulse();
  if (WaitWhileHung(stop, "worker", true)) {
    // The others may have taken the task over meanwhile.
    std::lock_guard<std::mutex> lock(mutex_);
    if (coord_->Revoked())
      return {WorldPort::ExecStatus::kFailed, "the task was taken away while this agent hung", 0};
  }
  MotionExecution::Options o;
  o.world_wait = options_.wait;
  o.grant_timeout = options_.grant_timeout;
  MotionExecution exec(m, motion.SweptVolume(m, 0.02), motion.model().description(), robot_id_,
                       incarnation_, o, Now());
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    Pulse();
    if (exec.phase() == MotionExecution::Phase::kExecuting && HangRequested(true)) {
      lock.unlock();  // fault injection: the worker stops mid-motion
      WaitWhileHung(stop, "worker", true);
      lock.lock();
    }
    // Outside the lock: matched() takes Fast DDS's, and its callbacks take ours.
    lock.unlock();
    const bool heard = topics_->command.matched() > 0;
    lock.lock();
    MotionExecution::Step step = exec.Advance(
        {coord_->view(), coord_->claims(), coord_->world_alive(), heard,
         stop.stop_requested() || coord_->run_finished(), coord_->world_version(), results_,
         [&] { return motion.StillValid(coord_->Snapshot(motion.model()), m); }},
        Now());
    if (step.Idle()) {
      // Every event notifies cv_; the deadlines are in seconds, the pulse every second.
      const double wait = std::clamp(exec.deadline() - Now(), 0.01, 1.0);
      cv_.wait_for(lock, std::chrono::duration<double>(wait));
      continue;
    }
    if (step.activity) coord_->SetActivity(*step.activity);
    lock.unlock();
    if (!step.note.empty()) spdlog::info("{}", step.note);
    if (step.publish_claim) PublishClaim();
    if (step.publish_grants) PublishGrants();
    bool sent = true;
    if (step.command) sent = topics_->command.Write(wire::EncodeCommand(*step.command));
    if (step.outcome) return std::move(*step.outcome);
    lock.lock();
    if (!sent) exec.CommandNotSent();
  }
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
