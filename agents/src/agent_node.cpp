#include "agent_node.h"

#include <signal.h>
#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "agent_topics.h"
#include "fault_injection.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/report.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/msg/topics.h"
#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/convert.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"
#include "mrtmp/wire/run_status.h"
#include "mrtmp/wire/scene_info.h"
#include "mrtmp/wire/world_state.h"

namespace mrtmp::agents {

template <class F>
void AgentNode::Event(F&& event) {
  std::lock_guard<std::mutex> lock(mutex_);
  event(*coord_);
  cv_.notify_all();
}

template <class Decode>
auto AgentNode::Feed(Decode decode) {
  return [this, decode](const auto& sample, const auto&) {
    auto record = decode(sample);
    Event([&](AgentCoordinator& c) { c.On(std::move(record)); });
  };
}

namespace {

const dds::ReaderChecks kFromWorld{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}};
const dds::ReaderChecks kFromAllocator{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}};
const dds::ReaderChecks kFromAgents{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}};

dds::Participant::Options AgentParticipant(const CommonOptions& common, const std::string& name,
                                           const std::string& robot) {
  dds::Participant::Options o =
      dds::ParticipantOptionsFor(common, name, dds::SecurityIdentity("agent", robot));
  o.start_enabled = false;
  return o;
}

}  // namespace

AgentNode::SceneTopics::SceneTopics(AgentNode& n)
    : participant([&] {
        auto o =
            AgentParticipant(n.common_, "mrtmp-agent " + n.robot_id_ + " (scene)", n.robot_id_);
        o.lease_s = 60;  // it leaves within a second or two (Participant::Options::lease_s)
        return o;
      }()),
      scene(
          participant, topic::WORLD_SCENE, kFromWorld,
          [&n](const msg::SceneInfo& s, const auto&) { n.OnScene(wire::DecodeServedScene(s)); },
          nullptr, wire::CheckSceneInfo) {
  participant.Enable();
}

