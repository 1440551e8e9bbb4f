#include "agent_node.h"

#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/common/msg_convert.h"
#include "mrtmp/common/report.h"
#include "mrtmp/msg/topics.h"

namespace mrtmp::agents {

namespace {

using Clock = std::chrono::steady_clock;

// The static scene from the world's SceneInfo (objects come on their own topic).
Scene SceneFromMsg(const msg::SceneInfo& info) {
  Scene s;
  s.name = info.scene_name().to_string();
  s.source = "world";
  s.table.X_WT = convert::PoseFromMsg(info.table().pose());
  s.table.size_x = info.table().size_x();
  s.table.size_y = info.table().size_y();
  s.table.thickness = info.table().thickness();
  for (const auto& r : info.robots()) {
    SceneRobot robot;
    robot.id = r.robot_id().to_string();
    robot.description = info.descriptions()[r.description_index()].uri().to_string();
    robot.X_WB = convert::PoseFromMsg(r.base_pose());
    robot.initial_joints = r.initial_joints();
    s.robots.push_back(std::move(robot));
  }
  for (const auto& m : info.safe_regions()) {
    SafeRegion r;
    r.id = m.region_id().to_string();
    r.X_WS = convert::PoseFromMsg(m.pose());
    r.size_x = m.size_x();
    r.size_y = m.size_y();
    s.safe_regions.push_back(std::move(r));
  }
  for (const auto& m : info.fixtures()) {
    s.fixtures.push_back({m.fixture_id().to_string(),
                          convert::ShapeFromMsg(m.shape()),
                          convert::PoseFromMsg(m.pose()),
                          {}});
  }
  for (const auto& t : info.target_ids()) s.targets.push_back(t.to_string());
  return s;
}

ObjectStatus StatusFromMsg(msg::ObjectStatus s) {
  switch (s) {
    case msg::OBJECT_ON_TABLE:
      return ObjectStatus::kOnTable;
    case msg::OBJECT_HELD:
      return ObjectStatus::kHeld;
    case msg::OBJECT_IN_SAFE_REGION:
      return ObjectStatus::kInSafeRegion;
    case msg::OBJECT_FALLEN:
      return ObjectStatus::kFallen;
  }
  return ObjectStatus::kFallen;
}

// Everything SceneFromMsg relies on.
std::string SceneValidation(const msg::SceneInfo& s) {
  std::string why = convert::CheckPose(s.table().pose());
  for (const auto& r : s.robots()) {
    if (!why.empty()) break;
    if (r.description_index() >= s.descriptions().size()) {
      return fmt::format("robot {} names description {} of {}", r.robot_id().to_string(),
                         r.description_index(), s.descriptions().size());
    }
    why = convert::CheckPose(r.base_pose());
  }
  for (const auto& f : s.fixtures()) {
    if (!why.empty()) break;
    why = convert::CheckShape(f.shape());
    if (why.empty()) why = convert::CheckPose(f.pose());
  }
  for (const auto& r : s.safe_regions()) {
    if (!why.empty()) break;
    why = convert::CheckPose(r.pose());
  }
  return why;
}

std::string ObjectValidation(const msg::ObjectState& o) {
  if (o.object_id().size() == 0) return "empty object id";
  std::string why = convert::CheckShape(o.shape());
  return why.empty() ? convert::CheckPose(o.pose()) : why;
}

const char* ActivityName(msg::AgentActivity a) {
  switch (a) {
    case msg::AGENT_STARTING:
      return "starting";
    case msg::AGENT_WAITING:
      return "waiting";
    case msg::AGENT_READY:
      return "ready";
    case msg::AGENT_BIDDING:
      return "bidding";
    case msg::AGENT_PLANNING:
      return "planning";
    case msg::AGENT_EXECUTING:
      return "executing";
    case msg::AGENT_FAILED:
      return "failed";
    case msg::AGENT_STOPPING:
      return "stopping";
  }
  return "unknown";
}

}  // namespace

AgentNode::AgentNode(const CommonOptions& common, const AgentOptions& options)
    : common_(common),
      options_(options),
      robot_id_(common.instance),
      started_at_(NowIso8601()),
      view_(common.instance) {
  identity_ = {msg::SCHEMA_VERSION, msg::ROLE_AGENT, robot_id_, RandomIncarnation()};
  participant_ = std::make_unique<dds::Participant>(
      dds::ParticipantOptionsFor(common, "mrtmp-agent " + robot_id_));
  status_writer_ = std::make_unique<dds::Writer<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, identity_);
  const dds::ReaderChecks from_world{msg::SCHEMA_VERSION, {msg::ROLE_WORLD}};
  const dds::ReaderChecks from_allocator{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}};
  scene_reader_ = std::make_unique<dds::Reader<msg::SceneInfoPubSubType>>(
      *participant_, topic::WORLD_SCENE, from_world,
      [this](const msg::SceneInfo& s, const auto&) { OnScene(s); }, nullptr, SceneValidation);
  object_reader_ = std::make_unique<dds::Reader<msg::ObjectStatePubSubType>>(
      *participant_, topic::WORLD_OBJECT, from_world,
      [this](const msg::ObjectState& o, const auto&) {
        ObjectView v;
        v.object.id = o.object_id().to_string();
        v.object.shape = convert::ShapeFromMsg(o.shape());
        v.object.X_WO = convert::PoseFromMsg(o.pose());
        v.object.mass = o.mass();
        v.status = StatusFromMsg(o.status());
        v.held_by = o.held_by().to_string();
        v.version = o.world_version();
        std::lock_guard<std::mutex> lock(mutex_);
        view_.UpdateObject(std::move(v));
        world_version_ = std::max(world_version_, o.world_version());
        ++revision_;
      },
      nullptr, ObjectValidation);
  robot_reader_ = std::make_unique<dds::Reader<msg::RobotStatePubSubType>>(
      *participant_, topic::ROBOT_STATE, from_world, [this](const msg::RobotState& r, const auto&) {
        ArmView arm;
        for (const auto& n : r.joint_names()) arm.joint_names.push_back(n.to_string());
        arm.positions = r.positions();
        arm.gripper_width = r.gripper_width();
        arm.held_object = r.held_object().to_string();
        arm.version = r.world_version();
        std::lock_guard<std::mutex> lock(mutex_);
        view_.UpdateArm(r.robot_id().to_string(), std::move(arm));
        ++revision_;
      });
  world_status_reader_ = std::make_unique<dds::Reader<msg::WorldStatusPubSubType>>(
      *participant_, topic::WORLD_STATUS, from_world,
      [this](const msg::WorldStatus& w, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        ++world_status_samples_;
        world_version_ = std::max(world_version_, w.world_version());
      });
  run_reader_ = std::make_unique<dds::Reader<msg::RunStatusPubSubType>>(
      *participant_, topic::RUN_STATUS, from_allocator,
      [this](const msg::RunStatus& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!allocator_alive_) spdlog::info("the allocator is here");
        allocator_seen_ = true;
        allocator_alive_ = true;
        if (s.state() == msg::RUN_FINISHED && !run_finished_) {
          run_finished_ = true;
          run_outcome_ = {{"success", s.success()}, {"summary", s.summary()}};
          ++revision_;
        }
      },
      [this](const msg::RunStatus&, bool) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (run_finished_) return;
        allocator_alive_ = false;
        allocator_lost_at_ = Clock::now();
        spdlog::warn("the allocator is gone; waiting {} s for it to come back", options_.wait);
      });
  announce_reader_ = std::make_unique<dds::Reader<msg::TargetAnnouncementPubSubType>>(
      *participant_, topic::ALLOC_ANNOUNCE, from_allocator,
      [this](const msg::TargetAnnouncement& a, const auto&) { OnAnnouncement(a); });
  assignment_reader_ = std::make_unique<dds::Reader<msg::AssignmentSetPubSubType>>(
      *participant_, topic::ALLOC_ASSIGNMENT, from_allocator,
      [this](const msg::AssignmentSet& a, const auto&) { OnAssignment(a); });
  bid_writer_ =
      std::make_unique<dds::Writer<msg::BidPubSubType>>(*participant_, topic::ALLOC_BID, identity_);
  ack_writer_ = std::make_unique<dds::Writer<msg::AssignmentAckPubSubType>>(
      *participant_, topic::ALLOC_ACK, identity_);
}

