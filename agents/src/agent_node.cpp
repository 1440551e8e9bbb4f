#include "agent_node.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "fault_injection.h"
#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/convert.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"
#include "mrtmp/wire/run_status.h"
#include "mrtmp/wire/scene_info.h"
#include "mrtmp/wire/world_state.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/msg/topics.h"

namespace mrtmp::agents {

namespace {

using Clock = std::chrono::steady_clock;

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
  // The scene tells which work cell's partitions this agent reads, and every reader of a
  // participant must be made before it starts (Participant::Options::start_enabled): a
  // first participant reads only the scene, and the agent's own is made once the scene
  // came (OpenParticipantOnce), with everything it reads and writes.
  dds::Participant::Options first = dds::ParticipantOptionsFor(
      common, "mrtmp-agent " + robot_id_ + " (scene)", dds::SecurityIdentity("agent", robot_id_));
  first.start_enabled = false;
  first.lease_s = 60;  // it leaves within a second or two (Participant::Options::lease_s)
  first_participant_ = std::make_unique<dds::Participant>(first);
  first_scene_reader_ = std::make_unique<dds::Reader<msg::SceneInfoPubSubType>>(
      *first_participant_, topic::WORLD_SCENE,
      dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}},
      [this](const msg::SceneInfo& s, const auto&) { OnScene(s); }, nullptr, wire::CheckSceneInfo);
  first_participant_->Enable();
}

template <class F>
void AgentNode::Event(F&& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  event(*coord_);
  cv_.notify_all();
}

void AgentNode::OpenParticipant(const AgentReads& reads) {
  dds::Participant::Options options = dds::ParticipantOptionsFor(
      common_, "mrtmp-agent " + robot_id_, dds::SecurityIdentity("agent", robot_id_));
  options.start_enabled = false;
  participant_ = std::make_unique<dds::Participant>(options);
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
        const WorldClock clock = wire::DecodeClock(w);
        Event([&](AgentCoordinator& c) { c.OnWorldStatus(clock.world_version, clock.sim_time); });
      },
      [this](const msg::WorldStatus&, bool) {
        Event([&](AgentCoordinator& c) { c.OnWorldLost(); });
      });
  run_reader_ = std::make_unique<dds::Reader<msg::RunStatusPubSubType>>(
      *participant_, topic::RUN_STATUS, from_allocator,
      [this](const msg::RunStatus& m, const auto&) {
        const RunStatusReport s = wire::DecodeRunStatus(m);
        Event([&](AgentCoordinator& c) {
          c.OnRunStatus(s.phase == RunPhase::kFinished, s.success, s.summary);
        });
      },
      [this](const msg::RunStatus&, bool) {
        Event([&](AgentCoordinator& c) { c.OnAllocatorLost(Now()); });
      });
  announce_reader_ = std::make_unique<dds::Reader<msg::TargetAnnouncementPubSubType>>(
      *participant_, topic::ALLOC_ANNOUNCE, from_allocator,
      [this](const msg::TargetAnnouncement& a, const auto&) {
        const RoundAnnouncement round = wire::DecodeAnnouncement(a);
        Event([&](AgentCoordinator& c) {
          c.OnAnnouncement(a.header().incarnation(), round.round, round.targets, round.robots);
        });
      });
  assignment_reader_ = std::make_unique<dds::Reader<msg::AssignmentSetPubSubType>>(
      *participant_, topic::ALLOC_ASSIGNMENT, from_allocator,
      [this](const msg::AssignmentSet& a, const auto&) {
        AssignmentSet set = wire::DecodeAssignment(a);
        Event([&](AgentCoordinator& c) { c.OnAssignment(a.header().incarnation(), set); });
      });
  bid_writer_ =
      std::make_unique<dds::Writer<msg::BidPubSubType>>(*participant_, topic::ALLOC_BID, identity_);
  ack_writer_ = std::make_unique<dds::Writer<msg::AssignmentAckPubSubType>>(
      *participant_, topic::ALLOC_ACK, identity_);
  command_writer_ = std::make_unique<dds::Writer<msg::TrajectoryCommandPubSubType>>(
      *participant_, topic::EXEC_COMMAND, identity_);
  result_reader_ = std::make_unique<dds::Reader<msg::ExecutionResultPubSubType>>(
      *participant_, topic::EXEC_RESULT, from_world,
      [this](const msg::ExecutionResult& m, const auto&) {
        if (m.robot_id() != robot_id_ || m.agent_epoch() != identity_.incarnation) return;
        ExecResult r = wire::DecodeResult(m);
        std::lock_guard<std::mutex> lock(mutex_);
        results_[r.request_id] = std::move(r);
        cv_.notify_all();
      });
  reservation_writer_ = std::make_unique<dds::Writer<msg::MotionReservationPubSubType>>(
      *participant_, topic::MOTION_RESERVATION, identity_);
  grant_writer_ = std::make_unique<dds::Writer<msg::MotionGrantsPubSubType>>(
      *participant_, topic::MOTION_GRANT, identity_);
  progress_writer_ = std::make_unique<dds::Writer<msg::TaskProgressPubSubType>>(
      *participant_, topic::TASK_PROGRESS, identity_);
  OpenCellReaders(reads);
  participant_->Enable();
}