AgentNode::Topics::Topics(AgentNode& n, AgentReads cell_reads)
    : reads(std::move(cell_reads)),
      me{msg::SCHEMA_VERSION, msg::ROLE_AGENT, n.robot_id_, n.incarnation_},
      participant(AgentParticipant(n.common_, "mrtmp-agent " + n.robot_id_, n.robot_id_)),
      status(participant, topic::AGENT_STATUS, me),
      bid(participant, topic::ALLOC_BID, me),
      ack(participant, topic::ALLOC_ACK, me),
      command(participant, topic::EXEC_COMMAND, me),
      claim(participant, topic::MOTION_RESERVATION, me),
      grants(participant, topic::MOTION_GRANT, me),
      progress(participant, topic::TASK_PROGRESS, me),
      scene(
          participant, topic::WORLD_SCENE, kFromWorld,
          [&n](const msg::SceneInfo& s, const auto&) { n.OnScene(wire::DecodeServedScene(s)); },
          nullptr, wire::CheckSceneInfo),
      world_status(
          participant, topic::WORLD_STATUS, kFromWorld,
          [&n](const msg::WorldStatus& s, const auto&) {
            const WorldClock clock = wire::DecodeClock(s);
            n.Event([&](auto& c) { c.On(clock, s.header().incarnation()); });
          },
          [&n](const msg::WorldStatus& last, bool) {
            n.Event([&](auto& c) { c.OnWorldLost(last.header().incarnation()); });
          }),
      run(participant, topic::RUN_STATUS, kFromAllocator, n.Feed(wire::DecodeRunStatus),
          [&n](const auto&, bool) { n.Event([](auto& c) { c.OnAllocatorLost(Now()); }); }),
      announcements(participant, topic::ALLOC_ANNOUNCE, kFromAllocator,
                    [&n](const msg::TargetAnnouncement& a, const auto&) {
                      const RoundAnnouncement r = wire::DecodeAnnouncement(a);
                      n.Event([&](auto& c) {
                        c.OnAnnouncement(a.header().incarnation(), r.round, r.targets, r.robots);
                      });
                    }),
      assignments(participant, topic::ALLOC_ASSIGNMENT, kFromAllocator,
                  [&n](const msg::AssignmentSet& a, const auto&) {
                    const AssignmentSet set = wire::DecodeAssignment(a);
                    n.Event([&](auto& c) { c.OnAssignment(a.header().incarnation(), set); });
                  }),
      results(participant, topic::EXEC_RESULT, kFromWorld, n.Feed(wire::DecodeResult)),
      objects(participant, topic::WORLD_OBJECT, kFromWorld, n.Feed(wire::DecodeObject), nullptr,
              wire::CheckObject, reads.states),
      arms(participant, topic::ROBOT_STATE, kFromWorld, n.Feed(wire::DecodeArm), nullptr, nullptr,
           reads.arms),
      // Only r's agent may speak for r, or its writer's end would end r's claim.
      claims(
          participant, topic::MOTION_RESERVATION, kFromAgents,
          [&n](const msg::MotionReservation& r, const auto&) {
            if (r.robot_id() == n.robot_id_) return;  // its own
            n.Event([&](auto& c) { c.claims().OnClaim(wire::DecodeClaim(r)); });
          },
          [&n](const msg::MotionReservation& last, bool) {
            n.PeerGone(last.robot_id().to_string(), last.agent_epoch());
          },
          [](const msg::MotionReservation& r) -> Check {
            if (Check own = wire::CheckOwnRobot(r); !own) return own;
            return wire::CheckClaim(r);
          },
          reads.claims),
      peer_grants(
          participant, topic::MOTION_GRANT, kFromAgents,
          [&n](const msg::MotionGrants& g, const auto&) {
            if (g.robot_id() == n.robot_id_) return;
            n.Event([&](auto& c) { c.claims().OnGrants(wire::DecodeGrants(g)); });
          },
          [&n](const msg::MotionGrants& last, bool) {
            n.PeerGone(last.robot_id().to_string(), last.agent_epoch());
          },
          [](const msg::MotionGrants& g) { return wire::CheckOwnRobot(g); }, reads.claims),
      peers(
          participant, topic::AGENT_STATUS, kFromAgents,
          [&n](const msg::AgentStatus& a, const auto&) {
            if (a.robot_id() == n.robot_id_) return;
            n.Event([&](auto& c) { c.OnPeerStatus(a.robot_id().to_string(), Now()); });
          },
          nullptr, [](const msg::AgentStatus& a) { return wire::CheckOwnRobot(a); }, reads.claims) {
}

AgentNode::AgentNode(const CommonOptions& common, const AgentOptions& options)
    : common_(common),
      options_(options),
      robot_id_(common.instance),
      incarnation_(RandomIncarnation()),
      started_at_(NowIso8601()),
      trace_(common.trace_path, common.instance),
      // A bad domain file is bad configuration: refused before anything starts.
      domain_(task::Domain::Load(
          ResolveDataUri(options.task_domain, std::filesystem::current_path()), KnownActions())),
      watchdog_(options.worker_timeout) {
  AgentCoordinator::Options co;
  co.wait = options.wait;
  co.silent_after = 5.0;  // an agent's status comes every second
  co.where = fmt::format(" on domain {}", common.domain_id);
  coord_.emplace(robot_id_, incarnation_, co);
  bidder_.emplace(robot_id_, incarnation_, Bidder::Options{options.Selection()}, mutex_, *coord_,
                  static_cast<Bidder::Port&>(*this));
  scene_topics_ = std::make_unique<SceneTopics>(*this);
}

AgentNode::~AgentNode() {
  {
    // Run left by an exception: the worker stops too.
    std::lock_guard<std::mutex> lock(mutex_);
    if (!coord_->Over()) coord_->Fail("the agent is stopping", kExitFailure);
  }
  cv_.notify_all();
  worker_.reset();  // its thread ends before the topics go
}

void AgentNode::PeerGone(const std::string& robot, std::uint64_t epoch) {
  Event([&](AgentCoordinator& c) { c.claims().OnGone(robot, epoch); });
}

void AgentNode::OnScene(ServedScene scene) {
  std::optional<AgentReads> reads = ReadsFor(scene, robot_id_, !common_.security_dir.empty());
  SceneNews news = NewsFor(std::move(scene), robot_id_, reads);
  std::lock_guard<std::mutex> lock(mutex_);
  coord_->OnScene(std::move(news), Now());
  // A scene without this robot fails the agent: its participant reads everything then,
  // to say so.
  scene_reads_ = reads.value_or(AgentReads{});
}

