#include "mrtmp/agents/agent_coordinator.h"

#include <algorithm>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/process.h"

namespace mrtmp::agents {

AgentCoordinator::AgentCoordinator(std::string robot_id, std::uint64_t incarnation, Options options)
    : robot_id_(std::move(robot_id)),
      incarnation_(incarnation),
      options_(options),
      view_(robot_id_),
      claims_(robot_id_, incarnation) {}

void AgentCoordinator::OnScene(SceneNews news, double now) {
  spdlog::info("scene '{}' from the world: {} objects, {} robots", news.statics.name,
               news.object_ids.size(), news.statics.robots.size());
  if (!view_.has_scene()) {
    // The robots whose arms can meet this one: their agents grant its motions.
    scene_at_ = now;
    std::vector<std::string> peers = news.peers;
    if (peers.empty()) {
      for (const auto& r : news.statics.robots) peers.push_back(r.id);
    }
    claims_.Expect(peers);
  }
  cell_ = news.cell;
  view_.SetScene(std::move(news.statics), std::move(news.digest), std::move(news.object_ids),
                 news.objects_expected);
  view_.SetFixedDigest(std::move(news.fixed_digest), news.first_version);
  arms_ = std::move(news.arms);
  if (news.description) description_ = std::move(news.description);
  // Its own, or another arm's it could not keep clear of.
  if (!news.description_error.empty() && failure_.empty())
    failure_ = "the world's description of this robot is unusable: " + news.description_error;
  ++revision_;
}

void AgentCoordinator::OnObject(ObjectView object) {
  world_version_ = std::max(world_version_, object.version);
  view_.UpdateObject(std::move(object));
  ++revision_;
}

void AgentCoordinator::OnArm(const std::string& robot, ArmView arm, double sim_time) {
  ++arm_samples_[robot];
  view_.UpdateArm(robot, std::move(arm));
  view_.set_sim_time(sim_time);
  ++revision_;
}

void AgentCoordinator::OnWorldStatus(std::uint64_t world_version, double sim_time,
                                     std::uint64_t incarnation) {
  ++world_status_samples_;
  world_version_ = std::max(world_version_, world_version);
  view_.set_sim_time(sim_time);
  if (world_seen_ && incarnation != world_incarnation_ && world_alive_) {
    ++world_outages_;
    spdlog::warn(
        "the world restarted before its loss was noticed: a command sent to its "
        "predecessor has no result to wait for");
  } else if (!world_alive_ && world_seen_) {
    spdlog::info("the world is back");
  }
  world_incarnation_ = incarnation;
  world_alive_ = world_seen_ = true;
}

void AgentCoordinator::OnWorldLost(std::uint64_t incarnation) {
  if (run_finished_ || incarnation != world_incarnation_ || !world_alive_) return;
  world_alive_ = false;
  ++world_outages_;
  spdlog::warn("the world is gone; execution pauses until it is back");
}

void AgentCoordinator::On(ObjectRecord r) {
  OnObject({std::move(r.object), r.status, std::move(r.held_by), r.version});
}

void AgentCoordinator::On(ArmReport r) {
  OnArm(r.robot_id,
        {std::move(r.joint_names), std::move(r.positions), r.gripper_width,
         std::move(r.held_object), r.world_version},
        r.sim_time);
}

void AgentCoordinator::On(const WorldClock& s, std::uint64_t world_incarnation) {
  OnWorldStatus(s.world_version, s.sim_time, world_incarnation);
}

void AgentCoordinator::On(const RunStatusReport& s) {
  OnRunStatus(s.phase == RunPhase::kFinished, s.success, s.summary);
}

void AgentCoordinator::On(ExecResult r) {
  if (r.robot_id != robot_id_ || r.epoch != incarnation_) return;
  const std::uint64_t request = r.request_id;
  results_[request] = std::move(r);
}

void AgentCoordinator::OnRunStatus(bool finished, bool success, const std::string& summary) {
  if (!allocator_alive_) spdlog::info("the allocator is here");
  allocator_seen_ = allocator_alive_ = true;
  if (finished && !run_finished_) {
    run_finished_ = true;
    run_outcome_ = {{"success", success}, {"summary", summary}};
    ++revision_;
  }
}

void AgentCoordinator::OnAllocatorLost(double now) {
  if (run_finished_) return;
  allocator_alive_ = false;
  allocator_lost_at_ = now;
  spdlog::warn("the allocator is gone; waiting {} s for it to come back", options_.wait);
}

void AgentCoordinator::NoteAllocator(std::uint64_t incarnation) {
  // A restarted allocator counts its rounds and epochs from 1 again.
  if (incarnation == allocator_incarnation_) return;
  if (allocator_incarnation_ != 0) spdlog::info("a new allocator: its rounds start again");
  allocator_incarnation_ = incarnation;
  last_round_ = 0;
  allocation_epoch_ = 0;
  book_.ForgetEpochs();
}

void AgentCoordinator::OnAnnouncement(std::uint64_t incarnation, std::uint64_t round,
                                      const std::vector<std::string>& targets,
                                      const std::vector<std::string>& robots) {
  NoteAllocator(incarnation);
  announcements_.push_back({{"round", round}, {"targets", targets}, {"robots", robots}});
  if (std::find(robots.begin(), robots.end(), robot_id_) == robots.end()) {
    spdlog::info("round {} does not include this robot", round);
    return;
  }
  spdlog::info("round {}: targets {}", round, fmt::join(targets, ","));
  // The allocator has waited for the agents of this robot's work cell; one of the cell it
  // does not invite and whose agent was never heard cannot be moving: not waited for
  // (heard later, it is again; it waits for this agent's grants before its arm moves
  // either way). Robots of other cells are not in this cell's rounds: they keep the wait.
  const Scene& scene = view_.statics();
  const SceneRobot* self = scene.FindRobot(robot_id_);
  for (const auto& r : claims_.Unheard()) {
    if (std::find(robots.begin(), robots.end(), r) != robots.end()) continue;
    const SceneRobot* other = scene.FindRobot(r);
    if (!self || !other || scene.CellOf(*other) != scene.CellOf(*self)) continue;
    spdlog::info("robot {} is not in round {} and its agent was never heard: not waited for",
                 r, round);
    claims_.Forget(r);
  }
  if (round > last_round_) pending_round_ = {round, targets};
  last_round_ = std::max(last_round_, round);
  ++revision_;
}

void AgentCoordinator::OnAssignment(std::uint64_t incarnation, const AssignmentSet& a) {
  NoteAllocator(incarnation);
  // The allocation in force once more: sent again because its acknowledgement did not
  // come in time (RunCoordinator::Options::ack_timeout); acknowledged again.
  if (a.epoch == allocation_epoch_ && allocation_epoch_ > 0) ack_pending_ = true;
  if (a.epoch <= allocation_epoch_) return;
  allocation_epoch_ = a.epoch;
  std::vector<const AssignmentItem*> mine;
  for (const auto& i : a.items)
    if (i.robot == robot_id_) mine.push_back(&i);
  std::stable_sort(mine.begin(), mine.end(),
                   [](const auto* x, const auto* y) { return x->order < y->order; });
  nlohmann::json items = nlohmann::json::array();
  std::vector<AllocatedTask> share;
  queue_.clear();
  for (const AssignmentItem* i : mine) {
    items.push_back({{"target", i->target},
                     {"order", i->order},
                     {"utility", i->utility},
                     {"objects", i->objects}});
    AllocatedTask allocated;
    allocated.epoch = i->epoch;
    Task& t = allocated.task;
    t.target = i->target;
    if (i->kind == AssignmentItem::Kind::kClear) {
      t.kind = Task::Kind::kClear;
      t.objects = i->objects;
    } else {
      // The queue holds the targets this robot picks; the blockers other robots clear
      // for it are left to them.
      queue_.push_back(i->target);
      for (const auto& j : a.items) {
        if (j.robot != robot_id_ && j.target == i->target && j.kind == AssignmentItem::Kind::kClear)
          t.leave.insert(j.objects.begin(), j.objects.end());
      }
    }
    share.push_back(std::move(allocated));
  }
  book_.Assign(std::move(share));
  assignment_ = {{"round", a.round}, {"epoch", a.epoch}, {"mode", a.mode}, {"items", items}};
  spdlog::info("allocation {}: {}", a.epoch,
               queue_.empty() ? std::string("nothing for this robot")
                              : fmt::format("targets {}", fmt::join(queue_, ", ")));
  ack_pending_ = true;
  ++revision_;
}

void AgentCoordinator::OnPeerStatus(const std::string& robot, double now) {
  if (robot != robot_id_) heartbeats_[robot] = now;
}

void AgentCoordinator::Fail(const std::string& why, int code) {
  if (failure_.empty()) failure_ = why;
  if (exit_code_ == kExitOk) exit_code_ = code;
  activity_ = AgentActivity::kFailed;
  ++revision_;
}

AgentCoordinator::Step AgentCoordinator::Tick(double now) {
  Step step;
  if (started_at_ < 0) started_at_ = now;
  if (view_.has_scene() && !view_.own_robot_in_scene() && failure_.empty()) {
    std::vector<std::string> ids;
    for (const auto& r : view_.statics().robots) ids.push_back(r.id);
    Fail(fmt::format("scene '{}' has no robot '{}' (robots: {})", view_.statics().name,
                     robot_id_, fmt::join(ids, ", ")),
         kExitUsage);
  }
  if (activity_ == AgentActivity::kWaiting && view_.complete() && failure_.empty()) {
    if (const WorldView::SceneCheck check = view_.CheckScene(); !check.failure.empty()) {
      failure_ = check.failure;
    } else {
      digest_ = view_.world_digest();  // the scene agrees with it
      activity_ = AgentActivity::kReady;
      ++revision_;
      spdlog::info("have the whole scene: {} objects{}, digest {}{}, own arm at {}",
                   view_.objects_known(), cell_.empty() ? std::string() : " of work cell " + cell_,
                   digest_,
                   check.without_poses
                       ? fmt::format(" ({} objects changed since the start: checked without poses)",
                                     view_.objects_changed())
                       : std::string(),
                   fmt::join(view_.own_arm()->positions, " "));
    }
  }
  // An agent alive to DDS whose heartbeat stopped (hung) is not waited for.
  for (const auto& [robot, at] : heartbeats_) {
    const bool silent = now - at > options_.silent_after;
    if (silent == static_cast<bool>(silent_peers_.count(robot))) continue;
    if (silent) {
      silent_peers_.insert(robot);
      spdlog::warn("agent {} has been silent for {} s: its grants are not waited for", robot,
                   options_.silent_after);
    } else {
      silent_peers_.erase(robot);
      spdlog::info("agent {} is back: its grants are waited for again", robot);
    }
    claims_.SetSilent(robot, silent);
  }
  if (!expected_checked_ && scene_at_ && now - *scene_at_ > options_.wait) {
    // A robot of the cell whose agent never came cannot be moving: not waited for.
    expected_checked_ = true;
    for (const auto& r : claims_.Unheard()) {
      spdlog::warn("no motion claims from robot {} within {} s: not waited for", r,
                   options_.wait);
      claims_.Forget(r);
    }
  }
  const bool waited = now - started_at_ > options_.wait;
  if (failure_.empty() && waited && !view_.has_scene()) {
    failure_ = fmt::format("no world{} within {} s", options_.where, options_.wait);
  } else if (failure_.empty() && !allocator_seen_ && scene_at_ &&
             now - *scene_at_ > options_.wait) {
    // Counted from the scene: the agent's participant, which hears the allocator, is made
    // once the scene came.
    failure_ = fmt::format("no allocator{} within {} s", options_.where, options_.wait);
  } else if (failure_.empty() && allocator_seen_ && !allocator_alive_ && !run_finished_ &&
             now - allocator_lost_at_ > options_.wait) {
    failure_ = fmt::format("the allocator has been gone for {} s", options_.wait);
  }
  if (!failure_.empty()) {
    if (!failure_logged_) spdlog::error("{}", failure_);
    failure_logged_ = true;
    activity_ = AgentActivity::kFailed;
    if (exit_code_ == kExitOk) exit_code_ = kExitFailure;
    ++revision_;
    step.done = true;
  } else if (run_finished_) {
    activity_ = AgentActivity::kStopping;
    ++revision_;
    step.done = true;
    spdlog::info("the run is finished: stopping");
  }
  step.exit_code = exit_code_;
  if (!step.done && pending_round_ && !digest_.empty() && activity_ != AgentActivity::kBidding) {
    step.bid.swap(pending_round_);
    BiddingStarted();  // no status between the round's news and its bids says otherwise
  }
  if (revision_ != status_revision_ || !last_status_at_ || now - *last_status_at_ > 1.0) {
    step.publish_status = true;
    status_revision_ = revision_;
    last_status_at_ = now;
  }
  if (step.done) return step;
  if (ack_pending_) {
    step.ack = allocation_epoch_;
    ack_pending_ = false;
  }
  return step;
}

Scene AgentCoordinator::TableScene() const {
  Scene scene = view_.AssembledScene();
  std::erase_if(scene.objects, [&](const SceneObject& o) {
    const ObjectView* v = view_.FindObject(o.id);
    return v && v->status != ObjectStatus::kOnTable;
  });
  return scene;
}

void AgentCoordinator::BiddingStarted() {
  if (activity_ == AgentActivity::kBidding) return;
  bidding_over_ = activity_;
  activity_ = AgentActivity::kBidding;
  ++revision_;
}

void AgentCoordinator::BiddingEnded() {
  if (activity_ == AgentActivity::kBidding) activity_ = bidding_over_;
  ++revision_;
}

bool AgentCoordinator::Superseded(std::uint64_t round) const {
  return pending_round_ && pending_round_->first > round;
}

void AgentCoordinator::RecordBid(nlohmann::json bid) { bids_.push_back(std::move(bid)); }

std::optional<AllocatedTask> AgentCoordinator::StartNext() {
  if (Over() || activity_ == AgentActivity::kWaiting || activity_ == AgentActivity::kStarting)
    return std::nullopt;
  const AllocatedTask* t = book_.Next();
  if (!t) return std::nullopt;
  current_ = *t;
  activity_ = AgentActivity::kPlanning;
  ++revision_;
  return current_;
}

bool AgentCoordinator::Revoked() const { return current_ && !book_.Holds(current_->task); }

void AgentCoordinator::Finish(const AllocatedTask& task, bool success) {
  book_.Finish(task, success);
}

void AgentCoordinator::EndCurrent() {
  current_.reset();
  if (activity_ != AgentActivity::kFailed) activity_ = AgentActivity::kReady;
  ++revision_;
}

void AgentCoordinator::SetActivity(AgentActivity activity) {
  if (activity_ == AgentActivity::kFailed) return;
  activity_ = activity;
  ++revision_;
}

WorldSnapshot AgentCoordinator::Snapshot(const RobotModel& model) const {
  WorldSnapshot w;
  w.scene = view_.AssembledScene();
  for (const auto& o : w.scene.objects) {
    if (const ObjectView* v = view_.FindObject(o.id)) w.status[o.id] = v->status;
  }
  for (const auto& [id, arm] : view_.arms()) {
    const auto other = arms_.find(id);
    const RobotDescription& d = other == arms_.end() ? model.description() : other->second;
    Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.joints.size()));
    for (std::size_t i = 0; i < arm.joint_names.size() && i < arm.positions.size(); ++i) {
      const int j = d.JointIndex(arm.joint_names[i]);
      if (j >= 0) q[j] = arm.positions[i];
    }
    w.arms[id] = q;
    if (id == robot_id_) w.held = arm.held_object;
  }
  w.world_version = world_version_;
  w.sim_time = view_.sim_time();
  return w;
}

