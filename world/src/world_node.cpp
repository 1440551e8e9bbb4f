#include "world_node.h"

#include "shards.h"

#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/wire/convert.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/run_status.h"
#include "mrtmp/wire/scene_info.h"
#include "mrtmp/wire/world_state.h"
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
  check(scene.safe_regions.size(), 512, "safe_regions");
  check(scene.tables.size(), 64, "tables");
  check(scene.targets.size(), 1024, "targets");
  for (const auto& r : scene.robots) check(r.initial_joints.size(), 32, "robots[].initial_joints");
  // Ids travel as string<64>, and bodies as "<robot>/<link>".
  const auto check_id = [&](const std::string& id, const std::string& field) {
    if (id.size() > 63) {
      throw ConfigError(scene.source, field, id, "ids may have at most 63 characters on the wire");
    }
  };
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    check_id(scene.objects[i].id, fmt::format("objects[{}].id", i));
  for (std::size_t i = 0; i < scene.fixtures.size(); ++i)
    check_id(scene.fixtures[i].id, fmt::format("fixtures[{}].id", i));
  for (std::size_t i = 0; i < scene.safe_regions.size(); ++i) {
    check_id(scene.safe_regions[i].id + "/999", fmt::format("safe_regions[{}].id", i));
  }
  for (std::size_t i = 0; i < scene.robots.size(); ++i)
    check_id(scene.robots[i].id, fmt::format("robots[{}].id", i));
  std::set<std::string> descriptions;
  for (const auto& r : scene.robots) descriptions.insert(r.description);
  check(descriptions.size(), 16, "robots[].description (distinct)");
}

}  // namespace