// Outside the lock: the callbacks take it.
void AgentNode::OpenTopicsOnce(std::optional<AgentReads> reads) {
  if (!reads) {
    std::lock_guard<std::mutex> lock(mutex_);
    reads.swap(scene_reads_);
  }
  if (!reads) return;
  if (topics_) {
    if (auto why = ReadsChange(topics_->reads, *reads, robot_id_)) {
      std::lock_guard<std::mutex> lock(mutex_);
      coord_->Fail(*why, kExitFailure);
    }
    return;
  }
  // Refused by Fast DDS (a topic profile, DDS-Security): this agent cannot go on; bad
  // configuration is the user's to fix (kExitUsage).
  const auto cannot = [&](const std::exception& e, int code) {
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->Fail(fmt::format("cannot read work cell '{}': {}", reads->cell, e.what()), code);
  };
  try {
    topics_ = std::make_unique<Topics>(*this, *reads);
    // Started once the worker can see it: a task may come with the first samples.
    topics_->participant.Enable();
  } catch (const ConfigError& e) {
    topics_.reset();
    return cannot(e, kExitUsage);
  } catch (const std::exception& e) {
    topics_.reset();
    return cannot(e, kExitFailure);
  }
  scene_topics_.reset();  // the agent's own participant reads the scenes from now on
  const std::string where = reads->cell.empty() ? "one table" : "work cell " + reads->cell;
  if (!reads->claims.empty()) {
    spdlog::info("{}: reading the motion claims of {} only", where, fmt::join(reads->claims, ","));
  }
  if (reads->cell.empty() && !reads->arms.empty()) {
    spdlog::info("one table: reading the arm states of those robots only");
  }
  if (!reads->states.empty()) {
    spdlog::info("work cell {}: reading the arm and object states of this cell only", reads->cell);
  } else if (!reads->cell.empty()) {
    // The world writes every cell's states in one partition then (see WorldNode).
    spdlog::info("work cell {}: DDS-Security: reading every cell's arm and object states",
                 reads->cell);
  }
  // Resting, granting nothing yet: the other agents know of this one before it claims.
  PublishClaim();
  WriteGrants(true);
}

namespace {

msg::AgentStatus StatusOf(const AgentCoordinator& c, const std::string& robot,
                          std::uint64_t incarnation) {
  const AgentStatusFields f = c.Status();
  return wire::EncodeAgentStatus({robot, incarnation, f.activity, f.scene_complete, f.scene_digest,
                                  f.world_version, static_cast<std::uint32_t>(f.objects_known),
                                  f.last_round, f.current_target,
                                  static_cast<std::uint32_t>(::getpid()), HostName()});
}

}  // namespace

void AgentNode::PublishStatus() {
  std::unique_lock<std::mutex> lock(mutex_);
  msg::AgentStatus status = StatusOf(*coord_, robot_id_, incarnation_);
  lock.unlock();
  if (topics_) topics_->status.Write(status);
}

bool AgentNode::PublishBid(const ObstacleBid& bid) {
  return topics_->bid.Write(wire::EncodeBid(bid));
}