void AgentNode::OpenCellReaders(const AgentReads& reads) {
  const dds::ReaderChecks from_world{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}};
  object_reader_ = std::make_unique<dds::Reader<msg::ObjectStatePubSubType>>(
      *participant_, topic::WORLD_OBJECT, from_world,
      [this](const msg::ObjectState& o, const auto&) {
        ObjectRecord r = wire::DecodeObject(o);
        ObjectView v{std::move(r.object), r.status, std::move(r.held_by), r.version};
        Event([&](AgentCoordinator& c) { c.OnObject(std::move(v)); });
      },
      nullptr, wire::CheckObject, reads.states);
  robot_reader_ = std::make_unique<dds::Reader<msg::RobotStatePubSubType>>(
      *participant_, topic::ROBOT_STATE, from_world,
      [this](const msg::RobotState& m, const auto&) {
        ArmReport r = wire::DecodeArm(m);
        ArmView arm{std::move(r.joint_names), std::move(r.positions), r.gripper_width,
                    std::move(r.held_object), r.world_version};
        Event([&](AgentCoordinator& c) { c.OnArm(r.robot_id, std::move(arm), r.sim_time); });
      },
      nullptr, nullptr, reads.states);
  const dds::ReaderChecks from_agents{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}};
  // Another agent's claims or grants writer is gone (after the lease): its arm stands still
  // where it stopped, an obstacle planned around like any resting arm.
  const auto gone = [this](const std::string& robot, std::uint64_t epoch) {
    Event([&](AgentCoordinator& c) { c.claims().OnGone(robot, epoch); });
  };
  reservation_reader_ = std::make_unique<dds::Reader<msg::MotionReservationPubSubType>>(
      *participant_, topic::MOTION_RESERVATION, from_agents,
      [this](const msg::MotionReservation& r, const auto&) {
        if (r.robot_id() == robot_id_) return;  // its own (the validator checked the sender)
        Event([&](AgentCoordinator& c) { c.claims().OnClaim(wire::DecodeClaim(r)); });
      },
      [gone](const msg::MotionReservation& last, bool) {
        gone(last.robot_id().to_string(), last.agent_epoch());
      },
      [](const msg::MotionReservation& r) -> Check {
        // Only r's agent may speak for r: otherwise its writer's end would end r's claim.
        if (Check own = wire::CheckOwnRobot(r); !own) return own;
        return wire::CheckClaim(r);
      },
      reads.claims);
  grant_reader_ = std::make_unique<dds::Reader<msg::MotionGrantsPubSubType>>(
      *participant_, topic::MOTION_GRANT, from_agents,
      [this](const msg::MotionGrants& g, const auto&) {
        if (g.robot_id() == robot_id_) return;
        Event([&](AgentCoordinator& c) { c.claims().OnGrants(wire::DecodeGrants(g)); });
      },
      [gone](const msg::MotionGrants& last, bool) {
        gone(last.robot_id().to_string(), last.agent_epoch());
      },
      [](const msg::MotionGrants& g) { return wire::CheckOwnRobot(g); }, reads.claims);
  peer_status_reader_ = std::make_unique<dds::Reader<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, from_agents,
      [this](const msg::AgentStatus& a, const auto&) {
        if (a.robot_id() == robot_id_) return;
        Event([&](AgentCoordinator& c) { c.OnPeerStatus(a.robot_id().to_string(), Now()); });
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
    scene = coord_->TableScene();
    coord_->BiddingStarted();
    description = coord_->description();
  }
  const SceneRobot* robot = scene.FindRobot(robot_id_);
  if (!selector_ && robot && description) {
    ObstacleSelectionOptions selection;
    selection.ik.closed_form = options_.ik == "closed";
    selector_ = std::make_unique<ObstacleSelector>(std::make_shared<const RobotModel>(*description),
                                                   *robot, scene, selection);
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
    if (!bid_writer_->Write(wire::EncodeBid(BidOf(s, round, robot_id_, identity_.incarnation))))
      spdlog::error("could not publish the bid for {}", t);
    spdlog::info("round {}: bid for {}: {}", round, t,
                 s.feasible ? fmt::format("alpha {:.2f} beta {:.2f}, obstacles [{}]", s.alpha,
                                          s.beta, fmt::join(s.obstacles, ","))
                            : "infeasible: " + s.reason);
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->RecordBid(SelectionRecord(s, round));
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
  if (worker_thread_.joinable()) worker_thread_.join();
}

