// The agent's worker thread: the TMP loop over its tasks, and the execution of each
// motion under the motion-claim rule (AgentNode's half that plans and moves the arm).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "agent_node.h"
#include "fault_injection.h"
#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"

namespace mrtmp::agents {

namespace {

using Clock = std::chrono::steady_clock;
using Progress = TaskProgressReport::State;

}  // namespace

// The TMP loop's world: this agent's view for sensing, DDS for execution.
class AgentNode::Port : public WorldPort {
 public:
  Port(AgentNode& node, MotionLayer& motion, StopSignal& stop)
      : node_(node), motion_(motion), stop_(stop) {}
  WorldSnapshot Sense() override {
    node_.Pulse();
    std::lock_guard<std::mutex> lock(node_.mutex_);
    return node_.coord_->Snapshot(*node_.model_);
  }
  ExecOutcome Execute(const ArmMotion& motion) override {
    const double t_start = TraceNow();
    ExecOutcome out = node_.ExecuteMotion(motion, motion_, stop_);
    if (node_.trace_.enabled()) {
      // The motion as planned, about 30 of its waypoints and the last (the world's states
      // show how the arm really went), and what the world said.
      nlohmann::json waypoints = nlohmann::json::array();
      const std::size_t n = motion.q.size();
      const auto add = [&](const Eigen::VectorXd& q) {
        waypoints.push_back(TraceRounded(std::vector<double>(q.data(), q.data() + q.size())));
      };
      for (std::size_t k = 0; k + 1 < n; k += (n + 29) / 30) add(motion.q[k]);
      if (n > 0) add(motion.q.back());
      static const char* const kStatus[] = {"done", "failed", "conflict", "stopped"};
      node_.trace_.Write("plan", {{"started", t_start},
                                  {"duration", motion.duration()},
                                  {"held", motion.held},
                                  {"held_after", motion.held_after},
                                  {"waypoints", std::move(waypoints)},
                                  {"outcome", kStatus[static_cast<int>(out.status)]},
                                  {"reason", out.reason},
                                  {"sim_seconds", out.sim_seconds}});
    }
    return out;
  }
  bool Wait(double seconds) override {
    node_.Pulse();
    return !stop_.WaitFor(std::chrono::duration<double>(seconds)) && !Stopped();
  }
  bool Stopped() const override {
    node_.Pulse();
    if (stop_.stop_requested()) return true;
    std::lock_guard<std::mutex> lock(node_.mutex_);
    return node_.coord_->Over() || node_.coord_->Revoked();
  }

 private:
  AgentNode& node_;
  MotionLayer& motion_;
  StopSignal& stop_;
};

namespace {

// At most `n` boxes: neighbours merged pairwise until they fit.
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

void AgentNode::PublishClaim() {
  std::lock_guard<std::mutex> publishing(publish_mutex_);
  msg::MotionReservation r;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    r = wire::EncodeClaim(coord_->claims().own());
  }
  if (!reservation_writer_->Write(r)) spdlog::error("could not publish the motion claim");
}

void AgentNode::PublishGrants(bool always) {
  std::lock_guard<std::mutex> publishing(publish_mutex_);
  MotionGrants g;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!always && coord_->claims().revision() == grants_revision_) return;
    grants_revision_ = coord_->claims().revision();
    g = coord_->claims().Grants();
  }
  if (!always && g.grants == published_grants_) return;
  msg::MotionGrants m = wire::EncodeGrants(g);  // Write stamps its header
  if (!grant_writer_->Write(m)) {
    spdlog::error("could not publish the grants");
    std::lock_guard<std::mutex> lock(mutex_);
    grants_revision_ = ~0ull;  // tried again on the next round
    return;
  }
  published_grants_ = g.grants;
}

template <class Pred>
bool AgentNode::WaitPulsing(std::unique_lock<std::mutex>& lock, double seconds, Pred pred) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(seconds));
  Pulse();
  while (!cv_.wait_for(lock, std::min<Clock::duration>(std::chrono::seconds(1), end - Clock::now()),
                       pred)) {
    if (Clock::now() >= end) return false;
    Pulse();
  }
  return true;
}

