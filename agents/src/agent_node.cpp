#include "agent_node.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/agents/feasibility_oracle.h"
#include "mrtmp/wire/assignment.h"
#include "mrtmp/wire/convert.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"
#include "mrtmp/wire/scene_info.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/msg/topics.h"

namespace mrtmp::agents {

namespace {

using Clock = std::chrono::steady_clock;

// Fault injection: SIGUSR1 makes the agent hang, SIGUSR2 lets it go on, WorkerHangSignal()
// hangs only the worker thread (see WaitWhileHung).
enum HangRequest : int { kHangNone, kHangProcess, kHangWorker };
std::atomic<int> hang_requested{kHangNone};
static_assert(std::atomic<int>::is_always_lock_free, "set from a signal handler");
int worker_hang_signal = 0;  // set before the handler is installed

extern "C" void OnHangSignal(int signal_number) {
  hang_requested = signal_number == SIGUSR1   ? kHangProcess
                   : signal_number == SIGUSR2 ? kHangNone
                                              : kHangWorker;
}

void InstallHangSignals() {
  worker_hang_signal = WorkerHangSignal();
  struct sigaction action {};
  action.sa_handler = OnHangSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int s : {SIGUSR1, SIGUSR2, worker_hang_signal}) ::sigaction(s, &action, nullptr);
}

bool HangRequested(bool worker) {
  const int h = hang_requested;
  return h == kHangProcess || (worker && h == kHangWorker);
}

// While a hang is requested, the calling thread makes no progress; DDS's own threads go on,
// so the process stays alive to its peers: what a deadlocked planner looks like from outside.
// `worker`: the caller is the worker thread. Returns true when it waited.
bool WaitWhileHung(const StopSignal& stop, const char* what, bool worker) {
  if (!HangRequested(worker)) return false;
  spdlog::warn("hanging on request: the {} stops until SIGUSR2", what);
  while (HangRequested(worker) && !stop.WaitFor(std::chrono::milliseconds(20))) {
  }
  spdlog::warn("the {} goes on (SIGUSR2)", what);
  return true;
}

std::string ObjectValidation(const msg::ObjectState& o) {
  if (o.object_id().size() == 0) return "empty object id";
  std::string why = wire::CheckShape(o.shape());
  return why.empty() ? wire::CheckPose(o.pose()) : why;
}

msg::AgentActivity ToMsg(AgentActivity a) {
  switch (a) {
    case AgentActivity::kStarting:
      return msg::AGENT_STARTING;
    case AgentActivity::kWaiting:
      return msg::AGENT_WAITING;
    case AgentActivity::kReady:
      return msg::AGENT_READY;
    case AgentActivity::kBidding:
      return msg::AGENT_BIDDING;
    case AgentActivity::kPlanning:
      return msg::AGENT_PLANNING;
    case AgentActivity::kExecuting:
      return msg::AGENT_EXECUTING;
    case AgentActivity::kFailed:
      return msg::AGENT_FAILED;
    case AgentActivity::kStopping:
      return msg::AGENT_STOPPING;
  }
  return msg::AGENT_FAILED;
}

// The coordinator's clock: seconds on the steady clock.
double Now() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

}  // namespace

