// The agent's worker thread: the TMP loop over its tasks, and the execution of each
// motion under the motion-claim rule (AgentNode's half that plans and moves the arm).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "agent_node.h"
#include "fault_injection.h"
#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/agents/motion_execution.h"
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

// Motion claims keep the arms apart (no arm-arm contact, ever): MotionExecution carries
// the motion through claim, grants, command and release; this maps its steps to the
// topics and waits for what it waits for.
WorldPort::ExecOutcome AgentNode::ExecuteMotion(const ArmMotion& m, MotionLayer& motion,
                                                StopSignal& stop) {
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
  MotionExecution exec(m, AtMost(motion.SweptVolume(m, 0.02), 1024), model_->description(),
                       robot_id_, identity_.incarnation, o, Now());
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    Pulse();
    if (exec.phase() == MotionExecution::Phase::kExecuting && HangRequested(true)) {
      lock.unlock();  // fault injection: the worker stops mid-motion
      WaitWhileHung(stop, "worker", true);
      lock.lock();
    }
    MotionExecution::Step step = exec.Advance(
        {coord_->view(), coord_->claims(), coord_->world_alive(),
         stop.stop_requested() || coord_->run_finished(), coord_->world_version(), results_,
         [&] { return motion.StillValid(coord_->Snapshot(*model_), m); }},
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
    if (step.command) sent = command_writer_->Write(wire::EncodeCommand(*step.command));
    if (step.outcome) return std::move(*step.outcome);
    lock.lock();
    if (!sent) exec.CommandNotSent();
  }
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