// Motion claims keep the arms apart (no arm-arm contact, ever; the rule: MotionClaims):
// 1. An agent plans against the other arms where they stand now.
// 2. Once the world is there, it claims boxes holding everything the motion sweeps, and
//    waits until every other agent of its work cell grants the claim; granted, the claim
//    executes in the same step (nothing overlapping is granted from then on).
// 3. Where an overlapping claim moves or comes first, it withdraws its claim, waits until
//    that one is released, and plans again from the new state. Without every grant within
//    --grant-timeout, it withdraws and plans again.
// 4. Granted, it checks the plan against the arms where they stand now (one that moved
//    and stopped meanwhile), executes, and releases the claim once the arm has stopped.
// A crashed agent's claim goes when its liveliness does.
WorldPort::ExecOutcome AgentNode::ExecuteMotion(const ArmMotion& m, MotionLayer& motion,
                                                StopSignal& stop) {
  using Outcome = WorldPort::ExecOutcome;
  using Status = WorldPort::ExecStatus;
  Pulse();
  if (WaitWhileHung(stop, "worker", true)) {
    // The others may have taken the task over meanwhile.
    std::lock_guard<std::mutex> lock(mutex_);
    if (coord_->Revoked())
      return {Status::kFailed, "the task was taken away while this agent hung", 0};
  }
  // Execution pauses while the world is gone (a restarted one goes on from its journal):
  // before the claim, so that a granted claim moves at once.
  {
    std::unique_lock<std::mutex> lock(mutex_);
    WaitPulsing(lock, options_.wait, [&] {
      return coord_->world_alive() || stop.stop_requested() || coord_->run_finished();
    });
    if (!coord_->world_alive()) {
      return {stop.stop_requested() || coord_->run_finished() ? Status::kStopped
                                                              : Status::kConflict,
              "the world is gone", 0};
    }
  }
  auto boxes = AtMost(motion.SweptVolume(m, 0.02), 1024);
  std::uint64_t request = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = coord_->view().sim_time();
    request = coord_->claims().Claim(std::move(boxes), now, now + m.duration()).ref.request;
  }
  PublishClaim();
  PublishGrants();
  const auto withdraw = [&] {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto& arm = coord_->view().own_arm();
      coord_->claims().Release(arm ? arm->version : 0);
    }
    PublishClaim();
    PublishGrants();
  };
  // Deciding and taking the space are one step (TryExecute): nothing overlapping is
  // granted between them.
  MotionClaims::Decision decision;
  bool stopping = false;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    WaitPulsing(lock, options_.grant_timeout, [&] {
      stopping = stop.stop_requested() || coord_->run_finished();
      if (stopping) return true;
      decision = coord_->claims().TryExecute();
      return decision.verdict != MotionClaims::Verdict::kWait;
    });
  }
  if (stopping) {
    withdraw();
    return {Status::kStopped, "stopping", 0};
  }
  if (decision.verdict == MotionClaims::Verdict::kWait) {
    withdraw();
    return {Status::kConflict,
            fmt::format("no grant within {} s from {}", options_.grant_timeout,
                        fmt::join(decision.waiting_for, ", ")),
            0};
  }
  if (decision.verdict == MotionClaims::Verdict::kYield) {
    withdraw();
    const ClaimRef first = decision.first;
    spdlog::info("request {}: {}'s motion holds the space; waiting for it", request, first.robot);
    std::unique_lock<std::mutex> lock(mutex_);
    WaitPulsing(lock, 60, [&] {
      return stop.stop_requested() || coord_->run_finished() || !coord_->claims().Holds(first);
    });
    // The next plan starts from a view in which that arm is at rest where it stopped (its
    // states may reach this agent after its release does).
    WaitPulsing(lock, 3, [&] {
      const auto& arms = coord_->view().arms();
      const auto arm = arms.find(first.robot);
      return stop.stop_requested() || coord_->run_finished() ||
             (arm != arms.end() && arm->second.version >= coord_->claims().ReleasedAt(first.robot));
    });
    return {Status::kConflict, "waited for " + first.robot, 0};
  }
  // Granted and taken: an arm that moved and stopped while this one planned or waited is
  // checked where it stands (its claim may be released already).
  bool still_valid = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    still_valid = motion.StillValid(coord_->Snapshot(*model_), m);
  }
  if (!still_valid) {
    withdraw();
    return {Status::kConflict, "another arm moved into the plan", 0};
  }
  PublishClaim();  // executing
  ArmCommand command;
  command.robot_id = robot_id_;
  command.epoch = identity_.incarnation;
  command.request_id = request;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    command.world_version = coord_->world_version();
    coord_->SetActivity(AgentActivity::kExecuting);
  }
  command.joint_names = m.joint_names;
  for (std::size_t k = 0; k < m.t.size(); ++k) command.waypoints.push_back({m.t[k], m.q[k], m.qd[k], m.qdd[k]});
  for (const auto& g : m.gripper) command.gripper.push_back({g.t, g.close, g.width, g.object});
  msg::TrajectoryCommand c = wire::EncodeCommand(command);  // Write stamps its header
  Outcome out{Status::kFailed, "", 0};
  if (!command_writer_->Write(c)) {
    out.reason = "could not publish the command";
  } else {
    std::unique_lock<std::mutex> lock(mutex_);
    // The world may run far slower than real time (many arms and objects on few cores):
    // the motion is overdue when the world's simulated clock has gone 30 s past its end,
    // not after some wall time. The wall limit only bounds a world whose clock stands still.
    const WorldView& view = coord_->view();
    const double sim_start = view.sim_time();
    const double sim_limit = m.duration() + 30.0;
    const auto wall_limit = std::chrono::duration<double>(600 + 20 * m.duration());
    const auto wall_end = Clock::now() + std::chrono::duration_cast<Clock::duration>(wall_limit);
    bool got = false;
    while (!got && view.sim_time() - sim_start <= sim_limit && Clock::now() < wall_end) {
      Pulse();
      if (HangRequested(true)) {  // fault injection: the worker stops mid-motion
        lock.unlock();
        WaitWhileHung(stop, "worker", true);
        lock.lock();
      }
      got = cv_.wait_for(lock, std::chrono::seconds(1), [&] {
        // Not Revoked(): the arm is moving; its claim holds until the world says it stopped.
        return results_.count(request) || stop.stop_requested() || coord_->run_finished() ||
               !coord_->world_alive();
      });
    }
    if (got && !results_.count(request) && !coord_->world_alive()) {
      // The world died during the motion: where the arm is, its restarted successor says;
      // plan again from there.
      out.status = Status::kConflict;
      out.reason = "the world went away during the motion";
    } else if (!got) {
      out.reason = fmt::format(
          "no result from the world within {:.0f} simulated s of the command ({:.0f} s wall)",
          view.sim_time() - sim_start,
          wall_limit.count() - std::chrono::duration<double>(wall_end - Clock::now()).count());
    } else if (results_.count(request)) {
      const ExecResult r = std::move(results_.at(request));
      results_.erase(request);
      out.sim_seconds = r.execution_time;
      out.reason = r.reason;
      out.status = r.status == mrtmp::ExecStatus::kDone ? Status::kDone : Status::kFailed;
      // The world's arm and object states may trail its result: wait for them, so that
      // the next plan starts where the arm is.
      const Eigen::VectorXd& end = m.path.back();
      const auto arrived = [&] {
        if (out.status != Status::kDone) return true;
        const auto& arm = view.own_arm();
        if (!arm || arm->held_object != m.held_after) return false;
        for (std::size_t i = 0; i < arm->joint_names.size(); ++i) {
          const int j = model_->description().JointIndex(arm->joint_names[i]);
          if (j < 0 || model_->description().joints[j].type == ActuatedJoint::Type::kPrismatic)
            continue;
          if (std::abs(arm->positions[i] - end[j]) > 1e-3) return false;
        }
        return true;
      };
      WaitPulsing(lock, 3, arrived);
    } else {
      out.status = Status::kStopped;
    }
    coord_->SetActivity(AgentActivity::kPlanning);
  }
  withdraw();
  return out;
}