AgentNode::AgentNode(const CommonOptions& common, const AgentOptions& options)
    : common_(common),
      options_(options),
      robot_id_(common.instance),
      started_at_(NowIso8601()),
      trace_(common.trace_path, common.instance) {
  // A bad domain file is bad configuration: refused before anything starts.
  domain_ = task::Domain::Load(ResolveDataUri(options.task_domain, std::filesystem::current_path()),
                               KnownActions());
  identity_ = {msg::SCHEMA_VERSION, msg::ROLE_AGENT, robot_id_, RandomIncarnation()};
  AgentCoordinator::Options co;
  co.wait = options.wait;
  co.silent_after = 5.0;  // an agent's status comes every second
  co.where = fmt::format(" on domain {}", common.domain_id);
  coord_.emplace(robot_id_, identity_.incarnation, co);
  participant_ = std::make_unique<dds::Participant>(dds::ParticipantOptionsFor(
      common, "mrtmp-agent " + robot_id_, dds::SecurityIdentity("agent", robot_id_)));
  status_writer_ = std::make_unique<dds::Writer<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, identity_);
  const dds::ReaderChecks from_world{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}};
  const dds::ReaderChecks from_allocator{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}};
  scene_reader_ = std::make_unique<dds::Reader<msg::SceneInfoPubSubType>>(
      *participant_, topic::WORLD_SCENE, from_world,
      [this](const msg::SceneInfo& s, const auto&) { OnScene(s); }, nullptr, wire::CheckSceneInfo);
  world_status_reader_ = std::make_unique<dds::Reader<msg::WorldStatusPubSubType>>(
      *participant_, topic::WORLD_STATUS, from_world,
      [this](const msg::WorldStatus& w, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnWorldStatus(w.world_version(), w.sim_time());
        cv_.notify_all();
      },
      [this](const msg::WorldStatus&, bool) {
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnWorldLost();
        cv_.notify_all();
      });
  run_reader_ = std::make_unique<dds::Reader<msg::RunStatusPubSubType>>(
      *participant_, topic::RUN_STATUS, from_allocator,
      [this](const msg::RunStatus& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnRunStatus(s.state() == msg::RUN_FINISHED, s.success(), s.summary().to_string());
      },
      [this](const msg::RunStatus&, bool) {
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnAllocatorLost(Now());
      });
  announce_reader_ = std::make_unique<dds::Reader<msg::TargetAnnouncementPubSubType>>(
      *participant_, topic::ALLOC_ANNOUNCE, from_allocator,
      [this](const msg::TargetAnnouncement& a, const auto&) {
        std::vector<std::string> targets, robots;
        for (const auto& t : a.target_ids()) targets.push_back(t.to_string());
        for (const auto& r : a.robot_ids()) robots.push_back(r.to_string());
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnAnnouncement(a.header().incarnation(), a.round_id(), targets, robots);
      });
  assignment_reader_ = std::make_unique<dds::Reader<msg::AssignmentSetPubSubType>>(
      *participant_, topic::ALLOC_ASSIGNMENT, from_allocator,
      [this](const msg::AssignmentSet& a, const auto&) {
        AssignmentSet set = wire::DecodeAssignment(a);
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnAssignment(a.header().incarnation(), set);
        cv_.notify_all();
      });
  bid_writer_ =
      std::make_unique<dds::Writer<msg::BidPubSubType>>(*participant_, topic::ALLOC_BID, identity_);
  ack_writer_ = std::make_unique<dds::Writer<msg::AssignmentAckPubSubType>>(
      *participant_, topic::ALLOC_ACK, identity_);
  command_writer_ = std::make_unique<dds::Writer<msg::TrajectoryCommandPubSubType>>(
      *participant_, topic::EXEC_COMMAND, identity_);
  result_reader_ = std::make_unique<dds::Reader<msg::ExecutionResultPubSubType>>(
      *participant_, topic::EXEC_RESULT, from_world,
      [this](const msg::ExecutionResult& r, const auto&) {
        if (r.robot_id() != robot_id_ || r.agent_epoch() != identity_.incarnation) return;
        std::lock_guard<std::mutex> lock(mutex_);
        results_[r.request_id()] = r;
        cv_.notify_all();
      });
  reservation_writer_ = std::make_unique<dds::Writer<msg::MotionReservationPubSubType>>(
      *participant_, topic::MOTION_RESERVATION, identity_);
  grant_writer_ = std::make_unique<dds::Writer<msg::MotionGrantsPubSubType>>(
      *participant_, topic::MOTION_GRANT, identity_);
  progress_writer_ = std::make_unique<dds::Writer<msg::TaskProgressPubSubType>>(
      *participant_, topic::TASK_PROGRESS, identity_);
}

