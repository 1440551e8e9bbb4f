#include "world_node.h"

#include <set>

#include <fmt/format.h>

#include "mrtmp/common/msg_convert.h"
#include "mrtmp/common/report.h"
#include "mrtmp/msg/topics.h"

namespace mrtmp::world {

namespace {

// The wire format's bounds (see idl/world.idl); a scene beyond them cannot be served.
void CheckWireBounds(const Scene& scene) {
  const auto check = [&](std::size_t n, std::size_t max, const char* what) {
    if (n > max) {
      throw ConfigError(scene.source, what, std::to_string(n),
                        fmt::format("at most {} fit the wire format", max));
    }
  };
  check(scene.objects.size(), 4096, "objects");
  check(scene.fixtures.size(), 1024, "fixtures");
  check(scene.robots.size(), 256, "robots");
  check(scene.safe_regions.size(), 64, "safe_regions");
  check(scene.targets.size(), 1024, "targets");
  for (const auto& r : scene.robots) check(r.initial_joints.size(), 32, "robots[].initial_joints");
  std::set<std::string> descriptions;
  for (const auto& r : scene.robots) descriptions.insert(r.description);
  check(descriptions.size(), 16, "robots[].description (distinct)");
}

msg::ObjectStatus ToMsg(ObjectStatus s) {
  switch (s) {
    case ObjectStatus::kOnTable:
      return msg::OBJECT_ON_TABLE;
    case ObjectStatus::kHeld:
      return msg::OBJECT_HELD;
    case ObjectStatus::kInSafeRegion:
      return msg::OBJECT_IN_SAFE_REGION;
    case ObjectStatus::kFallen:
      return msg::OBJECT_FALLEN;
  }
  return msg::OBJECT_FALLEN;
}

}  // namespace

WorldNode::WorldNode(const CommonOptions& common, const WorldOptions& options)
    : common_(common), options_(options), started_at_(NowIso8601()) {
  std::vector<std::string> warnings;
  Scene scene = LoadScene(options.scene_file, {}, &warnings);
  for (const auto& w : warnings) spdlog::warn("{}", w);
  CheckWireBounds(scene);
  state_ = std::make_unique<WorldState>(std::move(scene));

  identity_ = {msg::SCHEMA_VERSION, msg::ROLE_WORLD, "world", RandomIncarnation()};
  participant_ =
      std::make_unique<dds::Participant>(dds::ParticipantOptionsFor(common, "mrtmp-world"));
  scene_writer_ = std::make_unique<dds::Writer<msg::SceneInfoPubSubType>>(
      *participant_, topic::WORLD_SCENE, identity_);
  object_writer_ = std::make_unique<dds::Writer<msg::ObjectStatePubSubType>>(
      *participant_, topic::WORLD_OBJECT, identity_);
  robot_writer_ = std::make_unique<dds::Writer<msg::RobotStatePubSubType>>(
      *participant_, topic::ROBOT_STATE, identity_);
  status_writer_ = std::make_unique<dds::Writer<msg::WorldStatusPubSubType>>(
      *participant_, topic::WORLD_STATUS, identity_);

  agent_reader_ = std::make_unique<dds::Reader<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
      [this](const msg::AgentStatus& s, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        auto& a = agents_[s.robot_id().to_string()];
        if (a.epoch != s.agent_epoch()) spdlog::info("agent {} is here", s.robot_id().to_string());
        a.epoch = s.agent_epoch();
        a.scene_complete = s.scene_complete();
        a.digest = s.scene_digest().to_string();
        a.alive = true;
      },
      [this](const msg::AgentStatus& last, bool) {
        std::lock_guard<std::mutex> lock(mutex_);
        spdlog::info("agent {} is gone", last.robot_id().to_string());
        agents_[last.robot_id().to_string()].alive = false;
      },
      convert::CheckOwnRobot<msg::AgentStatus>);
  run_reader_ = std::make_unique<dds::Reader<msg::RunStatusPubSubType>>(
      *participant_, topic::RUN_STATUS,
      dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}},
      [this](const msg::RunStatus& s, const auto&) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!allocator_alive_) spdlog::info("the allocator is here");
          allocator_alive_ = true;
          if (s.state() != msg::RUN_FINISHED) return;
          run_outcome_ = {{"success", s.success()}, {"summary", s.summary()}};
        }
        finished_.RequestStop();
      },
      [this](const msg::RunStatus&, bool) {
        // A server outlives its clients: keep serving until the allocator is back.
        std::lock_guard<std::mutex> lock(mutex_);
        allocator_alive_ = false;
        if (!finished_.stop_requested()) spdlog::warn("the allocator is gone; waiting for it");
      });
}

WorldNode::~WorldNode() = default;