AgentStatusFields AgentCoordinator::Status() const {
  AgentStatusFields s;
  // A round seen and not bid for yet counts as bidding: the allocator waits for an agent
  // that may still bid (RunCoordinator::Options::bid_timeout).
  s.activity = pending_round_ && !Over() ? AgentActivity::kBidding : activity_;
  s.scene_complete = !digest_.empty() && digest_ == view_.world_digest();
  s.scene_digest = digest_;
  s.world_version = world_version_;
  s.objects_known = view_.objects_known();
  s.last_round = last_round_;
  if (current_) s.current_target = current_->task.target;
  return s;
}

nlohmann::json AgentCoordinator::Report() const {
  nlohmann::json r;
  r["activity"] = AgentActivityName(activity_);
  if (!failure_.empty()) r["failure"] = failure_;
  nlohmann::json scene = {{"received", view_.has_scene()},
                          {"name", view_.statics().name},
                          {"cell", cell_},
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
      {"arm_samples", arm_samples_},
      {"allocator_seen", allocator_seen_},
      {"announcements", announcements_},
      {"bids", bids_},
      {"assignment", assignment_},
      {"queue", queue_},
      {"run_outcome", run_outcome_}};
  return r;
}

std::optional<AgentReads> ReadsFor(const ServedScene& scene, const std::string& robot,
                                   bool secure) {
  const Scene& statics = scene.statics;
  const SceneRobot* own = statics.FindRobot(robot);
  if (!own) return std::nullopt;
  AgentReads reads;
  if (statics.tables.size() < 2) {
    if (auto m = scene.meets.find(robot); m != scene.meets.end()) {
      reads.claims = m->second;
      if (!secure) reads.arms = {"world/reach/" + robot};
    }
    return reads;
  }
  reads.cell = statics.CellOf(*own);
  std::set<std::string> near = {reads.cell};
  for (const auto& c : scene.cells) {
    if (c.id == reads.cell) near.insert(c.simulated_with.begin(), c.simulated_with.end());
  }
  for (const auto& r : statics.robots) {
    if (near.count(statics.CellOf(r))) reads.claims.push_back(r.id);
  }
  if (!secure) reads.states = reads.arms = {"world/" + reads.cell};
  return reads;
}