void AgentNode::PublishProgress(const Task& task, TaskProgressReport::State state, int depth,
                                const std::vector<std::string>& removed,
                                const std::string& reason) {
  if (task.kind != Task::Kind::kPick) return;  // progress is the picker's to tell
  TaskProgressReport p{task.target, robot_id_, 0, state, removed,
                       static_cast<std::uint32_t>(depth), reason};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    p.allocation_epoch = coord_->allocation_epoch();
  }
  msg::TaskProgress m = wire::EncodeProgress(p);  // Write stamps its header
  if (!progress_writer_->Write(m))
    spdlog::error("could not publish the progress of {}", task.target);
}

void AgentNode::Work(StopSignal& stop) {
  std::unique_ptr<MotionLayer> motion;
  while (!stop.stop_requested()) {
    WaitWhileHung(stop, "worker", true);
    Pulse();
    std::optional<AllocatedTask> allocated;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(200));
      if (coord_->Over()) break;
      if (!motion && coord_->description() && coord_->ready()) {
        const SceneRobot* self = coord_->view().statics().FindRobot(robot_id_);
        if (!self) continue;
        model_ = std::make_shared<const RobotModel>(*coord_->description());
        // Acceleration limits from the file beside the URDF where this host has it.
        ArmDynamics acc{2 * model_->velocity(), {}};
        try {
          acc = ArmDynamicLimits(*model_, ResolveDataUri(self->description, {}).string());
        } catch (const ConfigError& e) {
          spdlog::warn("acceleration limits: {}; using twice the velocity limits, jerk unbounded",
                       e.what());
        }
        MotionLayerOptions mo;
        mo.plan_budget = options_.plan_budget;
        mo.grasps = options_.grasps;
        mo.checker = options_.checker;
        mo.corner_deviation = options_.corner_deviation;
        mo.ik.closed_form = mo.planner.ik.closed_form = options_.ik == "closed";
        mo.planner.heartbeat = [this] { Pulse(); };
        motion = std::make_unique<MotionLayer>(model_, *self, acc, mo);
      }
      if (!motion) continue;
      allocated = coord_->StartNext();
      if (!allocated) continue;
    }
    const Task* next = &allocated->task;
    const std::string task_key = TaskBook::Key(*allocated);  // for the logs
    spdlog::info("task: {} {}", next->kind == Task::Kind::kPick ? "pick" : "clear for",
                 next->target);
    PublishProgress(*next, Progress::kActive, 0, {}, "");
    trace_.Write("task", {{"task", next->kind == Task::Kind::kPick ? "pick" : "clear for"},
                          {"target", next->target},
                          {"objects", next->objects}});
    Port port(*this, *motion, stop);
    TaskRunner runner(domain_, *motion, port);
    const auto t0 = Clock::now();
    const TaskOutcome out = runner.Run(
        *next, [&](int depth, const std::vector<std::string>& removed, const std::string& what) {
          trace_.Write(
              "action",
              {{"target", next->target}, {"what", what}, {"depth", depth}, {"removed", removed}});
          PublishProgress(*next, removed.empty() ? Progress::kActive : Progress::kRearranging, depth,
                          removed, "");
        });
    trace_.Write("task_end", {{"target", next->target},
                              {"success", out.success},
                              {"stopped", out.stopped},
                              {"reason", out.reason},
                              {"depth", out.stats.depth},
                              {"removed", out.removed}});
    const auto report_task = [&](bool stopped) {  // caller holds mutex_
      stats_.Add(out.stats);
      last_done_sim_time_ = coord_->view().sim_time();
      const TmpStats& st = out.stats;
      task_reports_.push_back({{"kind", next->kind == Task::Kind::kPick ? "pick" : "clear"},
                               {"target", next->target},
                               {"objects", next->objects},
                               {"success", out.success},
                               {"stopped", stopped},
                               {"reason", out.reason},
                               {"removed", out.removed},
                               {"depth", st.depth},
                               {"wall_s", std::chrono::duration<double>(Clock::now() - t0).count()},
                               {"ended_sim_s", last_done_sim_time_},
                               {"network", out.trace}});
    };
    if (out.stopped) {
      bool holds = false;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stop.stop_requested() || coord_->Over()) {
          // Cut short by the run's end: what it did is still reported (a helper's clearing
          // ends so when the picker is done first).
          report_task(true);
          break;
        }
        // A newer allocation gave the task to another robot (this agent was cut off, or
        // stopped, meanwhile): it is theirs now; this one goes on with its own.
        spdlog::warn("{}: allocated elsewhere now; dropped", task_key);
        coord_->EndCurrent();
        const auto& arm = coord_->view().own_arm();
        holds = arm && !arm->held_object.empty();
      }
      // What the hand holds (the target, grasped before the news came) is out of every
      // other robot's reach: put away now, a target into a safe region, where the robot
      // it is allocated to finds it picked.
      if (holds) {
        const TaskOutcome put = runner.PutAway(next->kind);
        if (!put.success) {
          spdlog::warn("after {}: {}", task_key, put.reason);
        } else if (next->kind == Task::Kind::kPick && put.removed == std::vector{next->target}) {
          // Its own target delivered after all: a pick is a pick (the allocator takes it
          // while the target waits for a new round; once it is another robot's, that robot
          // finds it in the safe region).
          PublishProgress(*next, Progress::kPicked, out.stats.depth, out.removed, "");
        }
      }
      continue;
    }
    {
      // Before the allocator hears of it: an allocation that answers the failure by
      // giving the task back must find it failed.
      std::lock_guard<std::mutex> lock(mutex_);
      coord_->Finish(*allocated, out.success);
    }
    PublishProgress(*next, out.success ? Progress::kPicked : Progress::kFailed, out.stats.depth,
                    out.removed, out.reason);
    if (out.success) {
      spdlog::info("{} {}: done, {} re-arranged, depth {}", task_key, next->target,
                   out.removed.size(), out.stats.depth);
    } else {
      spdlog::warn("{}: failed: {}", task_key, out.reason);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->EndCurrent();
    report_task(false);
  }
}

}  // namespace mrtmp::agents