void AgentNode::OnAssignment(const msg::AssignmentSet& a) {
  std::lock_guard<std::mutex> lock(mutex_);
  NoteAllocator(a.header().incarnation());
  if (a.allocation_epoch() <= allocation_epoch_) return;
  allocation_epoch_ = a.allocation_epoch();
  std::vector<std::pair<std::uint32_t, std::string>> mine;
  nlohmann::json items = nlohmann::json::array();
  for (const auto& i : a.items()) {
    if (i.robot_id() != robot_id_) continue;
    // The queue holds the targets this robot picks; clearing for another robot's pick is
    // listed with its objects.
    if (i.kind() == msg::ASSIGN_PICK_TARGET) mine.push_back({i.order(), i.target_id().to_string()});
    std::vector<std::string> objects;
    for (const auto& o : i.objects()) objects.push_back(o.to_string());
    items.push_back({{"target", i.target_id().to_string()},
                     {"order", i.order()},
                     {"utility", i.utility()},
                     {"objects", objects}});
  }
  std::sort(mine.begin(), mine.end());
  queue_.clear();
  for (const auto& [order, target] : mine) queue_.push_back(target);
  assignment_ = {{"round", a.round_id()},
                 {"epoch", a.allocation_epoch()},
                 {"mode", a.mode().to_string()},
                 {"items", items}};
  spdlog::info("allocation {}: {}", a.allocation_epoch(),
               queue_.empty() ? std::string("nothing for this robot")
                              : fmt::format("targets {}", fmt::join(queue_, ", ")));
  ack_pending_ = true;
  ++revision_;
}