void WorldNode::PublishScene() {
  const Scene& scene = state_->scene();
  msg::SceneInfo info;
  info.scene_name(scene.name);
  info.scene_digest(state_->digest());
  info.world_version(state_->version());
  convert::PoseToMsg(scene.table.X_WT, info.table().pose());
  info.table().size_x(scene.table.size_x);
  info.table().size_y(scene.table.size_y);
  info.table().thickness(scene.table.thickness);
  for (const auto& d : state_->descriptions()) {
    msg::RobotDescription m;
    m.uri(d.source);
    m.urdf(d.urdf_text);
    info.descriptions().push_back(std::move(m));
  }
  for (const auto& r : state_->robots()) {
    msg::RobotSpec m;
    m.robot_id(r.robot.id);
    convert::PoseToMsg(r.robot.X_WB, m.base_pose());
    m.description_index(static_cast<uint16_t>(r.description_index));
    // The reference as the scene writes it, so that agents rebuild the same scene.
    info.descriptions()[r.description_index].uri(r.robot.description);
    m.initial_joints(r.robot.initial_joints);
    info.robots().push_back(std::move(m));
  }
  for (const auto& s : scene.safe_regions) {
    msg::SafeRegionInfo m;
    m.region_id(s.id);
    convert::PoseToMsg(s.X_WS, m.pose());
    m.size_x(s.size_x);
    m.size_y(s.size_y);
    info.safe_regions().push_back(std::move(m));
  }
  for (const auto& f : scene.fixtures) {
    msg::FixtureInfo m;
    m.fixture_id(f.id);
    convert::ShapeToMsg(f.shape, m.shape());
    convert::PoseToMsg(f.X_WF, m.pose());
    info.fixtures().push_back(std::move(m));
  }
  for (const auto& o : scene.objects) info.object_ids().push_back(o.id);
  for (const auto& t : scene.targets) info.target_ids().push_back(t);
  if (!scene_writer_->Write(info)) spdlog::error("could not publish the scene");
}

void WorldNode::PublishObjects() {
  for (const auto& r : state_->objects()) {
    msg::ObjectState m;
    m.object_id(r.object.id);
    convert::ShapeToMsg(r.object.shape, m.shape());
    m.mass(r.object.mass);
    convert::PoseToMsg(r.object.X_WO, m.pose());
    m.status(ToMsg(r.status));
    m.held_by(r.held_by);
    m.safe_slot(r.safe_slot);
    m.is_target(r.is_target);
    m.world_version(r.version);
    if (!object_writer_->Write(m)) spdlog::error("could not publish object {}", r.object.id);
  }
}

void WorldNode::PublishRobots() {
  for (const auto& r : state_->robots()) {
    const RobotDescription& d = state_->descriptions()[r.description_index];
    msg::RobotState m;
    m.robot_id(r.robot.id);
    for (const auto& j : d.joints) m.joint_names().push_back(j.name);
    m.positions(r.joints);
    m.velocities(std::vector<double>(r.joints.size(), 0.0));
    m.gripper_width(r.gripper_opening);
    m.held_object(r.held_object);
    m.activity(msg::ROBOT_IDLE);
    m.active_request(0);
    m.world_version(r.version);
    m.sim_time(0);
    if (!robot_writer_->Write(m)) spdlog::error("could not publish robot {}", r.robot.id);
  }
}

void WorldNode::PublishStatus() {
  msg::WorldStatus m;
  m.world_version(state_->version());
  m.sim_time(0);
  m.time_scale(0);
  m.object_count(static_cast<uint32_t>(state_->objects().size()));
  for (const auto& r : state_->objects()) {
    if (r.status != ObjectStatus::kInSafeRegion) continue;
    msg::SafeSlotUse u;
    u.region_id(r.safe_slot);
    u.slot_id(r.safe_slot);
    u.object_id(r.object.id);
    m.safe_slots_taken().push_back(std::move(u));
  }
  status_writer_->Write(m);
}

nlohmann::json WorldNode::Report() const {
  nlohmann::json r = ReportHeader(common_, started_at_);
  const Scene& scene = state_->scene();
  r["scene"] = {{"name", scene.name},
                {"file", options_.scene_file},
                {"digest", state_->digest()},
                {"objects", scene.objects.size()},
                {"fixtures", scene.fixtures.size()},
                {"targets", scene.targets},
                {"world_version", state_->version()}};
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& rr : state_->robots()) robots.push_back(rr.robot.id);
  r["robots"] = robots;
  r["published"] = {{topic::WORLD_SCENE, scene_writer_->written()},
                    {topic::WORLD_OBJECT, object_writer_->written()},
                    {topic::ROBOT_STATE, robot_writer_->written()},
                    {topic::WORLD_STATUS, status_writer_->written()}};
  std::lock_guard<std::mutex> lock(mutex_);
  nlohmann::json agents = nlohmann::json::object();
  for (const auto& [id, a] : agents_) {
    agents[id] = {{"epoch", a.epoch},
                  {"scene_complete", a.scene_complete},
                  {"scene_digest", a.digest},
                  {"alive", a.alive}};
  }
  r["received"] = {{"agents", agents},
                   {"run_outcome", run_outcome_},
                   {"samples",
                    {{topic::AGENT_STATUS, SampleCounts(*agent_reader_)},
                     {topic::RUN_STATUS, SampleCounts(*run_reader_)}}}};
  return r;
}

int WorldNode::Run(StopSignal& stop) {
  PublishScene();
  PublishObjects();
  PublishRobots();
  PublishStatus();
  spdlog::info("serving scene '{}' ({} objects, {} robots, targets {}), digest {}, domain {}",
               state_->scene().name, state_->objects().size(), state_->robots().size(),
               fmt::join(state_->scene().targets, ","), state_->digest(), common_.domain_id);
  int code = kExitOk;
  while (true) {
    if (stop.WaitFor(std::chrono::duration<double>(options_.status_period))) {
      code = 128 + stop.signal_number();
      break;
    }
    if (finished_.stop_requested() && !options_.stay) {
      spdlog::info("the run is finished: stopping");
      break;
    }
    PublishStatus();
  }
  status_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
  WriteReport(common_.report_path, Report());
  return code;
}

}  // namespace mrtmp::world