void AgentNode::OpenCellReaders(const CellReads& reads) {
  const dds::ReaderChecks from_world{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}};
  object_reader_ = std::make_unique<dds::Reader<msg::ObjectStatePubSubType>>(
      *participant_, topic::WORLD_OBJECT, from_world,
      [this](const msg::ObjectState& o, const auto&) {
        ObjectView v;
        v.object.id = o.object_id().to_string();
        v.object.shape = wire::ShapeFromMsg(o.shape());
        v.object.X_WO = wire::PoseFromMsg(o.pose());
        v.object.mass = o.mass();
        v.status = wire::DecodeStatus(o.status());
        v.held_by = o.held_by().to_string();
        v.version = o.world_version();
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnObject(std::move(v));
        cv_.notify_all();
      },
      nullptr, ObjectValidation, reads.states);
  robot_reader_ = std::make_unique<dds::Reader<msg::RobotStatePubSubType>>(
      *participant_, topic::ROBOT_STATE, from_world,
      [this](const msg::RobotState& r, const auto&) {
        ArmView arm;
        for (const auto& n : r.joint_names()) arm.joint_names.push_back(n.to_string());
        arm.positions = r.positions();
        arm.gripper_width = r.gripper_width();
        arm.held_object = r.held_object().to_string();
        arm.version = r.world_version();
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnArm(r.robot_id().to_string(), std::move(arm), r.sim_time());
        cv_.notify_all();
      },
      nullptr, nullptr, reads.states);
  const dds::ReaderChecks from_agents{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}};
  // Another agent's claims or grants writer is gone (after the lease): its arm stands still
  // where it stopped, an obstacle planned around like any resting arm.
  const auto gone = [this](const std::string& robot, std::uint64_t epoch) {
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->claims().OnGone(robot, epoch);
    cv_.notify_all();
  };
  reservation_reader_ = std::make_unique<dds::Reader<msg::MotionReservationPubSubType>>(
      *participant_, topic::MOTION_RESERVATION, from_agents,
      [this](const msg::MotionReservation& r, const auto&) {
        if (r.robot_id() == robot_id_) return;  // its own (the validator checked the sender)
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->claims().OnClaim(wire::DecodeClaim(r));
        cv_.notify_all();
      },
      [gone](const msg::MotionReservation& last, bool) {
        gone(last.robot_id().to_string(), last.agent_epoch());
      },
      [](const msg::MotionReservation& r) -> std::string {
        // Only r's agent may speak for r: otherwise its writer's end would end r's claim.
        if (std::string own = wire::CheckOwnRobot(r); !own.empty()) return own;
        return wire::CheckClaim(r);
      },
      reads.claims);
  grant_reader_ = std::make_unique<dds::Reader<msg::MotionGrantsPubSubType>>(
      *participant_, topic::MOTION_GRANT, from_agents,
      [this](const msg::MotionGrants& g, const auto&) {
        if (g.robot_id() == robot_id_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->claims().OnGrants(wire::DecodeGrants(g));
        cv_.notify_all();
      },
      [gone](const msg::MotionGrants& last, bool) {
        gone(last.robot_id().to_string(), last.agent_epoch());
      },
      [](const msg::MotionGrants& g) { return wire::CheckOwnRobot(g); }, reads.claims);
  peer_status_reader_ = std::make_unique<dds::Reader<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, from_agents,
      [this](const msg::AgentStatus& a, const auto&) {
        if (a.robot_id() == robot_id_) return;
        std::lock_guard<std::mutex> lock(mutex_);
        coord_->OnPeerStatus(a.robot_id().to_string(), Now());
      },
      nullptr, [](const msg::AgentStatus& a) { return wire::CheckOwnRobot(a); }, reads.claims);
  if (!reads.claims.empty()) {
    spdlog::info("work cell {}: reading the motion claims of {} only", reads.cell,
                 fmt::join(reads.claims, ","));
  }
  if (!reads.states.empty()) {
    spdlog::info("work cell {}: reading the arm and object states of this cell only", reads.cell);
  } else if (!reads.cell.empty()) {
    // The world writes every cell's states in one partition then (see WorldNode).
    spdlog::info("work cell {}: DDS-Security: reading every cell's arm and object states",
                 reads.cell);
  }
}