nlohmann::json AgentNode::Report() const {
  nlohmann::json r = ReportHeader(common_, started_at_);
  if (topics_) r["dds"] = DiscoveryReport(topics_->participant);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    r.update(coord_->Report());
    if (worker_) r["tmp"] = worker_->Report();
  }
  r["robot"] = robot_id_;
  r["epoch"] = incarnation_;
  r["worker"] = {{"timeout_s", watchdog_.timeout()},
                 {"longest_silence_s", watchdog_.longest_silence()}};
  // The readers' counts, each once it exists (the agent's own once the scene came).
  auto& samples = r["received"]["samples"] = nlohmann::json::object();
  if (scene_topics_) samples[topic::WORLD_SCENE] = SampleCounts(scene_topics_->scene);
  if (const Topics* d = topics_.get()) {
    samples = {{topic::WORLD_SCENE, SampleCounts(d->scene)},
               {topic::WORLD_OBJECT, SampleCounts(d->objects)},
               {topic::ROBOT_STATE, SampleCounts(d->arms)},
               {topic::WORLD_STATUS, SampleCounts(d->world_status)},
               {topic::RUN_STATUS, SampleCounts(d->run)},
               {topic::ALLOC_ANNOUNCE, SampleCounts(d->announcements)},
               {topic::ALLOC_ASSIGNMENT, SampleCounts(d->assignments)},
               {topic::MOTION_RESERVATION, SampleCounts(d->claims)},
               {topic::MOTION_GRANT, SampleCounts(d->peer_grants)}};
  }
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
  worker_.emplace(domain_, options_.Worker(), mutex_, cv_, *coord_, trace_,
                  static_cast<AgentWorker::Link&>(*this));
  worker_->Start();
  while (true) {
    if (stop.WaitFor(10ms)) {
      code = 128 + stop.signal_number();
      break;
    }
    WaitWhileHung(stop, "coordination loop", false);
    CheckWorker();
    if (topics_) PublishGrants();  // the others' claims heard since
    AgentCoordinator::Step step;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      step = coord_->Tick(Now());
    }
    bool status = step.publish_status;
    if (step.done && !topics_) {
      // Failed before the scene came (no world): the participant is made to say so.
      OpenTopicsOnce(AgentReads{});
      status = true;
    }
    if (status) PublishStatus();
    if (step.done) {
      code = step.exit_code;
      break;
    }
    // Bids and acknowledgements, outside the lock (obstacle selection takes a while).
    if (step.bid) bidder_->Round(step.bid->first, step.bid->second);
    if (step.ack) topics_->ack.Write(wire::EncodeAck({robot_id_, incarnation_, *step.ack}));
    OpenTopicsOnce();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    cv_.notify_all();
  }
  // A hung worker would hold the process for ever: it gets a while, then is left behind.
  if (!worker_->JoinWithin(10.0)) {
    spdlog::error("the worker thread did not stop within 10 s: exiting without it");
    WriteReport(common_.report_path, Report());
    spdlog::default_logger()->flush();
    std::_Exit(code == kExitOk ? kExitFailure : code);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    coord_->SetActivity(AgentActivity::kStopping);  // unless failed
  }
  if (topics_) topics_->status.WaitForAcknowledgments(1s);
  WriteReport(common_.report_path, Report());
  return code;
}

void AgentNode::Pulse() { watchdog_.Pulse(Now()); }

// A stuck worker while the coordination loop still answers for the process: the
// allocator would wait on it for ever. The process gives itself up the way a watchdog
// would: it says why, publishes its failure, writes its report and aborts (SIGABRT; the
// launcher restarts it with --restart agents). A worker stuck holding mutex_ stops this
// loop too; the allocator's --hang-timeout catches that.
void AgentNode::CheckWorker() {
  const std::optional<double> silence = watchdog_.Check(Now());
  if (!silence) return;
  // Give up within 5 s whatever blocks below (a full log pipe, the lock): SIGALRM aborts.
  struct sigaction action {};
  action.sa_handler = [](int) { std::abort(); };
  ::sigaction(SIGALRM, &action, nullptr);
  ::alarm(5);
  const std::string why = fmt::format(
      "the worker thread has shown no progress for {:.1f} s (--worker-timeout {} s): "
      "aborting this process",
      *silence, watchdog_.timeout());
  spdlog::critical("{}", why);
  std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
  for (int i = 0; i < 200 && !lock.try_lock(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (lock.owns_lock()) {
    const auto& current = coord_->current();
    coord_->Fail(why + (current ? " (it was on " + TaskBook::Key(*current) + ")" : ""),
                 kExitFailure);
    msg::AgentStatus status = StatusOf(*coord_, robot_id_, incarnation_);
    lock.unlock();
    if (topics_) {
      topics_->status.Write(status);
      topics_->status.WaitForAcknowledgments(std::chrono::seconds(1));
    }
    WriteReport(common_.report_path, Report());
  } else {
    spdlog::critical("the worker holds the agent's lock: no report");
  }
  spdlog::default_logger()->flush();
  std::abort();
}

}  // namespace mrtmp::agents