std::optional<std::string> ReadsChange(const AgentReads& was, const AgentReads& now,
                                       const std::string& robot) {
  // The cell's name alone reads nothing else.
  if (now.states == was.states && now.arms == was.arms && now.claims == was.claims)
    return std::nullopt;
  return fmt::format(
      "the world's new scene changes what robot {} reads (work cell '{}', was '{}'; claims of "
      "{}, were {}): restart the agent",
      robot, now.cell, was.cell, fmt::join(now.claims, ","), fmt::join(was.claims, ","));
}

SceneNews NewsFor(ServedScene scene, const std::string& robot,
                  const std::optional<AgentReads>& reads) {
  SceneNews news;
  news.objects_expected = scene.object_ids.size();
  news.digest = std::move(scene.digest);
  news.fixed_digest = std::move(scene.fixed_digest);
  if (reads) {
    news.cell = reads->cell;
    news.peers = reads->claims;
    const std::string& cell = scene.statics.CellOf(*scene.statics.FindRobot(robot));
    for (auto& c : scene.cells) {
      if (c.id != cell) continue;
      news.digest = std::move(c.digest);
      news.fixed_digest = std::move(c.fixed_digest);
      news.objects_expected = c.objects;
    }
  }
  // A description as the world ships it: its URDF, SRDF and robot YAML.
  const auto parse = [](const ServedScene::Description& d) {
    RobotDescription out = ParseRobotDescription(d.urdf, d.uri);
    AddSemantics(out, d.srdf, SrdfPath(d.uri), d.config, RobotConfigPath(d.uri));
    return out;
  };
  const auto own = scene.descriptions.find(robot);
  if (own != scene.descriptions.end()) {
    try {
      RobotDescription self = parse(own->second);
      self.Config();  // the tool frame, the gripper and the limits: an arm cannot plan without
      news.description = std::move(self);
    } catch (const ConfigError& e) {
      news.description_error = e.what();
    }
  }
  // The other arms' shapes where they are not this robot's own (a mixed team), each
  // distinct description parsed once.
  std::map<std::string, RobotDescription> parsed;
  for (const auto& [id, d] : scene.descriptions) {
    if (id == robot || (own != scene.descriptions.end() && d.uri == own->second.uri)) continue;
    auto it = parsed.find(d.uri);
    if (it == parsed.end()) {
      try {
        it = parsed.emplace(d.uri, parse(d)).first;
      } catch (const ConfigError& e) {
        if (news.description_error.empty())
          news.description_error =
              fmt::format("robot {}'s, an arm to keep clear of: {}", id, e.what());
        continue;
      }
    }
    news.arms.emplace(id, it->second);
  }
  news.statics = std::move(scene.statics);
  news.object_ids = std::move(scene.object_ids);
  news.first_version = scene.first_version;
  return news;
}

}  // namespace mrtmp::agents