void AgentNode::Bid(std::uint64_t round, const std::vector<std::string>& targets,
                    const StopSignal& stop) {
  Scene scene;
  std::optional<RobotDescription> description;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const WorldView& view = coord_->view();
    scene = view.AssembledScene();
    // Only what stands on the table can be in the way: not what an arm holds, what sits in
    // a safe region or what has fallen.
    std::erase_if(scene.objects, [&](const SceneObject& o) {
      const ObjectView* v = view.FindObject(o.id);
      return v && v->status != ObjectStatus::kOnTable;
    });
    coord_->BiddingStarted();
    description = coord_->description();
  }
  const SceneRobot* robot = scene.FindRobot(robot_id_);
  if (!selector_ && robot && description) {
    selector_ = std::make_unique<ObstacleSelector>(std::make_shared<const RobotModel>(*description),
                                                   *robot, scene);
  }
  auto last_status = Clock::now();
  for (const auto& t : targets) {
    // A stop, or a newer round, ends this one's bidding.
    if (stop.stop_requested()) break;
    std::optional<msg::AgentStatus> status;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (coord_->Superseded(round)) break;
      // Bidding is this loop's progress: the status (the allocator's sign of life, see
      // --hang-timeout) goes on every second while it lasts.
      if (Clock::now() - last_status > std::chrono::seconds(1)) {
        status = StatusMessage();
        last_status = Clock::now();
      }
    }
    if (status) status_writer_->Write(*status);
    Selection s;
    if (selector_) {
      s = selector_->Select(scene, t);
    } else {
      s.target = t;
      s.reason = "no robot model to select obstacles with";
    }
    msg::Bid m;
    m.round_id(round);
    m.robot_id(robot_id_);
    m.agent_epoch(identity_.incarnation);
    m.target_id(t);
    m.feasible(s.feasible);
    m.alpha(s.alpha);
    m.beta(s.beta);
    for (const auto& o : s.obstacles) m.obstacle_ids().push_back(o);
    for (const auto& p : s.triangle) {
      msg::Point2 q;
      q.x(p.x());
      q.y(p.y());
      m.triangle().push_back(q);
    }
    m.inflation(s.inflation);
    m.reason(s.reason.substr(0, 256));
    if (!bid_writer_->Write(m)) spdlog::error("could not publish the bid for {}", t);
    spdlog::info("round {}: bid for {}: {}", round, t,
                 s.feasible ? fmt::format("alpha {:.2f} beta {:.2f}, obstacles [{}]", s.alpha,
                                          s.beta, fmt::join(s.obstacles, ","))
                            : "infeasible: " + s.reason);
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->RecordBid({{"round", round},
                     {"target", t},
                     {"feasible", s.feasible},
                     {"alpha", s.alpha},
                     {"beta", s.beta},
                     {"feasible_angles", s.feasible_angles},
                     {"triangle",
                      {{s.triangle[0].x(), s.triangle[0].y()},
                       {s.triangle[1].x(), s.triangle[1].y()},
                       {s.triangle[2].x(), s.triangle[2].y()}}},
                     {"inflation", s.inflation},
                     {"obstacles", s.obstacles},
                     {"reason", s.reason}});
  }
  std::lock_guard<std::mutex> lock(mutex_);
  coord_->BiddingEnded();
}