WorldNode::WorldNode(const CommonOptions& common, const WorldOptions& options)
    : common_(common),
      options_(options),
      started_at_(NowIso8601()),
      trace_(std::make_unique<TraceWriter>(common.trace_path, "world")) {
  std::vector<std::string> warnings;
  Scene scene = LoadScene(options.scene_file, {}, &warnings);
  for (const auto& w : warnings) spdlog::warn("{}", w);
  CheckWireBounds(scene);
  state_ = std::make_unique<WorldState>(std::move(scene));
  for (const auto& r : state_->robots()) {
    for (const auto& [name, link] : state_->descriptions()[r.description_index].model->links_) {
      if (r.robot.id.size() + 1 + name.size() > 63) {
        throw ConfigError(
            state_->scene().source,
            r.robot.origin.field.empty() ? "robots" : r.robot.origin.field + ".id", r.robot.id,
            fmt::format("'{}/{}' names a body in collision events, and must fit 63 characters",
                        r.robot.id, name));
      }
    }
  }
  SimulationOptions sim_options = options.simulation;
  if (!options.journal.empty()) {
    const auto [records, warning] = Journal::Read(options.journal);
    if (!warning.empty()) spdlog::warn("{}", warning);
    // State records, and the report's grasp and collision records between them.
    const nlohmann::json* last = nullptr;
    std::size_t line = 0;
    for (std::size_t k = 0; k < records.size(); ++k) {
      const std::string kind = records[k].value("kind", "state");
      if (kind == "grasp") {
        grasps_.push_back(records[k]["grasp"]);
      } else if (kind == "collision") {
        ++collision_count_;
        if (collisions_.size() < 100) {
          const auto& c = records[k]["collision"];
          ContactEvent e;
          e.robot_id = c.value("robot", "");
          e.request_id = c.value("request", 0ull);
          e.body_a = c.value("body_a", "");
          e.body_b = c.value("body_b", "");
          e.time = c.value("sim_time", 0.0);
          e.depth = c.value("depth", 0.0);
          collisions_.push_back(e);
        }
      } else {
        last = &records[k];
        line = k + 1;
      }
    }
    if (last) {
      try {
        sim_options.start_time = state_->Restore(*last);
        if (last->contains("ownership")) ownership_.FromJson((*last)["ownership"]);
      } catch (const std::exception& e) {
        throw ConfigError(options.journal, fmt::format("line {}", line), "", e.what());
      }
      for (const auto& o : state_->objects()) last_holder_[o.object.id] = o.held_by;
      int held = 0, safe = 0;
      for (const auto& o : state_->objects()) {
        held += o.status == ObjectStatus::kHeld;
        safe += o.status == ObjectStatus::kInSafeRegion;
      }
      spdlog::warn(
          "resumed from journal {}: world version {}, simulated time {:.2f} s, {} objects held, "
          "{} in safe regions",
          options.journal, state_->version(), sim_options.start_time, held, safe);
    }
    journal_ = std::make_unique<Journal>(options.journal);
  }
  sim_ = std::make_unique<Simulation>(*state_, sim_options);
  if (state_->scene().tables.size() > 1) {
    std::vector<std::string> groups;
    for (const auto& g : sim_->Shards()) groups.push_back(fmt::format("{}", fmt::join(g, "+")));
    spdlog::info("{} work cells in {} Simbody systems: {}", state_->scene().tables.size(),
                 groups.size(), fmt::join(groups, ", "));
  }

  identity_ = {msg::SCHEMA_VERSION, msg::ROLE_WORLD, "world", RandomIncarnation()};
  // Off the network until every reader and writer is made (Participant::Options).
  dds::Participant::Options participant =
      dds::ParticipantOptionsFor(common, "mrtmp-world", dds::SecurityIdentity("world"));
  participant.start_enabled = false;
  participant_ = std::make_unique<dds::Participant>(participant);
  scene_writer_ = std::make_unique<dds::Writer<msg::SceneInfoPubSubType>>(
      *participant_, topic::WORLD_SCENE, identity_);
  {
    const Scene& scene = state_->scene();
    // Under DDS-Security (Fast DDS 2.9) the samples of a second writer of one topic, in a
    // partition of its own, never reached the agents: one writer there, read by all.
    // Each cell's states in its scope, and those of cells simulated together (whose arms
    // can reach into each other's) in the scope of every one of them: an agent that reads
    // its own cell's scope hears everything its arm could touch.
    const bool cells = scene.tables.size() > 1 && !participant_->secure();
    for (std::size_t i = 0; i < state_->objects().size(); ++i) {
      object_writers_.Add(*participant_, topic::WORLD_OBJECT, identity_,
                          cells ? sim_->CellsOfObject(i) : std::vector<std::string>{});
    }
    // Around one table each arm's states go only to the agents whose arms can meet it, in
    // the scope "reach/<robot>" of each: at 32 arms most of what every agent read was arms
    // it can never touch.
    if (scene.tables.size() < 2) {
      for (const auto& near : internal::ArmsThatCanMeet(*state_)) {
        auto& ids = meets_.emplace_back();
        for (std::size_t j : near) ids.push_back(state_->robots()[j].robot.id);
      }
    }
    const bool reach_scopes = scene.tables.size() < 2 && !participant_->secure();
    for (std::size_t i = 0; i < state_->robots().size(); ++i) {
      std::vector<std::string> scopes;
      if (cells) scopes = sim_->CellsOfRobot(i);
      if (reach_scopes) {
        for (const auto& id : meets_[i]) scopes.push_back("reach/" + id);
      }
      robot_writers_.Add(*participant_, topic::ROBOT_STATE, identity_, scopes);
    }
    // What each cell's agents will read, for them to know when they have it all.
    cell_reads_ = CellReads(*state_, *sim_, cells);
  }
  status_writer_ = std::make_unique<dds::Writer<msg::WorldStatusPubSubType>>(
      *participant_, topic::WORLD_STATUS, identity_);
  result_writer_ = std::make_unique<dds::Writer<msg::ExecutionResultPubSubType>>(
      *participant_, topic::EXEC_RESULT, identity_);
  contact_writer_ = std::make_unique<dds::Writer<msg::CollisionEventPubSubType>>(
      *participant_, topic::WORLD_CONTACT, identity_);
  // Commands only from agents, each for its own robot; everything else about a command is
  // the simulation's to judge, and it answers with the reason.
  command_reader_ = std::make_unique<dds::Reader<msg::TrajectoryCommandPubSubType>>(
      *participant_, topic::EXEC_COMMAND, dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
      [this](const msg::TrajectoryCommand& c, const auto&) {
        std::lock_guard<std::mutex> lock(mutex_);
        commands_.push_back(c);
      },
      dds::Reader<msg::TrajectoryCommandPubSubType>::OnGone{},
      wire::CheckOwnRobot<msg::TrajectoryCommand>);

  agent_reader_ = std::make_unique<dds::Reader<msg::AgentStatusPubSubType>>(
      *participant_, topic::AGENT_STATUS, dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_AGENT}},
      [this](const msg::AgentStatus& m, const auto&) {
        const AgentStatusReport s = wire::DecodeAgentStatus(m);
        std::lock_guard<std::mutex> lock(mutex_);
        auto& a = agents_[s.robot_id];
        if (a.epoch != s.epoch) spdlog::info("agent {} is here", s.robot_id);
        // Back after being cut off (or stopped): the result it may have missed meanwhile
        // went to no one; it gets it again.
        if (a.epoch == s.epoch && !a.alive) {
          spdlog::info("agent {} is back", s.robot_id);
          returned_agents_.push_back(s.robot_id);
        }
        a.epoch = s.epoch;
        a.scene_complete = s.scene_complete;
        a.digest = s.scene_digest;
        a.alive = true;
      },
      [this](const msg::AgentStatus& last, bool) {
        std::lock_guard<std::mutex> lock(mutex_);
        spdlog::info("agent {} is gone", last.robot_id().to_string());
        agents_[last.robot_id().to_string()].alive = false;
        lost_agents_.push_back(last.robot_id().to_string());
      },
      wire::CheckOwnRobot<msg::AgentStatus>);
  run_reader_ = std::make_unique<dds::Reader<msg::RunStatusPubSubType>>(
      *participant_, topic::RUN_STATUS,
      dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}},
      [this](const msg::RunStatus& m, const auto&) {
        const RunStatusReport s = wire::DecodeRunStatus(m);
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!allocator_alive_) spdlog::info("the allocator is here");
          allocator_alive_ = true;
          if (s.phase != RunPhase::kFinished) return;
          run_outcome_ = {{"success", s.success}, {"summary", s.summary}};
        }
        finished_.RequestStop();
      },
      [this](const msg::RunStatus&, bool) {
        // A server outlives its clients: keep serving until the allocator is back.
        std::lock_guard<std::mutex> lock(mutex_);
        allocator_alive_ = false;
        if (!finished_.stop_requested()) spdlog::warn("the allocator is gone; waiting for it");
      });
  assignment_reader_ = std::make_unique<dds::Reader<msg::AssignmentSetPubSubType>>(
      *participant_, topic::ALLOC_ASSIGNMENT,
      dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}},
      [this](const msg::AssignmentSet& a, const auto&) {
        std::map<std::string, std::string> picks;
        for (const auto& i : a.items()) {
          if (i.kind() == msg::ASSIGN_PICK_TARGET)
            picks[i.target_id().to_string()] = i.robot_id().to_string();
        }
        std::lock_guard<std::mutex> lock(mutex_);
        ownership_.OnAllocation(a.allocation_epoch(), picks);
      });
  participant_->Enable();
}