void AgentNode::Bid(std::uint64_t round, const std::vector<std::string>& targets,
                    const StopSignal& stop) {
  Scene scene;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    scene = view_.AssembledScene();
    // Only what stands on the table can be in the way: not what an arm holds, what sits in
    // a safe region or what has fallen.
    std::erase_if(scene.objects, [&](const SceneObject& o) {
      const ObjectView* v = view_.FindObject(o.id);
      return v && v->status != ObjectStatus::kOnTable;
    });
    activity_ = msg::AGENT_BIDDING;
    ++revision_;
  }
  std::optional<RobotDescription> description;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    description = description_;
  }
  const SceneRobot* robot = scene.FindRobot(robot_id_);
  if (!selector_ && robot && description) {
    selector_ = std::make_unique<ObstacleSelector>(std::make_shared<const RobotModel>(*description),
                                                   *robot, scene);
  }
  for (const auto& t : targets) {
    // A stop, or a newer round, ends this one's bidding.
    if (stop.stop_requested()) break;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_round_ && pending_round_->first > round) break;
    }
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
    bids_.push_back({{"round", round},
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
  activity_ = msg::AGENT_READY;
  ++revision_;
}

AgentNode::~AgentNode() = default;

void AgentNode::OnScene(const msg::SceneInfo& info) {
  Scene statics = SceneFromMsg(info);  // SceneValidation has vetted what this reads
  std::vector<std::string> ids;
  for (const auto& id : info.object_ids()) ids.push_back(id.to_string());
  std::lock_guard<std::mutex> lock(mutex_);
  spdlog::info("scene '{}' from the world: {} objects, {} robots", statics.name, ids.size(),
               statics.robots.size());
  view_.SetScene(std::move(statics), info.scene_digest().to_string(), std::move(ids));
  for (const auto& r : info.robots()) {
    if (r.robot_id() != robot_id_) continue;
    const auto& d = info.descriptions()[r.description_index()];
    try {
      description_ = ParseRobotDescription(d.urdf(), d.uri().to_string());
    } catch (const ConfigError& e) {
      failure_ = std::string("the world's description of this robot is unusable: ") + e.what();
    }
  }
  ++revision_;
}

void AgentNode::NoteAllocator(std::uint64_t incarnation) {
  // A restarted allocator counts its rounds and epochs from 1 again.
  if (incarnation == allocator_incarnation_) return;
  if (allocator_incarnation_ != 0) spdlog::info("a new allocator: its rounds start again");
  allocator_incarnation_ = incarnation;
  last_round_ = 0;
  allocation_epoch_ = 0;
}

void AgentNode::OnAnnouncement(const msg::TargetAnnouncement& a) {
  std::vector<std::string> targets, robots;
  for (const auto& t : a.target_ids()) targets.push_back(t.to_string());
  for (const auto& r : a.robot_ids()) robots.push_back(r.to_string());
  std::lock_guard<std::mutex> lock(mutex_);
  NoteAllocator(a.header().incarnation());
  announcements_.push_back({{"round", a.round_id()}, {"targets", targets}, {"robots", robots}});
  if (std::find(robots.begin(), robots.end(), robot_id_) == robots.end()) {
    spdlog::info("round {} does not include this robot", a.round_id());
    return;
  }
  spdlog::info("round {}: targets {}", a.round_id(), fmt::join(targets, ","));
  if (a.round_id() > last_round_) pending_round_ = {a.round_id(), targets};
  last_round_ = std::max(last_round_, a.round_id());
  ++revision_;
}

msg::AgentStatus AgentNode::StatusMessage() const {
  msg::AgentStatus m;
  m.robot_id(robot_id_);
  m.agent_epoch(identity_.incarnation);
  m.activity(activity_);
  m.scene_complete(activity_ == msg::AGENT_READY ||
                   (activity_ == msg::AGENT_STOPPING && !digest_.empty()));
  m.scene_digest(digest_);
  m.world_version(world_version_);
  m.objects_known(static_cast<uint32_t>(view_.objects_known()));
  m.last_round(last_round_);
  m.pid(static_cast<uint32_t>(::getpid()));
  m.host(HostName());
  return m;
}

nlohmann::json AgentNode::Report() const {
  nlohmann::json r = ReportHeader(common_, started_at_);
  std::lock_guard<std::mutex> lock(mutex_);
  r["robot"] = robot_id_;
  r["epoch"] = identity_.incarnation;
  r["activity"] = ActivityName(activity_);
  if (!failure_.empty()) r["failure"] = failure_;
  nlohmann::json scene = {{"received", view_.has_scene()},
                          {"name", view_.statics().name},
                          {"world_digest", view_.world_digest()},
                          {"digest", digest_},
                          {"objects_expected", view_.objects_expected()},
                          {"objects_known", view_.objects_known()},
                          {"targets", view_.statics().targets},
                          {"robots", view_.statics().robots.size()},
                          {"world_version", world_version_}};
  r["received"] = {
      {"scene", scene},
      {"own_arm", view_.own_arm()
                      ? nlohmann::json{{"joint_names", view_.own_arm()->joint_names},
                                       {"positions", view_.own_arm()->positions},
                                       {"gripper_width", view_.own_arm()->gripper_width}}
                      : nlohmann::json()},
      {"robot_description", description_ ? nlohmann::json{{"name", description_->name},
                                                          {"joints", description_->joints.size()}}
                                         : nlohmann::json()},
      {"world_status_samples", world_status_samples_},
      {"allocator_seen", allocator_seen_},
      {"announcements", announcements_},
      {"bids", bids_},
      {"assignment", assignment_},
      {"queue", queue_},
      {"run_outcome", run_outcome_}};
  r["received"]["samples"] = {{scene_reader_->topic(), SampleCounts(*scene_reader_)},
                              {object_reader_->topic(), SampleCounts(*object_reader_)},
                              {robot_reader_->topic(), SampleCounts(*robot_reader_)},
                              {world_status_reader_->topic(), SampleCounts(*world_status_reader_)},
                              {run_reader_->topic(), SampleCounts(*run_reader_)},
                              {announce_reader_->topic(), SampleCounts(*announce_reader_)},
                              {assignment_reader_->topic(), SampleCounts(*assignment_reader_)}};
  return r;
}

int AgentNode::Run(StopSignal& stop) {
  using namespace std::chrono_literals;
  const auto t0 = Clock::now();
  const auto wait =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.wait));
  auto last_publish = Clock::now();
  std::uint64_t published = ~0ull;
  int code = kExitOk;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    activity_ = msg::AGENT_WAITING;
  }
  spdlog::info("robot {} looking for the world and the allocator on domain {}", robot_id_,
               common_.domain_id);
  while (true) {
    if (stop.WaitFor(10ms)) {
      code = 128 + stop.signal_number();
      break;
    }
    std::optional<msg::AgentStatus> status;
    bool done = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (view_.has_scene() && !view_.own_robot_in_scene()) {
        std::vector<std::string> ids;
        for (const auto& r : view_.statics().robots) ids.push_back(r.id);
        failure_ = fmt::format("scene '{}' has no robot '{}' (robots: {})", view_.statics().name,
                               robot_id_, fmt::join(ids, ", "));
        code = kExitUsage;
      }
      if (activity_ == msg::AGENT_WAITING && view_.complete() && failure_.empty()) {
        digest_ = SceneDigest(view_.AssembledScene());
        if (digest_ != view_.world_digest()) {
          failure_ = fmt::format("the scene rebuilt here (digest {}) differs from the world's ({})",
                                 digest_, view_.world_digest());
        } else {
          activity_ = msg::AGENT_READY;
          ++revision_;
          spdlog::info("have the whole scene: {} objects, digest {}, own arm at {}",
                       view_.objects_known(), digest_, fmt::join(view_.own_arm()->positions, " "));
        }
      }
      const bool waited = Clock::now() - t0 > wait;
      if (failure_.empty() && waited && !view_.has_scene()) {
        failure_ =
            fmt::format("no world on domain {} within {} s", common_.domain_id, options_.wait);
      } else if (failure_.empty() && waited && !allocator_seen_) {
        failure_ =
            fmt::format("no allocator on domain {} within {} s", common_.domain_id, options_.wait);
      } else if (failure_.empty() && allocator_seen_ && !allocator_alive_ && !run_finished_ &&
                 Clock::now() - allocator_lost_at_ > wait) {
        failure_ = fmt::format("the allocator has been gone for {} s", options_.wait);
      }
      if (!failure_.empty()) {
        activity_ = msg::AGENT_FAILED;
        if (code == kExitOk) code = kExitFailure;
        ++revision_;
        done = true;
        spdlog::error("{}", failure_);
      } else if (run_finished_) {
        activity_ = msg::AGENT_STOPPING;
        ++revision_;
        done = true;
        spdlog::info("the run is finished: stopping");
      }
      if (revision_ != published || Clock::now() - last_publish > 1s) {
        status = StatusMessage();
        published = revision_;
        last_publish = Clock::now();
      }
    }
    if (status) status_writer_->Write(*status);
    if (done) break;
    // Bids and acknowledgements, outside the lock (obstacle selection takes a while).
    std::optional<std::pair<std::uint64_t, std::vector<std::string>>> round;
    std::optional<msg::AssignmentAck> ack;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_round_ && activity_ == msg::AGENT_READY) round.swap(pending_round_);
      if (ack_pending_) {
        msg::AssignmentAck m;
        m.robot_id(robot_id_);
        m.agent_epoch(identity_.incarnation);
        m.allocation_epoch(allocation_epoch_);
        ack = m;
        ack_pending_ = false;
      }
    }
    if (round) Bid(round->first, round->second, stop);
    if (ack) ack_writer_->Write(*ack);
  }
  status_writer_->WaitForAcknowledgments(1s);
  WriteReport(common_.report_path, Report());
  return code;
}

}  // namespace mrtmp::agents