AgentNode::~AgentNode() {
  {
    // Run left by an exception: the worker stops too.
    std::lock_guard<std::mutex> lock(mutex_);
    if (!coord_->Over()) coord_->Fail("the agent is stopping", kExitFailure);
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void AgentNode::OnScene(const msg::SceneInfo& info) {
  Scene statics = wire::DecodeScene(info);  // CheckSceneInfo has vetted what this reads
  std::vector<std::string> ids;
  for (const auto& id : info.object_ids()) ids.push_back(id.to_string());
  // What this agent reads. Work cells: only the arms of this robot's cell can meet its
  // arm, so only their claims, and only this cell's arms and objects can be in its way, so
  // only their states (the world writes each cell's in a scope of its own, and says how
  // many objects that is and what the scene made of them digests to).
  std::optional<CellReads> reads;  // none when the scene has no such robot
  std::string digest = info.scene_digest().to_string();
  std::string fixed = info.fixed_digest().to_string();
  std::size_t expected = ids.size();
  if (const SceneRobot* own = statics.FindRobot(robot_id_)) {
    reads.emplace();
    const std::string& cell = statics.CellOf(*own);
    // The cells simulated with this one: their arms can reach into it.
    std::set<std::string> near = {cell};
    for (const auto& t : info.tables()) {
      if (t.id() != cell) continue;
      digest = t.scene_digest().to_string();
      fixed = t.fixed_digest().to_string();
      expected = t.object_count();
      for (const auto& c : t.simulated_with()) near.insert(c.to_string());
    }
    if (statics.tables.size() > 1) {
      reads->cell = cell;
      for (const auto& r : statics.robots) {
        if (near.count(statics.CellOf(r))) reads->claims.push_back(r.id);
      }
      if (!participant_->secure()) reads->states = {"world/" + cell};
    }
  }
  SceneNews news;
  for (const auto& r : info.robots()) {
    if (r.robot_id() != robot_id_) continue;
    const auto& d = info.descriptions()[r.description_index()];
    try {
      news.description = ParseRobotDescription(d.urdf(), d.uri().to_string());
    } catch (const ConfigError& e) {
      news.description_error = e.what();
    }
  }
  news.statics = std::move(statics);
  news.object_ids = std::move(ids);
  news.objects_expected = expected;
  news.digest = std::move(digest);
  news.fixed_digest = std::move(fixed);
  news.first_version = info.first_version();
  if (reads) {
    news.cell = reads->cell;
    news.peers = reads->claims;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  coord_->OnScene(std::move(news), Now());
  if (reads) cell_reads_ = std::move(reads);
}

msg::AgentStatus AgentNode::StatusMessage() const {
  const AgentStatusFields f = coord_->Status();
  msg::AgentStatus m;
  m.robot_id(robot_id_);
  m.agent_epoch(identity_.incarnation);
  m.activity(ToMsg(f.activity));
  m.scene_complete(f.scene_complete);
  m.scene_digest(f.scene_digest);
  m.world_version(f.world_version);
  m.objects_known(static_cast<uint32_t>(f.objects_known));
  m.last_round(f.last_round);
  m.current_target(f.current_target);
  m.pid(static_cast<uint32_t>(::getpid()));
  m.host(HostName());
  return m;
}

nlohmann::json AgentNode::Report() const {
  nlohmann::json r = ReportHeader(common_, started_at_);
  if (participant_) r["dds"] = DiscoveryReport(*participant_);
  std::lock_guard<std::mutex> lock(mutex_);
  r.update(coord_->Report());
  r["robot"] = robot_id_;
  r["epoch"] = identity_.incarnation;
  r["worker"] = {{"timeout_s", options_.worker_timeout},
                 {"longest_silence_s", worker_longest_silence_s_}};
  const TmpStats& st = stats_;
  r["tmp"] = {{"tasks", task_reports_},
              {"depth", st.depth},
              {"task_planning_s", st.task_planning_s()},
              {"graph_s", st.graph_s},
              {"search_s", st.search_s},
              {"motion_attempts", st.motion_attempts},
              {"motion_failures", st.motion_failures},
              {"cached_queries", st.cached_queries},
              {"motion_s", st.motion_s},
              {"executions", st.executions},
              {"execution_failures", st.execution_failures},
              {"conflicts", st.conflicts},
              {"execution_sim_s", st.execution_sim_s},
              {"execution_wall_s", st.execution_wall_s},
              {"rearranged", st.rearranged},
              {"top_grasps", st.top_grasps},
              {"lying_grasps", st.lying_grasps},
              {"last_done_sim_s", last_done_sim_time_}};
  // The cell's readers exist once the scene is known.
  const auto counts = [](const auto& reader) {
    return reader ? SampleCounts(*reader)
                  : nlohmann::json{
                        {"accepted", 0}, {"rejected", 0}, {"writers", 0}, {"writers_matched", 0}};
  };
  r["received"]["samples"] = {{scene_reader_->topic(), SampleCounts(*scene_reader_)},
                              {topic::WORLD_OBJECT, counts(object_reader_)},
                              {topic::ROBOT_STATE, counts(robot_reader_)},
                              {world_status_reader_->topic(), SampleCounts(*world_status_reader_)},
                              {run_reader_->topic(), SampleCounts(*run_reader_)},
                              {announce_reader_->topic(), SampleCounts(*announce_reader_)},
                              {assignment_reader_->topic(), SampleCounts(*assignment_reader_)},
                              {topic::MOTION_RESERVATION, counts(reservation_reader_)},
                              {topic::MOTION_GRANT, counts(grant_reader_)}};
  return r;
}

int AgentNode::Run(StopSignal& stop) {
  using namespace std::chrono_literals;
  int code = kExitOk;
  spdlog::info("robot {} looking for the world and the allocator on domain {}", robot_id_,
               common_.domain_id);
  InstallHangSignals();
  Pulse();
  // Resting, granting nothing yet: the other agents know of this one before it claims.
  PublishClaim();
  PublishGrants(true);
  worker_ = std::thread([this, &stop] {
    Work(stop);
    worker_done_ = true;
  });
  while (true) {
    if (stop.WaitFor(10ms)) {
      code = 128 + stop.signal_number();
      break;
    }
    WaitWhileHung(stop, "coordination loop", false);
    CheckWorker();
    PublishGrants();  // the others' claims heard since
    AgentCoordinator::Step step;
    std::optional<msg::AgentStatus> status;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      step = coord_->Tick(Now());
      if (step.publish_status) status = StatusMessage();
    }
    if (status) status_writer_->Write(*status);
    if (step.done) {
      code = step.exit_code;
      break;
    }
    // Bids and acknowledgements, outside the lock (obstacle selection takes a while).
    if (step.bid) Bid(step.bid->first, step.bid->second, stop);
    if (step.ack) {
      msg::AssignmentAck m;
      m.robot_id(robot_id_);
      m.agent_epoch(identity_.incarnation);
      m.allocation_epoch(*step.ack);
      ack_writer_->Write(m);
    }
    OpenCellReadersOnce();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cv_.notify_all();
  }
  // A hung worker would hold the process for ever: it gets a while, then is left behind.
  for (int i = 0; i < 1000 && !worker_done_; ++i) std::this_thread::sleep_for(10ms);
  if (!worker_done_) {
    spdlog::error("the worker thread did not stop within 10 s: exiting without it");
    WriteReport(common_.report_path, Report());
    spdlog::default_logger()->flush();
    std::_Exit(code == kExitOk ? kExitFailure : code);
  }
  if (worker_.joinable()) worker_.join();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->SetActivity(AgentActivity::kStopping);  // unless failed
  }
  status_writer_->WaitForAcknowledgments(1s);
  WriteReport(common_.report_path, Report());
  return code;
}

// The readers of what this robot's cell writes, once the scene tells which cell that is:
// made then, on subscribers of the cell's partitions, rather than read wide and narrowed
// (see Participant::SubscriberFor). Outside the lock: their callbacks take it.
void AgentNode::OpenCellReadersOnce() {
  std::optional<CellReads> reads;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    reads.swap(cell_reads_);
  }
  if (reads && !cell_readers_) {
    try {
      OpenCellReaders(*reads);
      cell_readers_ = std::move(reads);
    } catch (const std::exception& e) {
      // Refused by Fast DDS (a topic profile, DDS-Security): this agent cannot go on.
      std::lock_guard<std::mutex> lock(mutex_);
      coord_->Fail(fmt::format("cannot read work cell '{}': {}", reads->cell, e.what()),
                   dynamic_cast<const ConfigError*>(&e) ? kExitUsage : kExitFailure);
    }
  } else if (reads &&
             (reads->states != cell_readers_->states || reads->claims != cell_readers_->claims)) {
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->Fail(fmt::format("the world's new scene changes what robot {} reads (work cell '{}', "
                             "was '{}'; claims of {}, were {}): restart the agent",
                             robot_id_, reads->cell, cell_readers_->cell,
                             fmt::join(reads->claims, ","), fmt::join(cell_readers_->claims, ",")),
                 kExitFailure);
  }
}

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
      const msg::ExecutionResult r = results_.at(request);
      results_.erase(request);
      out.sim_seconds = r.execution_time();
      out.reason = r.reason().to_string();
      out.status = r.status() == msg::EXEC_DONE ? Status::kDone : Status::kFailed;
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