WorldNode::~WorldNode() = default;

void WorldNode::PublishScene() {
  const Scene& scene = state_->scene();
  msg::SceneInfo info = wire::EncodeScene(scene);
  info.scene_digest(state_->digest());
  info.world_version(state_->version());
  info.first_version(WorldState::kFirstVersion);
  for (std::size_t k = 0; k < info.tables().size(); ++k) {
    msg::TableInfo& m = info.tables()[k];
    m.object_count(static_cast<std::uint32_t>(cell_reads_[k].objects));
    m.scene_digest(cell_reads_[k].digest);
    m.fixed_digest(cell_reads_[k].fixed_digest);
    for (const auto& c : cell_reads_[k].simulated_with) m.simulated_with().push_back(c);
  }
  // The URDF, SRDF and robot YAML texts, so that an agent on another host needs no copy.
  for (std::size_t i = 0; i < info.robots().size(); ++i) {
    const int index = state_->RobotIndex(info.robots()[i].robot_id().to_string());
    const RobotRecord& r = state_->robots()[index];
    const RobotDescription& d = state_->descriptions()[r.description_index];
    auto& shipped = info.descriptions()[info.robots()[i].description_index()];
    shipped.urdf(d.urdf_text);
    shipped.srdf(d.srdf_text);
    shipped.config(d.config_text);
    if (!meets_.empty()) {
      for (const auto& id : meets_[index]) info.robots()[i].meets().push_back(id);
    }
  }
  if (!scene_writer_->Write(info)) spdlog::error("could not publish the scene");
}

