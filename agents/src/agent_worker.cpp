#include "mrtmp/agents/agent_worker.h"

#include <algorithm>
#include <chrono>

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/agents/agent_options.h"
#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/motion/fcl_checker.h"

namespace mrtmp::agents {

namespace {
using Progress = TaskProgressReport::State;
}  // namespace

// The TMP loop's world: the coordinator's view for sensing, the Link for execution.
class AgentWorker::Port : public WorldPort {
 public:
  Port(AgentWorker& worker, MotionLayer& motion) : w_(worker), motion_(motion) {}
  WorldSnapshot Sense() override {
    w_.link_.Pulse();
    std::lock_guard<std::mutex> lock(w_.mutex_);
    return w_.coord_.Snapshot(motion_.model());
  }
  ExecOutcome Execute(const ArmMotion& motion) override {
    const double t_start = TraceNow();
    ExecOutcome out = w_.Execute(motion, motion_);
    if (w_.trace_.enabled()) {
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
      w_.trace_.Write("plan", {{"started", t_start},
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
    w_.link_.Pulse();
    return w_.link_.Wait(seconds) && !Stopped();
  }
  bool Stopped() const override {
    w_.link_.Pulse();
    if (w_.link_.StopRequested()) return true;
    std::lock_guard<std::mutex> lock(w_.mutex_);
    return w_.coord_.Over() || w_.coord_.Revoked();
  }

 private:
  AgentWorker& w_;
  MotionLayer& motion_;
};

AgentWorker::AgentWorker(const task::Domain& domain, Options options, std::mutex& mutex,
                         std::condition_variable& cv, AgentCoordinator& coord, TraceWriter& trace,
                         Link& link)
    : domain_(domain),
      options_(std::move(options)),
      mutex_(mutex),
      cv_(cv),
      coord_(coord),
      trace_(trace),
      link_(link) {
  options_.motion.planner.heartbeat = [this] { link_.Pulse(); };
}

// Caller holds mutex_.
std::unique_ptr<MotionLayer> AgentWorker::MakeMotionLayer() {
  if (!coord_.description() || !coord_.ready()) return nullptr;
  const SceneRobot* self = coord_.view().statics().FindRobot(coord_.view().robot_id());
  if (!self) return nullptr;
  auto model = std::make_shared<const RobotModel>(*coord_.description());
  // The robot YAML came with the description (the coordinator refuses one without).
  const ArmDynamics acc = ArmDynamicLimits(*model);
  const RobotConfig& config = model->description().Config();
  std::vector<std::string> never;
  for (const auto& [a, b] : motion::AllowedCollisions::Default(*model).Names(*model))
    never.push_back(a + "-" + b);
  robot_report_ = {{"name", model->description().name},
                   {"source", model->description().source},
                   {"tool_frame", config.tool_frame},
                   {"hand_link", config.hand_link},
                   {"gripper_joints", config.gripper_joints},
                   {"open_width", config.open_width},
                   {"closed_width", config.closed_width},
                   {"grasp_families", config.grasp_families},
                   {"never_checked", never}};
  if (const auto& srdf = model->description().srdf) {
    nlohmann::json disabled = nlohmann::json::array();
    for (const auto& p : srdf->disabled)
      disabled.push_back({{"links", {p.link1, p.link2}}, {"reason", p.reason}});
    robot_report_["srdf_disabled"] = std::move(disabled);
  }
  spdlog::info(
      "robot {} ({}): tool frame {}, hand {}, gripper {} opening {} to {} m, grasps {}; {} link "
      "pairs never checked ({} from its SRDF): {}",
      model->description().name, model->description().source, config.tool_frame, config.hand_link,
      fmt::join(config.gripper_joints, ","), config.closed_width, config.open_width,
      fmt::join(config.grasp_families, ","), never.size(),
      model->description().srdf ? model->description().srdf->disabled.size() : 0,
      fmt::join(never, " "));
  auto layer = std::make_unique<MotionLayer>(std::move(model), *self, acc, options_.motion);
  std::map<std::string, std::shared_ptr<const RobotModel>> arms;
  std::map<std::string, std::shared_ptr<const RobotModel>> by_source;
  for (const auto& [id, d] : coord_.arm_descriptions()) {
    auto& m = by_source[d.source];
    if (!m) m = std::make_shared<const RobotModel>(d);
    arms[id] = m;
  }
  layer->SetArmModels(std::move(arms));
  return layer;
}

AgentWorker::~AgentWorker() {
  if (thread_.joinable()) thread_.join();
}

void AgentWorker::Start() {
  thread_ = std::thread([this] {
    Run();
    done_ = true;
  });
}

bool AgentWorker::JoinWithin(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done_ && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (!done_) return false;
  if (thread_.joinable()) thread_.join();
  return true;
}

void AgentWorker::Run() {
  std::unique_ptr<MotionLayer> motion;
  while (!link_.StopRequested()) {
    link_.HoldWhileHung();
    link_.Pulse();
    std::optional<AllocatedTask> allocated;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(200));
      if (coord_.Over()) break;
      if (!motion) motion = MakeMotionLayer();
      if (!motion) continue;
      allocated = coord_.StartNext();
      if (!allocated) continue;
    }
    if (!RunTask(*allocated, *motion)) break;
  }
}

bool AgentWorker::RunTask(const AllocatedTask& allocated, MotionLayer& motion) {
  const Task& task = allocated.task;
  const char* kind = task.kind == Task::Kind::kPick ? "pick" : "clear for";
  const std::string task_key = TaskBook::Key(allocated);  // for the logs
  spdlog::info("task: {} {}", kind, task.target);
  link_.Progress(task, Progress::kActive, 0, {}, "");
  trace_.Write("task", {{"task", kind}, {"target", task.target}, {"objects", task.objects}});
  Port port(*this, motion);
  TaskRunner runner(domain_, motion, port);
  const auto t0 = std::chrono::steady_clock::now();
  const TaskOutcome out = runner.Run(task, [&](int depth, const std::vector<std::string>& removed,
                                               const std::string& what) {
    trace_.Write("action",
                 {{"target", task.target}, {"what", what}, {"depth", depth}, {"removed", removed}});
    link_.Progress(task, removed.empty() ? Progress::kActive : Progress::kRearranging, depth,
                   removed, "");
  });
  trace_.Write("task_end", {{"target", task.target},
                            {"success", out.success},
                            {"stopped", out.stopped},
                            {"reason", out.reason},
                            {"depth", out.stats.depth},
                            {"removed", out.removed}});
  const auto book = [&](bool stopped) {  // caller holds mutex_
    stats_.Add(out.stats);
    last_done_sim_time_ = coord_.view().sim_time();
    task_reports_.push_back(
        {{"kind", task.kind == Task::Kind::kPick ? "pick" : "clear"},
         {"target", task.target},
         {"objects", task.objects},
         {"success", out.success},
         {"stopped", stopped},
         {"reason", out.reason},
         {"removed", out.removed},
         {"depth", out.stats.depth},
         {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
         {"ended_sim_s", last_done_sim_time_},
         {"network", out.trace}});
  };
  if (out.stopped) {
    bool holds = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (link_.StopRequested() || coord_.Over()) {
        // Cut short by the run's end: what it did is still reported (a helper's clearing
        // ends so when the picker is done first).
        book(true);
        return false;
      }
      // A newer allocation gave the task to another robot (this agent was cut off, or
      // stopped, meanwhile): it is theirs now; this one goes on with its own.
      spdlog::warn("{}: allocated elsewhere now; dropped", task_key);
      coord_.EndCurrent();
      const auto& arm = coord_.view().own_arm();
      holds = arm && !arm->held_object.empty();
    }
    // What the hand holds (the target, grasped before the news came) is out of every
    // other robot's reach: put away now, a target into a safe region, where the robot it
    // is allocated to finds it picked.
    if (holds) {
      const TaskOutcome put = runner.PutAway(task.kind);
      if (!put.success) {
        spdlog::warn("after {}: {}", task_key, put.reason);
      } else if (task.kind == Task::Kind::kPick && put.removed == std::vector{task.target}) {
        // Its own target delivered after all: a pick is a pick (the allocator takes it
        // while the target waits for a new round; once it is another robot's, that robot
        // finds it in the safe region).
        link_.Progress(task, Progress::kPicked, out.stats.depth, out.removed, "");
      }
    }
    return true;
  }
  {
    // Before the allocator hears of it: an allocation that answers the failure by giving
    // the task back must find it failed.
    std::lock_guard<std::mutex> lock(mutex_);
    coord_.Finish(allocated, out.success);
  }
  link_.Progress(task, out.success ? Progress::kPicked : Progress::kFailed, out.stats.depth,
                 out.removed, out.reason);
  if (out.success) {
    spdlog::info("{} {}: done, {} re-arranged, depth {}", task_key, task.target, out.removed.size(),
                 out.stats.depth);
  } else {
    spdlog::warn("{}: failed: {}", task_key, out.reason);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  coord_.EndCurrent();
  book(false);
  return true;
}

// Motion claims keep the arms apart (no arm-arm contact, ever): MotionExecution carries
// the motion through claim, grants, command and release; this carries out its steps and
// waits for what it waits for.
WorldPort::ExecOutcome AgentWorker::Execute(const ArmMotion& m, MotionLayer& motion) {
  link_.Pulse();
  if (link_.HoldWhileHung()) {
    // The others may have taken the task over meanwhile.
    std::lock_guard<std::mutex> lock(mutex_);
    if (coord_.Revoked())
      return {WorldPort::ExecStatus::kFailed, "the task was taken away while this agent hung", 0};
  }
  MotionExecution exec(m, motion.SweptVolume(m, 0.02), motion.model().description(),
                       coord_.view().robot_id(), coord_.incarnation(), options_.execution,
                       link_.Clock());
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    link_.Pulse();
    lock.unlock();
    // Fault injection: the worker stops mid-motion.
    if (exec.phase() == MotionExecution::Phase::kExecuting) link_.HoldWhileHung();
    // Outside the lock: Fast DDS's matching takes its own, and its callbacks take ours.
    const bool heard = link_.CommandsHeard();
    const bool stop = link_.StopRequested();
    lock.lock();
    MotionExecution::Step step =
        exec.Advance({coord_.view(), coord_.claims(), coord_.world_alive(), heard,
                      stop || coord_.run_finished(), coord_.world_version(), coord_.results(),
                      [&] { return motion.StillValid(coord_.Snapshot(motion.model()), m); },
                      coord_.world_outages()},
                     link_.Clock());
    if (step.Idle()) {
      // Every event notifies cv_; the deadlines are in seconds, the pulse every second.
      const double wait = std::clamp(exec.deadline() - link_.Clock(), 0.01, 1.0);
      cv_.wait_for(lock, std::chrono::duration<double>(wait));
      continue;
    }
    if (step.activity) coord_.SetActivity(*step.activity);
    lock.unlock();
    if (!step.note.empty()) spdlog::info("{}", step.note);
    if (step.publish_claim) link_.PublishClaim();
    if (step.publish_grants) link_.PublishGrants();
    const bool sent = !step.command || link_.SendCommand(*step.command);
    if (step.outcome) return std::move(*step.outcome);
    lock.lock();
    if (!sent) exec.CommandNotSent();
  }
}

nlohmann::json AgentWorker::Report() const {
  nlohmann::json r = TmpStatsToJson(stats_);
  r["tasks"] = task_reports_;
  r["last_done_sim_s"] = last_done_sim_time_;
  if (!robot_report_.is_null()) r["robot_model"] = robot_report_;
  return r;
}

std::optional<double> WorkerWatchdog::Check(double now) {
  // The first check starts the count, like a loop that stood still.
  const bool restart = !last_check_ || now - *last_check_ > loop_gap_;
  last_check_ = now;
  if (restart) {
    Pulse(now);
    return std::nullopt;
  }
  const double silence = now - pulse_.load(std::memory_order_relaxed);
  longest_silence_ = std::max(longest_silence_, silence);
  if (timeout_ <= 0 || silence <= timeout_) return std::nullopt;
  return silence;
}

AgentWorker::Options AgentOptions::Worker() const {
  AgentWorker::Options o;
  o.motion.plan_budget = plan_budget;
  o.motion.grasps = grasps;
  o.motion.checker = checker;
  o.motion.corner_deviation = corner_deviation;
  o.motion.ik.closed_form = o.motion.planner.ik.closed_form = ik == "closed";
  o.execution.world_wait = wait;
  o.execution.grant_timeout = grant_timeout;
  return o;
}

ObstacleSelectionOptions AgentOptions::Selection() const {
  ObstacleSelectionOptions o;
  o.ik.closed_form = ik == "closed";
  return o;
}

}  // namespace mrtmp::agents
