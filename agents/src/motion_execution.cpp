#include "mrtmp/agents/motion_execution.h"

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace mrtmp::agents {

namespace {

// At most `n` boxes, each neighbouring pair merged into one box holding both until they fit.
std::vector<Eigen::AlignedBox3d> AtMost(std::vector<Eigen::AlignedBox3d> boxes, std::size_t n) {
  while (boxes.size() > n) {
    std::vector<Eigen::AlignedBox3d> merged;
    for (std::size_t k = 0; k < boxes.size(); k += 2) {
      Eigen::AlignedBox3d b = boxes[k];
      if (k + 1 < boxes.size()) b.extend(boxes[k + 1]);
      merged.push_back(b);
    }
    boxes = std::move(merged);
  }
  return boxes;
}

}  // namespace

MotionExecution::MotionExecution(const ArmMotion& motion, std::vector<Eigen::AlignedBox3d> swept,
                                 const RobotDescription& description, std::string robot_id,
                                 std::uint64_t epoch, Options options, double now)
    : motion_(motion),
      swept_(AtMost(std::move(swept), MotionClaim::kMaxBoxes)),
      description_(description),
      robot_id_(std::move(robot_id)),
      epoch_(epoch),
      options_(options),
      deadline_(now + options.world_wait) {}

void MotionExecution::CommandNotSent() {
  if (phase_ == Phase::kExecuting) command_lost_ = true;
}

MotionExecution::Step MotionExecution::Finish(const Inputs& in, Outcome outcome, bool withdraw) {
  Step step;
  if (withdraw) {
    const auto& arm = in.view.own_arm();
    in.claims.Release(arm ? arm->version : 0);
    step.publish_claim = step.publish_grants = true;
  }
  if (phase_ == Phase::kExecuting || phase_ == Phase::kArriving)
    step.activity = AgentActivity::kPlanning;
  phase_ = Phase::kDone;
  step.outcome = std::move(outcome);
  return step;
}

ArmCommand MotionExecution::Command(std::uint64_t world_version) const {
  ArmCommand c;
  c.robot_id = robot_id_;
  c.epoch = epoch_;
  c.request_id = request_;
  c.world_version = world_version;
  c.joint_names = motion_.joint_names;
  for (std::size_t k = 0; k < motion_.t.size(); ++k)
    c.waypoints.push_back({motion_.t[k], motion_.q[k], motion_.qd[k], motion_.qdd[k]});
  for (const auto& g : motion_.gripper) c.gripper.push_back({g.t, g.close, g.width, g.object});
  return c;
}

// The arm's states show it where the motion ends, holding what it should: the next plan
// starts from there (the world's states may trail its result).
bool MotionExecution::Arrived(const WorldView& view) const {
  const auto& arm = view.own_arm();
  if (!arm || arm->held_object != motion_.held_after) return false;
  if (motion_.path.empty()) return true;
  const Eigen::VectorXd& end = motion_.path.back();
  for (std::size_t i = 0; i < arm->joint_names.size() && i < arm->positions.size(); ++i) {
    const int j = description_.JointIndex(arm->joint_names[i]);
    if (j < 0 || j >= end.size() ||
        description_.joints[j].type == ActuatedJoint::Type::kPrismatic)
      continue;
    if (std::abs(arm->positions[i] - end[j]) > 1e-3) return false;
  }
  return true;
}

MotionExecution::Step MotionExecution::Advance(const Inputs& in, double now) {
  switch (phase_) {
    case Phase::kAwaitWorld: {
      if (!in.world_alive || !in.world_hears_commands) {
        const char* why = !in.world_alive ? "the world is gone"
                                          : "the world does not hear this agent's commands";
        if (in.stopping) return Finish(in, {Status::kStopped, why, 0}, false);
        if (now >= deadline_) return Finish(in, {Status::kConflict, why, 0}, false);
        return {};
      }
      if (in.stopping) return Finish(in, {Status::kStopped, "stopping", 0}, false);
      const double sim = in.view.sim_time();
      request_ = in.claims.Claim(std::move(swept_), sim, sim + motion_.duration()).ref.request;
      phase_ = Phase::kAwaitGrants;
      deadline_ = now + options_.grant_timeout;
      // Granted at once (no peer, or all granted before): goes on in the same call.
      Step next = Advance(in, now);
      next.publish_claim = next.publish_grants = true;
      return next;
    }
    case Phase::kAwaitGrants: {
      if (in.stopping) return Finish(in, {Status::kStopped, "stopping", 0}, true);
      const MotionClaims::Decision d = in.claims.TryExecute();
      if (d.verdict == MotionClaims::Verdict::kWait) {
        if (now < deadline_) return {};
        return Finish(in,
                      {Status::kConflict,
                       fmt::format("no grant within {} s from {}", options_.grant_timeout,
                                   fmt::join(d.waiting_for, ", ")),
                       0},
                      true);
      }
      if (d.verdict == MotionClaims::Verdict::kYield) {
        const auto& arm = in.view.own_arm();
        in.claims.Release(arm ? arm->version : 0);
        first_ = d.first;
        phase_ = Phase::kYielding;
        deadline_ = now + options_.yield_wait;
        Step step;
        step.publish_claim = step.publish_grants = true;
        step.note = fmt::format("request {}: {}'s motion holds the space; waiting for it",
                                request_, first_.robot);
        return step;
      }
      // Granted and taken: an arm that moved and stopped while this one planned or waited
      // is checked where it stands (its claim may be released already).
      if (in.still_valid && !in.still_valid())
        return Finish(in, {Status::kConflict, "another arm moved into the plan", 0}, true);
      phase_ = Phase::kExecuting;
      sim_start_ = in.view.sim_time();
      sent_at_ = now;
      outages_at_command_ = in.world_outages;
      command_version_ = in.world_version;
      deadline_ = now + options_.result_wall_base +
                  options_.result_wall_per_second * motion_.duration();
      Step step;
      step.publish_claim = true;  // executing
      step.activity = AgentActivity::kExecuting;
      step.command = Command(in.world_version);
      return step;
    }
    case Phase::kYielding:
      if (!in.stopping && in.claims.Holds(first_) && now < deadline_) return {};
      // The next plan starts from a view in which that arm is at rest where it stopped
      // (its states may reach this agent after its release does).
      phase_ = Phase::kAwaitRest;
      deadline_ = now + options_.rest_wait;
      [[fallthrough]];
    case Phase::kAwaitRest: {
      const auto& arms = in.view.arms();
      const auto arm = arms.find(first_.robot);
      const bool at_rest =
          arm != arms.end() && arm->second.version >= in.claims.ReleasedAt(first_.robot);
      if (!in.stopping && !at_rest && now < deadline_) return {};
      return Finish(in, {Status::kConflict, "waited for " + first_.robot, 0}, false);
    }
    case Phase::kExecuting: {
      if (command_lost_)
        return Finish(in, {Status::kFailed, "could not publish the command", 0}, true);
      const auto r = in.results.find(request_);
      if (r != in.results.end()) {
        // Refused by a world newer than the one the command was made against
        // (Simulation::Submit): the world restarted; plan again from where the arm is.
        const bool stale = r->second.status == mrtmp::ExecStatus::kRejected &&
                           (r->second.world_version >> 32) > (command_version_ >> 32);
        result_ = {r->second.status == mrtmp::ExecStatus::kDone ? Status::kDone : Status::kFailed,
                   r->second.reason, r->second.execution_time};
        in.results.erase(r);
        if (stale)
          return Finish(in, {Status::kConflict, "the world restarted during the motion", 0}, true);
        if (result_.status != Status::kDone) return Finish(in, result_, true);
        phase_ = Phase::kArriving;
        deadline_ = now + options_.arrive_wait;
        return Advance(in, now);
      }
      if (in.stopping) return Finish(in, {Status::kStopped, "", 0}, true);
      // Not a revocation: the arm may be moving; its claim holds until a world says it
      // stopped. While no world speaks, that may be a world that has the command (a late
      // loss of its predecessor, a partition): wait for one, up to the world wait.
      if (!in.world_alive) {
        if (!lost_since_) lost_since_ = now;
        if (now - *lost_since_ < options_.world_wait) return {};
        return Finish(in, {Status::kConflict, "the world went away during the motion", 0}, true);
      }
      lost_since_.reset();
      if (in.world_outages != outages_at_command_) {
        // The world went away and is back: the same world, or a restarted one whose states
        // came before its status, has a command made against it; a restarted world refuses
        // one made against its predecessor (Simulation::Submit): plan again from where the
        // arm is.
        if ((command_version_ >> 32) < (in.world_version >> 32))
          return Finish(in, {Status::kConflict, "the world went away during the motion", 0}, true);
        outages_at_command_ = in.world_outages;
      }
      const double sim_elapsed = in.view.sim_time() - sim_start_;
      if (sim_elapsed > motion_.duration() + options_.result_sim_margin || now >= deadline_) {
        return Finish(in,
                      {Status::kFailed,
                       fmt::format("no result from the world within {:.0f} simulated s of the "
                                   "command ({:.0f} s wall)",
                                   sim_elapsed, now - sent_at_),
                       0},
                      true);
      }
      return {};
    }
    case Phase::kArriving:
      if (!Arrived(in.view) && now < deadline_) return {};
      return Finish(in, result_, true);
    case Phase::kDone:
      return {};
  }
  return {};
}

}  // namespace mrtmp::agents