void WorldNode::PublishObject(std::size_t i) {
  const ObjectRecord& r = state_->objects()[i];
  if (!object_writers_.of[i]->Write(wire::EncodeObject(r))) {
    spdlog::error("could not publish object {}", r.object.id);
  }
}

void WorldNode::PublishRobot(std::size_t i) {
  const RobotRecord& r = state_->robots()[i];
  ArmReport a;
  a.robot_id = r.robot.id;
  for (const auto& j : state_->descriptions()[r.description_index].joints) {
    a.joint_names.push_back(j.name);
  }
  a.positions = r.joints;
  a.velocities = r.velocities;
  a.gripper_width = r.gripper_opening;
  a.held_object = r.held_object;
  a.activity = r.activity;
  a.active_request = r.active_request;
  a.world_version = r.version;
  a.sim_time = sim_->time();
  if (!robot_writers_.of[i]->Write(wire::EncodeArm(a))) {
    spdlog::error("could not publish robot {}", r.robot.id);
  }
}

void WorldNode::PublishStatus() {
  WorldClock c;
  c.world_version = state_->version();
  c.sim_time = sim_->time();
  c.time_scale = options_.time_scale;
  c.object_count = static_cast<std::uint32_t>(state_->objects().size());
  for (const auto& s : sim_->Slots()) {
    if (!s.object_id.empty()) c.safe_slots_taken.push_back({s.region_id, s.slot_id, s.object_id});
  }
  status_writer_->Write(wire::EncodeClock(c));
}

void WorldNode::PublishResult(const ExecResult& r) {
  msg::ExecutionResult m = wire::EncodeResult(r);
  ++results_by_status_[ExecStatusName(r.status)];
  if (r.status == ExecStatus::kDone) {
    spdlog::info("{} request {}: done in {:.3f} s{}", r.robot_id, r.request_id, r.execution_time,
                 r.contacts.empty() ? "" : fmt::format(" with {} collisions", r.contacts.size()));
  } else {
    spdlog::warn("{} request {}: {}: {}", r.robot_id, r.request_id, ExecStatusName(r.status),
                 r.reason);
  }
  if (!result_writer_->Write(m)) spdlog::error("could not publish a result for {}", r.robot_id);
  std::lock_guard<std::mutex> lock(mutex_);
  last_result_[r.robot_id] = m;
}

void WorldNode::Journalise(bool commit) {
  if (!journal_ || state_->version() == journaled_version_) return;
  // What a restart must not lose: where every object is (status, holder, slot) and where
  // the arms stood when a command ended. Poses that change while arms and objects move are
  // recorded twice a second at most (a motion under way is not resumed anyway).
  std::string statuses;
  for (const auto& o : state_->objects())
    statuses += o.object.id + ObjectStatusName(o.status) + o.held_by + o.safe_slot + ";";
  const auto now = std::chrono::steady_clock::now();
  if (!commit && statuses == journaled_statuses_ &&
      now - journaled_at_ < std::chrono::milliseconds(500))
    return;
  nlohmann::json record = state_->JournalRecord(sim_->time());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    record["ownership"] = ownership_.ToJson();
  }
  journal_->Append(record);
  journaled_version_ = state_->version();
  journaled_statuses_ = std::move(statuses);
  journaled_at_ = now;
}