void AgentNode::OnScene(const msg::SceneInfo& info) {
  ServedScene scene = wire::DecodeServedScene(info);  // CheckSceneInfo has vetted it
  std::optional<AgentReads> reads = ReadsFor(scene, robot_id_, !common_.security_dir.empty());
  SceneNews news = NewsFor(std::move(scene), robot_id_, reads);
  std::lock_guard<std::mutex> lock(mutex_);
  coord_->OnScene(std::move(news), Now());
  // A scene without this robot fails the agent: its participant reads everything then,
  // to say so.
  cell_reads_ = reads.value_or(AgentReads{});
}

msg::AgentStatus AgentNode::StatusMessage() const {
  const AgentStatusFields f = coord_->Status();
  return wire::EncodeAgentStatus({robot_id_, identity_.incarnation, f.activity, f.scene_complete,
                                  f.scene_digest, f.world_version,
                                  static_cast<std::uint32_t>(f.objects_known), f.last_round,
                                  f.current_target, static_cast<std::uint32_t>(::getpid()),
                                  HostName()});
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
  if (worker_) r["tmp"] = worker_->Report();
  // The readers exist once the scene is known.
  const auto counts = [](const auto& reader) {
    return reader ? SampleCounts(*reader)
                  : nlohmann::json{
                        {"accepted", 0}, {"rejected", 0}, {"writers", 0}, {"writers_matched", 0}};
  };
  r["received"]["samples"] = {{topic::WORLD_SCENE, counts(scene_reader_)},
                              {topic::WORLD_OBJECT, counts(object_reader_)},
                              {topic::ROBOT_STATE, counts(robot_reader_)},
                              {topic::WORLD_STATUS, counts(world_status_reader_)},
                              {topic::RUN_STATUS, counts(run_reader_)},
                              {topic::ALLOC_ANNOUNCE, counts(announce_reader_)},
                              {topic::ALLOC_ASSIGNMENT, counts(assignment_reader_)},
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
  stop_ = &stop;
  worker_.emplace(domain_, WorkerOptions(), mutex_, cv_, *coord_, trace_,
                  static_cast<AgentWorker::Link&>(*this));
  worker_thread_ = std::thread([this] {
    worker_->Run();
    worker_done_ = true;
  });
  while (true) {
    if (stop.WaitFor(10ms)) {
      code = 128 + stop.signal_number();
      break;
    }
    WaitWhileHung(stop, "coordination loop", false);
    CheckWorker();
    if (cell_readers_) PublishGrants();  // the others' claims heard since
    AgentCoordinator::Step step;
    std::optional<msg::AgentStatus> status;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      step = coord_->Tick(Now());
      if (step.publish_status) status = StatusMessage();
    }
    if (step.done && !cell_readers_ && !participant_) {
      // Failed before the scene came (no world): the participant is made to say so.
      OpenParticipantOnce(AgentReads{});
      std::lock_guard<std::mutex> lock(mutex_);
      status = StatusMessage();
    }
    if (status && status_writer_) status_writer_->Write(*status);
    if (step.done) {
      code = step.exit_code;
      break;
    }
    // Bids and acknowledgements, outside the lock (obstacle selection takes a while).
    if (step.bid) Bid(step.bid->first, step.bid->second, stop);
    if (step.ack) {
      ack_writer_->Write(wire::EncodeAck({robot_id_, identity_.incarnation, *step.ack}));
    }
    OpenParticipantOnce();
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
  if (worker_thread_.joinable()) worker_thread_.join();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->SetActivity(AgentActivity::kStopping);  // unless failed
  }
  if (status_writer_) status_writer_->WaitForAcknowledgments(1s);
  WriteReport(common_.report_path, Report());
  return code;
}