void AgentNode::Pulse() {
  worker_pulse_ns_.store(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count(),
      std::memory_order_relaxed);
}

// A worker that stopped pulsing is stuck (a deadlock, a planner that never returns) while
// the coordination loop still answers for the process: the allocator would wait on it for
// ever. Nothing can unstick a thread, so the process gives itself up the way a watchdog
// would: it says why, publishes its failure, writes its report and aborts (SIGABRT; the
// launcher restarts it with --restart agents), and its targets go to the others. A worker
// stuck holding mutex_ stops this loop too; the allocator's --hang-timeout catches that.
void AgentNode::CheckWorker() {
  const auto now = Clock::now().time_since_epoch();
  const auto since_last_check = now - last_check_;
  last_check_ = now;
  if (since_last_check > std::chrono::seconds(1)) {
    // This loop itself stood still (SIGSTOP, a hang, starvation): so did the worker, most
    // likely. Its silence counts from now.
    Pulse();
    return;
  }
  const std::chrono::nanoseconds last(worker_pulse_ns_.load(std::memory_order_relaxed));
  const double silence = std::chrono::duration<double>(now - last).count();
  worker_longest_silence_s_ = std::max(worker_longest_silence_s_, silence);
  if (options_.worker_timeout <= 0 || silence <= options_.worker_timeout) return;

  // Give up within 5 s whatever blocks below (a full log pipe, the lock): SIGALRM aborts.
  struct sigaction action {};
  action.sa_handler = [](int) { std::abort(); };
  ::sigaction(SIGALRM, &action, nullptr);
  ::alarm(5);
  const std::string why = fmt::format(
      "the worker thread has shown no progress for {:.1f} s (--worker-timeout {} s): "
      "aborting this process",
      silence, options_.worker_timeout);
  spdlog::critical("{}", why);
  std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
  for (int i = 0; i < 200 && !lock.try_lock(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (lock.owns_lock()) {
    const auto& current = coord_->current();
    coord_->Fail(why + (current ? " (it was on " + TaskBook::Key(*current) + ")" : ""),
                 kExitFailure);
    msg::AgentStatus status = StatusMessage();
    lock.unlock();
    status_writer_->Write(status);
    status_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
    WriteReport(common_.report_path, Report());
  } else {
    spdlog::critical("the worker holds the agent's lock: no report");
  }
  spdlog::default_logger()->flush();
  std::abort();
}

void AgentNode::PublishProgress(const Task& task, msg::TaskState state, int depth,
                                const std::vector<std::string>& removed,
                                const std::string& reason) {
  if (task.kind != Task::Kind::kPick) return;  // progress is the picker's to tell
  msg::TaskProgress p;
  p.target_id(task.target);
  p.robot_id(robot_id_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    p.allocation_epoch(coord_->allocation_epoch());
  }
  p.state(state);
  for (const auto& o : removed) p.removed_objects().push_back(o);
  p.graph_depth(static_cast<std::uint32_t>(depth));
  p.reason(reason.substr(0, 500));
  if (!progress_writer_->Write(p))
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
    PublishProgress(*next, msg::TASK_ACTIVE, 0, {}, "");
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
          PublishProgress(*next, removed.empty() ? msg::TASK_ACTIVE : msg::TASK_REARRANGING, depth,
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
          PublishProgress(*next, msg::TASK_PICKED, out.stats.depth, out.removed, "");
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
    PublishProgress(*next, out.success ? msg::TASK_PICKED : msg::TASK_FAILED, out.stats.depth,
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