void WorldNode::Publish(const SimEvents& events) {
  Journalise(!events.results.empty());  // what goes out is on disk first
  // The states first: an agent that reads a result finds the world it left.
  for (std::size_t i : events.changed_objects) {
    PublishObject(i);
    // Every grasp, for the report: who took which object when (a target taken by two
    // robots would be a double pick).
    const ObjectRecord& o = state_->objects()[i];
    std::string& holder = last_holder_[o.object.id];
    if (!o.held_by.empty() && o.held_by != holder) {
      grasps_.push_back({{"object", o.object.id}, {"robot", o.held_by}, {"sim_s", sim_->time()}});
      if (journal_) journal_->Append({{"kind", "grasp"}, {"grasp", grasps_.back()}});
    }
    holder = o.held_by;
  }
  for (std::size_t i : events.changed_robots) PublishRobot(i);
  for (const auto& r : events.results) PublishResult(r);
  for (const auto& c : events.contacts) {
    trace_->Write("contact", {{"robot", c.robot_id},
                              {"body_a", c.body_a},
                              {"body_b", c.body_b},
                              {"sim_time", c.time},
                              {"depth", c.depth},
                              {"position", {c.p_W.x(), c.p_W.y(), c.p_W.z()}}});
    contact_writer_->Write(wire::EncodeCollision(c));
    ++collision_count_;
    if (collisions_.size() < 100) collisions_.push_back(c);
    if (journal_) {
      journal_->Append({{"kind", "collision"},
                        {"collision",
                         {{"robot", c.robot_id},
                          {"request", c.request_id},
                          {"body_a", c.body_a},
                          {"body_b", c.body_b},
                          {"sim_time", c.time},
                          {"depth", c.depth}}}});
    }
  }
}


void WorldNode::HandleCommands() {
  std::deque<msg::TrajectoryCommand> commands;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    commands.swap(commands_);
  }
  for (const auto& c : commands) {
    std::optional<ExecResult> rejected;
    // A grasp of a target taken away from this robot (it was cut off meanwhile) would be
    // a double pick.
    Check allowed = Ok{};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& g : c.gripper_actions()) {
        if (g.kind() != msg::GRIPPER_CLOSE || !allowed) continue;
        allowed = ownership_.MayGrasp(c.robot_id().to_string(), g.object_id().to_string());
      }
      if (!allowed) ++grasps_refused_;
    }
    if (!allowed) {
      spdlog::warn("{} request {}: refused: {}", c.robot_id().to_string(), c.request_id(),
                   allowed.error());
      PublishResult(ExecResult{c.robot_id().to_string(),
                               c.agent_epoch(),
                               c.request_id(),
                               ExecStatus::kRejected,
                               allowed.error(),
                               0,
                               {},
                               state_->version()});
      continue;
    }
    try {
      rejected = sim_->Submit(wire::DecodeCommand(c));
    } catch (const std::exception& e) {
      // A broken contract inside the simulation must not take the world down.
      rejected = ExecResult{c.robot_id().to_string(),
                            c.agent_epoch(),
                            c.request_id(),
                            ExecStatus::kRejected,
                            fmt::format("internal error: {}", e.what()),
                            0,
                            {},
                            state_->version()};
    }
    if (rejected) {
      PublishResult(*rejected);
    } else {
      spdlog::info("{} request {}: executing {} waypoints, {} gripper actions",
                   c.robot_id().to_string(), c.request_id(), c.waypoints().size(),
                   c.gripper_actions().size());
    }
  }
}