// The agent's participant, once the scene tells which work cell this robot is in: made
// then with the readers of that cell's partitions (see Participant::SubscriberFor) and
// every other reader and writer, before it starts. Outside the lock: the callbacks take it.
void AgentNode::OpenParticipantOnce(std::optional<AgentReads> reads) {
  if (!reads) {
    std::lock_guard<std::mutex> lock(mutex_);
    reads.swap(cell_reads_);
  }
  if (reads && !cell_readers_) {
    // Refused by Fast DDS (a topic profile, DDS-Security): this agent cannot go on; bad
    // configuration is the user's to fix (kExitUsage).
    const auto cannot = [&](const std::exception& e, int code) {
      std::lock_guard<std::mutex> lock(mutex_);
      coord_->Fail(fmt::format("cannot read work cell '{}': {}", reads->cell, e.what()), code);
    };
    try {
      OpenParticipant(*reads);
      cell_readers_ = std::move(reads);
    } catch (const ConfigError& e) {
      CloseParticipant();
      return cannot(e, kExitUsage);
    } catch (const std::exception& e) {
      CloseParticipant();
      return cannot(e, kExitFailure);
    }
    // The agent's own participant reads the scenes from now on.
    first_scene_reader_.reset();
    first_participant_.reset();
    // Resting, granting nothing yet: the other agents know of this one before it claims.
    PublishClaim();
    PublishGrants(true);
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

// What OpenParticipant made before it threw: its entities, then the participant.
void AgentNode::CloseParticipant() {
  peer_status_reader_.reset();
  grant_reader_.reset();
  reservation_reader_.reset();
  robot_reader_.reset();
  object_reader_.reset();
  progress_writer_.reset();
  grant_writer_.reset();
  reservation_writer_.reset();
  result_reader_.reset();
  command_writer_.reset();
  ack_writer_.reset();
  bid_writer_.reset();
  assignment_reader_.reset();
  announce_reader_.reset();
  run_reader_.reset();
  world_status_reader_.reset();
  scene_reader_.reset();
  status_writer_.reset();
  participant_.reset();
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
    if (status_writer_) {
      status_writer_->Write(status);
      status_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
    }
    WriteReport(common_.report_path, Report());
  } else {
    spdlog::critical("the worker holds the agent's lock: no report");
  }
  spdlog::default_logger()->flush();
  std::abort();
}

}  // namespace mrtmp::agents