nlohmann::json WorldNode::Report() const {
  nlohmann::json r = ReportHeader(common_, started_at_);
  if (participant_) r["dds"] = DiscoveryReport(*participant_);
  const Scene& scene = state_->scene();
  r["scene"] = {{"name", scene.name},
                {"file", options_.scene_file},
                {"digest", state_->digest()},
                {"objects", scene.objects.size()},
                {"fixtures", scene.fixtures.size()},
                {"targets", scene.targets},
                {"world_version", state_->version()}};
  // What each cell's agents read (SceneInfo's TableInfo).
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : cell_reads_) {
    cells.push_back({{"id", c.cell},
                     {"objects", c.objects},
                     {"digest", c.digest},
                     {"fixed_digest", c.fixed_digest},
                     {"simulated_with", c.simulated_with}});
  }
  r["scene"]["cells"] = std::move(cells);
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& rr : state_->robots()) robots.push_back(rr.robot.id);
  r["robots"] = robots;
  r["published"] = {{topic::WORLD_SCENE, scene_writer_->written()},
                    {topic::WORLD_OBJECT, object_writers_.written()},
                    {topic::ROBOT_STATE, robot_writers_.written()},
                    {topic::WORLD_STATUS, status_writer_->written()},
                    {topic::EXEC_RESULT, result_writer_->written()},
                    {topic::WORLD_CONTACT, contact_writer_->written()}};
  const SimStats st = sim_->stats();
  r["simulation"] = {{"sim_time", sim_->time()},
                     {"time_scale", options_.time_scale},
                     {"integration_steps", st.integration_steps},
                     {"polls", st.polls},
                     {"rebuilds", st.rebuilds},
                     {"physics_wall_seconds", st.physics_seconds},
                     {"systems", sim_->Shards()}};
  nlohmann::json collisions = nlohmann::json::array();
  for (const auto& c : collisions_) {
    collisions.push_back({{"robot", c.robot_id},
                          {"request", c.request_id},
                          {"body_a", c.body_a},
                          {"body_b", c.body_b},
                          {"sim_time", c.time},
                          {"depth", c.depth}});
  }
  r["execution"] = {{"results", results_by_status_},
                    {"collision_events", collision_count_},
                    {"collisions", collisions}};
  nlohmann::json objects = nlohmann::json::object();
  for (const auto& o : state_->objects()) {
    const auto p = o.object.X_WO.translation();
    objects[o.object.id] = {{"status", ObjectStatusName(o.status)},
                            {"position", {p.x(), p.y(), p.z()}},
                            // rad its axis leans from the vertical (either way up): above
                            // 0.2 it is knocked over
                            {"tilt", AxisTiltOf(o.object.X_WO.rotation())},
                            {"held_by", o.held_by},
                            {"safe_slot", o.safe_slot}};
  }
  r["objects"] = objects;
  r["grasps"] = grasps_;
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
                     {topic::RUN_STATUS, SampleCounts(*run_reader_)},
                     {topic::EXEC_COMMAND, SampleCounts(*command_reader_)},
                     {topic::ALLOC_ASSIGNMENT, SampleCounts(*assignment_reader_)}}},
                   {"allocation_epoch", ownership_.epoch()},
                   {"grasps_refused", grasps_refused_}};
  return r;
}

void WorldNode::TraceWorld() {
  if (!trace_->enabled()) return;
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : state_->objects()) {
    objects.push_back({{"id", o.object.id},
                       {"pose", TracePose(o.object.X_WO)},
                       {"status", ObjectStatusName(o.status)},
                       {"held_by", o.held_by}});
  }
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& r : state_->robots()) {
    robots.push_back({{"id", r.robot.id},
                      {"joints", TraceRounded(r.joints)},
                      {"gripper", TraceRound(r.gripper_opening)},
                      {"held", r.held_object}});
  }
  // On the rate's grid: a state every 1/rate s of simulated time, however the steps fall.
  const double period = 1.0 / options_.trace_rate;
  if (traced_sim_time_ < 0 || sim_->time() - traced_sim_time_ > 2 * period) {
    traced_sim_time_ = sim_->time();  // the first, or far behind: the grid starts here
  } else {
    traced_sim_time_ += period;
  }
  trace_->Write("world", {{"sim_time", sim_->time()},
                          {"version", state_->version()},
                          {"objects", std::move(objects)},
                          {"robots", std::move(robots)}});
}

int WorldNode::Run(StopSignal& stop) {
  Journalise(true);
  if (trace_->enabled()) {
    // The scene as loaded (a restarted world writes it again; readers take the first) and
    // the kinematic trees the viewer draws the arms with.
    std::vector<std::unique_ptr<RobotModel>> models;
    std::vector<const RobotModel*> pointers;
    for (const auto& r : state_->robots()) {
      models.push_back(std::make_unique<RobotModel>(state_->descriptions()[r.description_index]));
      pointers.push_back(models.back().get());
    }
    trace_->Write("scene", TraceScene(state_->scene(), pointers));
    TraceWorld();
  }
  PublishScene();
  for (std::size_t i = 0; i < state_->objects().size(); ++i) PublishObject(i);
  for (std::size_t i = 0; i < state_->robots().size(); ++i) PublishRobot(i);
  PublishStatus();
  spdlog::info(
      "serving scene '{}' ({} objects, {} robots, targets {}), digest {}, domain {}, time scale {}",
      state_->scene().name, state_->objects().size(), state_->robots().size(),
      fmt::join(state_->scene().targets, ","), state_->digest(), common_.domain_id,
      options_.time_scale);
  using Clock = std::chrono::steady_clock;
  const double period = 1.0 / options_.publish_rate;
  // Simulated time follows the wall clock from this anchor (time_scale > 0).
  Clock::time_point anchor_wall = Clock::now();
  double anchor_sim = sim_->time();
  Clock::time_point next_status = Clock::now();
  bool warned_slow = false;
  int code = kExitOk;
  while (true) {
    if (stop.stop_requested()) {
      code = 128 + stop.signal_number();
      break;
    }
    if (finished_.stop_requested() && !options_.stay) {
      spdlog::info("the run is finished: stopping");
      break;
    }
    SimEvents events;
    try {
      HandleCommands();
      // The arm of an agent that is gone stops where it is, an obstacle the others plan
      // around (no one would answer for the rest of its motion).
      std::vector<std::string> lost;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        lost.swap(lost_agents_);
      }
      for (const auto& id : lost) {
        if (sim_->Abort(id, "its agent is gone", events))
          spdlog::warn("{}: its agent is gone; the arm stops where it is", id);
      }
      std::vector<msg::ExecutionResult> again;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const auto& id : returned_agents_) {
          auto it = last_result_.find(id);
          if (it != last_result_.end()) again.push_back(it->second);
        }
        returned_agents_.clear();
      }
      for (auto& m : again) result_writer_->Write(m);
      if (options_.time_scale > 0) {
        const double t_next = sim_->time() + period;
        const auto due =
            anchor_wall + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                              (t_next - anchor_sim) / options_.time_scale));
        const auto now = Clock::now();
        bool advance = true;
        if (due > now) {
          // Short waits: commands and heartbeats go on at any time scale.
          if (stop.WaitFor(std::min<Clock::duration>(due - now, std::chrono::milliseconds(20))))
            continue;
          advance = Clock::now() >= due;
        } else if (now - due > std::chrono::milliseconds(500)) {
          // Slower than the time scale: do not try to catch up, follow from here.
          if (!warned_slow)
            spdlog::warn("the simulation runs slower than time scale {}", options_.time_scale);
          warned_slow = true;
          anchor_wall = now;
          anchor_sim = sim_->time();
        }
        if (advance) sim_->AdvanceTo(t_next, events);
      } else if (sim_->Active()) {
        sim_->AdvanceTo(sim_->time() + period, events);
      } else {
        // Nothing moves and time may run as fast as it likes: wait for a command.
        if (stop.WaitFor(std::chrono::milliseconds(5))) continue;
      }
    } catch (const std::exception& e) {
      // A broken contract inside the simulation: stop cleanly, answering every command.
      spdlog::error("the simulation failed: {}", e.what());
      Publish(events);
      code = kExitFailure;
      break;
    }
    Publish(events);
    if (sim_->time() + 1e-9 >= traced_sim_time_ + 1.0 / options_.trace_rate) TraceWorld();
    if (Clock::now() >= next_status || !events.results.empty()) {
      PublishStatus();
      next_status = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(options_.status_period));
    }
  }
  // Every command gets an answer: the running ones abort, the queued ones are refused.
  SimEvents last;
  sim_->AbortAll("the world is stopping", last);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& c : commands_) {
      last.results.push_back({c.robot_id().to_string(),
                              c.agent_epoch(),
                              c.request_id(),
                              ExecStatus::kRejected,
                              "the world is stopping",
                              0,
                              {},
                              state_->version()});
    }
    commands_.clear();
  }
  Publish(last);
  const std::uint64_t version = state_->Bump();
  for (std::size_t i = 0; i < state_->robots().size(); ++i) {
    state_->robot(i).activity = RobotActivity::kStopped;
    state_->robot(i).version = version;
  }
  for (std::size_t i = 0; i < state_->robots().size(); ++i) PublishRobot(i);
  PublishStatus();
  TraceWorld();
  // On disk before the peers leave: Fast DDS 2.9 can abort a process as they do
  // (docs/known_problems.md), and the run's report needs the world's. Written again once
  // the last samples are acknowledged.
  WriteReport(common_.report_path, Report());
  status_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
  result_writer_->WaitForAcknowledgments(std::chrono::seconds(1));
  WriteReport(common_.report_path, Report());
  return code;
}

}  // namespace mrtmp::world
