#include "mrtmp/allocator/run_coordinator.h"

#include <algorithm>
#include <set>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace mrtmp::allocator {

std::string TargetsSummary(const std::map<std::string, TargetProgress>& targets) {
  std::vector<std::string> picked, failed;
  for (const auto& [t, p] : targets) {
    if (p.status == TargetProgress::Status::kPicked)
      picked.push_back(fmt::format("{} by {} ({} re-arranged)", t, p.robot, p.removed.size()));
    if (p.status == TargetProgress::Status::kFailed)
      failed.push_back(fmt::format("{}: {}", t, p.reason));
  }
  return fmt::format(
      "picked {} of {} targets{}{}{}", picked.size(), targets.size(), picked.empty() ? "" : ": ",
      fmt::join(picked, ", "),
      failed.empty() ? std::string() : fmt::format("; failed: {}", fmt::join(failed, "; ")));
}

const char* TargetStatusName(TargetProgress::Status status) {
  switch (status) {
    case TargetProgress::Status::kPending:
      return "pending";
    case TargetProgress::Status::kAssigned:
      return "assigned";
    case TargetProgress::Status::kPicked:
      return "picked";
    case TargetProgress::Status::kFailed:
      return "failed";
  }
  return "unknown";
}

void RunCoordinator::OnScene(const std::vector<std::string>& robots,
                             const std::vector<std::string>& targets,
                             const std::set<std::string>& objects, const std::string& digest,
                             double now) {
  if (phase_ != RunPhase::kWaitingForWorld) return;
  robots_ = robots;
  targets_ = targets;
  objects_ = objects;
  digest_ = digest;
  scene_time_ = now;
  for (const auto& t : targets_) progress_[t] = {};
  phase_ = RunPhase::kWaitingForAgents;
  ++revision_;
  // A work cell without targets has nothing to wait for (AddTargets opens it again).
  if (options_.reopen && targets_.empty()) Finish(true, "no targets");
  // Agents that arrived before the scene may be strangers after all.
  for (auto it = agents_.begin(); it != agents_.end();) {
    if (std::find(robots_.begin(), robots_.end(), it->first) == robots_.end()) {
      strangers_.insert(it->first);
      last_heard_.erase(it->first);
      it = agents_.erase(it);
    } else {
      ++it;
    }
  }
}

void RunCoordinator::OnAgent(const AgentInfo& agent, double now) {
  if (phase_ != RunPhase::kWaitingForWorld &&
      std::find(robots_.begin(), robots_.end(), agent.robot_id) == robots_.end()) {
    if (strangers_.insert(agent.robot_id).second) ++revision_;
    return;
  }
  auto it = agents_.find(agent.robot_id);
  // A new epoch is a new process (restarted within its lease): the old one is gone.
  if (it != agents_.end() && it->second.epoch != agent.epoch) {
    OnAgentLost(agent.robot_id, now);
    it = agents_.find(agent.robot_id);
  }
  // Restored from a journal: an agent that restarted while no allocator was there is not
  // the process that bid, and cannot accept the allocation it was given.
  const auto invited = invited_epochs_.find(agent.robot_id);
  const bool replaced = it == agents_.end() && invited != invited_epochs_.end() &&
                        invited->second != agent.epoch && phase_ == RunPhase::kAllocated &&
                        !accepted_;
  const bool changed = it == agents_.end() || it->second.epoch != agent.epoch ||
                       Ready(it->second) != Ready(agent) ||
                       it->second.last_round != agent.last_round;
  agents_[agent.robot_id] = agent;
  last_heard_[agent.robot_id] = now;
  if (changed) ++revision_;
  if (replaced) Release(agent.robot_id, now);
}

void RunCoordinator::OnAgentLost(const std::string& robot_id, double now) {
  last_heard_.erase(robot_id);
  if (agents_.erase(robot_id) == 0) return;
  Release(robot_id, now);
}

std::vector<std::string> RunCoordinator::ExpireSilentAgents(double now, double timeout) {
  std::vector<std::string> silent;
  // The allocator itself stood still (stopped, starved): the agents' statuses queued
  // meanwhile are not read yet, so their silence says nothing. Start counting again.
  const bool stood_still = last_expiry_check_ >= 0 && now - last_expiry_check_ > timeout;
  last_expiry_check_ = now;
  if (stood_still) {
    for (auto& [robot, heard] : last_heard_) heard = now;
    return silent;
  }
  for (const auto& [robot, heard] : last_heard_) {
    if (now - heard > timeout) silent.push_back(robot);
  }
  for (const auto& robot : silent) OnAgentLost(robot, now);
  return silent;
}

void RunCoordinator::Release(const std::string& robot_id, double now) {
  ++revision_;
  // Its bids stay, tied to its epoch: only live agents of the same epoch count. Its
  // unfinished targets go back to a new round among the agents left.
  bool released = false;
  for (auto& [t, p] : progress_) {
    if (p.status == TargetProgress::Status::kAssigned && p.robot == robot_id) {
      p.status = TargetProgress::Status::kPending;
      released = true;
    }
  }
  const bool allocated_to_it =
      std::find(allocated_to_.begin(), allocated_to_.end(), robot_id) != allocated_to_.end();
  // Only its own targets go back: the live agents keep theirs (they are working on them).
  if (phase_ == RunPhase::kAllocated && (released || (!accepted_ && allocated_to_it))) {
    phase_ = RunPhase::kWaitingForAgents;
    scene_time_ = now - options_.agent_wait;  // start at once with the ready agents
  }
}

Check RunCoordinator::OnProgress(const std::string& robot_id, const std::string& target,
                                 Progress progress, const std::string& reason,
                                 const std::vector<std::string>& removed, int depth, double now) {
  auto it = progress_.find(target);
  if (it == progress_.end()) return Fails(fmt::format("'{}' is not a target", target));
  TargetProgress& p = it->second;
  if (p.robot != robot_id) {
    return Fails(fmt::format("'{}' is allocated to '{}', not to '{}'", target, p.robot, robot_id));
  }
  // Settled already; but a pick is a pick, even of a target that waits for a new round.
  if (p.status == TargetProgress::Status::kPicked || p.status == TargetProgress::Status::kFailed)
    return Ok{};
  rearranged_.insert(removed.begin(), removed.end());
  if (p.status == TargetProgress::Status::kPending && progress != Progress::kPicked) return Ok{};
  p.removed = removed;
  p.depth = depth;
  if (progress == Progress::kPicked) {
    p.status = TargetProgress::Status::kPicked;
  } else if (progress == Progress::kFailed) {
    p.failed_by.insert(robot_id);
    p.failed_after[robot_id] = rearranged_.size();
    p.reason = reason;
    p.status = TargetProgress::Status::kPending;
  }
  ++revision_;
  Advance(now);
  return Ok{};
}

std::vector<std::pair<std::string, std::string>> RunCoordinator::AddTargets(
    const std::vector<std::string>& ids, double now) {
  std::vector<std::pair<std::string, std::string>> refused;
  bool added = false;
  for (const auto& id : ids) {
    if (phase_ == RunPhase::kWaitingForWorld) {
      refused.emplace_back(id, "the world's scene is not known yet");
    } else if (phase_ == RunPhase::kFinished && !options_.reopen) {
      refused.emplace_back(id, "the run has finished");
    } else if (!objects_.count(id)) {
      refused.emplace_back(id, "no object of the scene has this id");
    } else if (progress_.count(id)) {
      refused.emplace_back(
          id, fmt::format("already a target ({})", TargetStatusName(progress_.at(id).status)));
    } else {
      targets_.push_back(id);
      progress_[id] = {};
      added = true;
    }
  }
  if (added) {
    if (phase_ == RunPhase::kFinished) {  // reopened: a round for the new targets at once
      phase_ = RunPhase::kWaitingForAgents;
      scene_time_ = now - options_.agent_wait;
      success_ = false;
      summary_.clear();
    }
    ++revision_;
    Advance(now);
  }
  return refused;
}

void RunCoordinator::Advance(double now) {
  if (phase_ == RunPhase::kFinished || phase_ == RunPhase::kWaitingForWorld) return;
  // A pending target no live agent can still try has failed for good.
  for (auto& [t, p] : progress_) {
    if (p.status != TargetProgress::Status::kPending || p.failed_by.empty()) continue;
    bool someone = false;
    for (const auto& id : ReadyAgents()) someone = someone || !HasFailed(p, id);
    if (!someone) {
      p.status = TargetProgress::Status::kFailed;
      p.reason = fmt::format("every robot that tried failed ({}): {}", fmt::join(p.failed_by, ", "),
                             p.reason);
    }
  }
  bool pending = false, open = false, failed = false;
  for (const auto& [t, p] : progress_) {
    pending = pending || p.status == TargetProgress::Status::kPending;
    open = open || p.status == TargetProgress::Status::kPending ||
           p.status == TargetProgress::Status::kAssigned;
    failed = failed || p.status == TargetProgress::Status::kFailed;
  }
  if (!open && phase_ != RunPhase::kAnnounced) {
    Finish(!failed, TargetsSummary(progress_));
    return;
  }
  // A new round for what waits, once the newest allocation is in force.
  if (pending && phase_ == RunPhase::kAllocated && accepted_) {
    phase_ = RunPhase::kWaitingForAgents;
    scene_time_ = now - options_.agent_wait;
    ++revision_;
  }
}

bool RunCoordinator::HasFailed(const TargetProgress& p, const std::string& robot_id) const {
  if (!p.failed_by.count(robot_id)) return false;
  const auto it = p.failed_after.find(robot_id);
  return it == p.failed_after.end() || rearranged_.size() <= it->second;
}

bool RunCoordinator::Counts(const std::string& robot_id) const {
  auto a = agents_.find(robot_id);
  auto e = invited_epochs_.find(robot_id);
  return a != agents_.end() && e != invited_epochs_.end() && a->second.epoch == e->second;
}

Check RunCoordinator::OnBid(const std::string& robot_id, std::uint64_t round_id,
                            const std::string& target, const Bid& bid) {
  if (phase_ != RunPhase::kAnnounced || round_id != round_id_) {
    return Fails(fmt::format("bid for round {}, the current round is {}", round_id, round_id_));
  }
  if (std::find(invited_.begin(), invited_.end(), robot_id) == invited_.end()) {
    return Fails(fmt::format("robot '{}' was not invited to round {}", robot_id, round_id_));
  }
  if (std::find(round_targets_.begin(), round_targets_.end(), target) == round_targets_.end()) {
    return Fails(fmt::format("'{}' is not a target of round {}", target, round_id_));
  }
  for (const auto& o : bid.obstacles) {
    if (!objects_.count(o)) return Fails(fmt::format("unknown object '{}'", o));
  }
  bids_[{robot_id, target}] = bid;
  ++revision_;
  return Ok{};
}

void RunCoordinator::OnAck(const std::string& robot_id, std::uint64_t epoch,
                           std::uint64_t agent_epoch) {
  // With counters shared between work cells, the agents may answer a later epoch, which
  // another cell's round made: it holds this cell's allocation too (CellRuns merges them).
  const std::uint64_t newest = counters_ ? counters_->epoch : epoch_;
  if (phase_ != RunPhase::kAllocated || epoch < epoch_ || epoch > newest) return;
  auto e = invited_epochs_.find(robot_id);
  const bool invited = e != invited_epochs_.end() && e->second == agent_epoch;
  // A restored allocation was handed out again: the robot's live process accepts it.
  auto live = agents_.find(robot_id);
  const bool restored_live =
      restored_at_ && live != agents_.end() && live->second.epoch == agent_epoch;
  if (!invited && !restored_live) return;  // another process
  if (acked_.insert(robot_id).second) ++revision_;
}

void RunCoordinator::MarkPublished(double now) {
  if (phase_ == RunPhase::kAllocated) allocation_time_ = now;
}

std::optional<RunCoordinator::Allocation> RunCoordinator::TakeAllocation() {
  if (allocation_taken_ || !allocation_) return std::nullopt;
  allocation_taken_ = true;
  return allocation_;
}

std::optional<Announcement> RunCoordinator::Announce(double now) {
  const auto ready = ReadyAgents();
  round_targets_.clear();
  for (const auto& t : targets_) {
    if (progress_[t].status == TargetProgress::Status::kPending) round_targets_.push_back(t);
  }
  round_id_ = counters_ ? ++counters_->round : round_id_ + 1;
  Announcement a{round_id_, round_targets_, ready, {}};
  invited_ = ready;
  invited_epochs_.clear();
  for (const auto& id : ready) invited_epochs_[id] = agents_.at(id).epoch;
  bids_.clear();
  times_ = {now, -1, -1};
  phase_ = RunPhase::kAnnounced;
  ++revision_;
  return a;
}

void RunCoordinator::Allocate(double now) {
  // The agents that bid for every target; the others are left out of this round.
  AllocationProblem problem;
  problem.targets = round_targets_;
  problem.objects = objects_;
  for (const auto& id : invited_) {
    if (!Counts(id)) continue;
    bool all = true;
    for (const auto& t : round_targets_) all = all && bids_.count({id, t});
    if (!all) continue;
    problem.robots.push_back(id);
    for (const auto& t : round_targets_) {
      Bid b = bids_.at({id, t});
      // A robot that reported a target impossible does not get it again, unless the
      // table changed since.
      if (HasFailed(progress_[t], id)) b.feasible = false;
      problem.bids[{id, t}] = b;
    }
  }
  if (problem.robots.empty()) {
    Finish(false, fmt::format("round {}: no agent bid for every target within {} s (invited: {})",
                              round_id_, options_.bid_timeout, fmt::join(invited_, ", ")));
    return;
  }
  if (options_.defer_allocation) {
    pending_problem_ = std::move(problem);
    ++revision_;
    return;
  }
  Install(round_id_, problem.robots, allocator::Allocate(problem, options_.allocation), now);
}

std::optional<std::pair<std::uint64_t, AllocationProblem>> RunCoordinator::TakeProblem() {
  if (!pending_problem_) return std::nullopt;
  auto out = std::make_pair(round_id_, std::move(*pending_problem_));
  pending_problem_.reset();
  computing_ = true;
  return out;
}

void RunCoordinator::Install(std::uint64_t round, const std::vector<std::string>& robots,
                             AllocationResult result, double now) {
  computing_ = false;
  if (round != round_id_ || phase_ != RunPhase::kAnnounced) return;  // the round moved on meanwhile
  if (auto* error = std::get_if<AllocationError>(&result)) {
    Finish(false, fmt::format("round {}: {}", round_id_, error->message));
    return;
  }
  Assignments fresh = std::get<Assignments>(std::move(result));
  // The new round's assignments replace those of its targets; the others stand.
  Assignments merged = fresh;
  if (allocation_) {
    merged.assignments.clear();
    // Earlier assignments that still stand: the target is still its robot's (or picked).
    for (const auto& a : allocation_->assignments.assignments) {
      if (std::find(round_targets_.begin(), round_targets_.end(), a.target) != round_targets_.end())
        continue;
      const TargetProgress& p = progress_[a.target];
      const bool stands = p.robot == a.robot && (p.status == TargetProgress::Status::kAssigned ||
                                                 p.status == TargetProgress::Status::kPicked);
      if (stands) merged.assignments.push_back(a);
    }
    for (const auto& a : fresh.assignments) merged.assignments.push_back(a);
    merged.queues.clear();
    for (const auto& a : merged.assignments) merged.queues[a.robot].push_back(a.target);
  }
  for (const auto& a : fresh.assignments) {
    TargetProgress& p = progress_[a.target];
    // Picked meanwhile (by the robot it was taken from, say): settled, not assigned again.
    if (p.status == TargetProgress::Status::kPicked || p.status == TargetProgress::Status::kFailed)
      continue;
    p.status = TargetProgress::Status::kAssigned;
    p.robot = a.robot;
  }
  for (const auto& t : fresh.unallocatable) {
    TargetProgress& p = progress_[t];
    if (p.status == TargetProgress::Status::kPicked) continue;  // picked meanwhile
    p.status = TargetProgress::Status::kFailed;
    if (p.reason.empty()) p.reason = "no robot can reach it";
  }
  epoch_ = counters_ ? ++counters_->epoch : epoch_ + 1;
  allocation_ = Allocation{round_id_, epoch_, std::move(merged), {}};
  accepted_ = false;
  allocation_taken_ = false;
  allocated_to_ = robots;
  acked_.clear();
  allocation_time_ = now;
  times_.allocated = now;
  phase_ = RunPhase::kAllocated;
  ++revision_;
}

bool RunCoordinator::Ready(const AgentInfo& a) const {
  return a.scene_complete && !digest_.empty() && a.scene_digest == digest_;
}

std::vector<std::string> RunCoordinator::LiveAgents() const {
  std::vector<std::string> out;
  for (const auto& [id, a] : agents_) out.push_back(id);
  return out;
}

std::vector<std::string> RunCoordinator::ReadyAgents() const {
  std::vector<std::string> out;
  for (const auto& [id, a] : agents_) {
    if (Ready(a)) out.push_back(id);
  }
  return out;
}

std::vector<std::pair<std::string, std::uint64_t>> RunCoordinator::TakeUnacknowledged() {
  return std::exchange(unacknowledged_, {});
}

void RunCoordinator::Finish(bool success, std::string summary) {
  phase_ = RunPhase::kFinished;
  success_ = success;
  summary_ = std::move(summary);
  ++revision_;
}

std::optional<Announcement> RunCoordinator::Tick(double now) {
  if (phase_ == RunPhase::kWaitingForAgents) {
    const auto ready = ReadyAgents();
    const bool all = ready.size() == robots_.size();
    const bool waited = now - scene_time_ >= options_.agent_wait;
    if (!all && !waited) return std::nullopt;
    if (ready.empty()) {
      Finish(false, fmt::format("no agent with the scene joined within {} s (robots: {})",
                                options_.agent_wait, fmt::join(robots_, ", ")));
      return std::nullopt;
    }
    return Announce(now);
  }
  if (phase_ == RunPhase::kAnnounced) {
    // Every invited agent still alive has bid for every target, or the time is up and none
    // of them may still bid: a slow one (its status shows it bidding, or not at this round
    // yet) is waited for; one that is done with the round without every bid (lost, say)
    // is left out. With none of them left, a new round among the agents ready now.
    bool complete = true, any = false, bidding = false;
    for (const auto& id : invited_) {
      if (!Counts(id)) continue;
      any = true;
      bool all = true;
      for (const auto& t : round_targets_) all = all && bids_.count({id, t});
      const AgentInfo& a = agents_.at(id);
      bidding = bidding || (!all && (a.bidding || a.last_round < round_id_));
      complete = complete && all;
    }
    if (!any) {
      phase_ = RunPhase::kWaitingForAgents;
      scene_time_ = now - options_.agent_wait;
      ++revision_;
      return std::nullopt;
    }
    if (pending_problem_ || computing_) return std::nullopt;  // being allocated
    if (!complete && (bidding || now - times_.announced < options_.bid_timeout))
      return std::nullopt;
    Allocate(now);
    return std::nullopt;
  }
  if (restored_at_ && now - *restored_at_ >= options_.ack_timeout) {
    // Restored from a journal: a robot whose agent died while no allocator was there
    // (this one never saw it go) gives its targets back.
    restored_at_.reset();
    std::set<std::string> holders;
    for (const auto& [t, p] : progress_) {
      if (p.status == TargetProgress::Status::kAssigned) holders.insert(p.robot);
    }
    for (const auto& id : allocated_to_) {
      if (phase_ == RunPhase::kAllocated && !accepted_ && !acked_.count(id)) holders.insert(id);
    }
    for (const auto& id : holders) {
      if (!agents_.count(id) || (phase_ == RunPhase::kAllocated && !accepted_ && !acked_.count(id)))
        Release(id, now);
    }
  }
  if (phase_ == RunPhase::kAllocated) {
    std::vector<std::string> silent;
    for (const auto& id : allocated_to_) {
      if (!acked_.count(id)) silent.push_back(id);
    }
    if (silent.empty()) {
      if (!accepted_) {
        accepted_ = true;
        times_.accepted = now;
        ++revision_;
      }
      Advance(now);
    } else if (!accepted_ && now - allocation_time_ >= options_.ack_timeout) {
      // Alive but silent about it (starved, busy, or its copy lost): sent again and
      // awaited. An agent that is gone or hung is released (OnAgentLost), not waited for.
      for (const auto& id : silent) unacknowledged_.emplace_back(id, epoch_);
      allocation_taken_ = false;
      allocation_time_ = now;
      ++resent_;
      ++revision_;
    }
  }
  return std::nullopt;
}

nlohmann::json TargetProgressToJson(const TargetProgress& p) {
  return {{"status", TargetStatusName(p.status)},
          {"robot", p.robot},
          {"failed_by", p.failed_by},
          {"failed_after", p.failed_after},
          {"reason", p.reason},
          {"removed", p.removed},
          {"depth", p.depth}};
}

nlohmann::json AssignmentsToJson(const Assignments& a) {
  nlohmann::json items = nlohmann::json::array();
  for (const auto& s : a.assignments) {
    items.push_back({{"target", s.target},
                     {"robot", s.robot},
                     {"order", s.queue_position},
                     {"rearrangements", s.rearrangements},
                     {"utility", s.utility},
                     {"counted", s.counted},
                     {"helpers", s.helpers}});
  }
  return {{"mode", AllocationModeName(a.mode)},
          {"double_counting", DoubleCountingName(a.double_counting)},
          {"target_order", a.target_order},
          {"assignments", items},
          {"queues", a.queues},
          {"unallocatable", a.unallocatable},
          {"combined_utility", a.combined_utility},
          {"makespan", a.makespan},
          {"proven", a.proven},
          {"nodes", a.nodes}};
}

Assignments AssignmentsFromJson(const nlohmann::json& j) {
  Assignments a;
  const std::string mode = j.at("mode");
  a.mode = mode == "optimal"    ? AllocationMode::kOptimal
           : mode == "makespan" ? AllocationMode::kMakespan
                                : AllocationMode::kGreedy;
  // Journals written before the rule was recorded used the set rule.
  a.double_counting = j.value("double_counting", std::string("set")) == "paper"
                          ? DoubleCounting::kPaper
                          : DoubleCounting::kSet;
  a.target_order = j.at("target_order").get<std::vector<std::string>>();
  for (const auto& i : j.at("assignments")) {
    Assignment s;
    s.target = i.at("target");
    s.robot = i.at("robot");
    s.queue_position = i.at("order");
    s.rearrangements = i.at("rearrangements");
    s.utility = i.at("utility");
    s.counted = i.at("counted").get<std::vector<std::string>>();
    s.helpers =
        i.at("helpers").get<std::vector<std::pair<std::string, std::vector<std::string>>>>();
    a.assignments.push_back(std::move(s));
  }
  a.queues = j.at("queues").get<std::map<std::string, std::vector<std::string>>>();
  a.unallocatable = j.at("unallocatable").get<std::vector<std::string>>();
  a.combined_utility = j.at("combined_utility");
  a.makespan = j.at("makespan");
  a.proven = j.at("proven");
  a.nodes = j.at("nodes");
  return a;
}

namespace {

TargetProgress::Status StatusFromName(const std::string& name) {
  for (auto s : {TargetProgress::Status::kPending, TargetProgress::Status::kAssigned,
                 TargetProgress::Status::kPicked, TargetProgress::Status::kFailed}) {
    if (name == TargetStatusName(s)) return s;
  }
  throw std::runtime_error("unknown target status '" + name + "'");
}

}  // namespace

nlohmann::json RunCoordinator::DurableState() const {
  nlohmann::json progress = nlohmann::json::object();
  for (const auto& [t, p] : progress_) {
    progress[t] = TargetProgressToJson(p);
  }
  nlohmann::json j = {{"scene_known", phase_ != RunPhase::kWaitingForWorld},
                      {"robots", robots_},
                      {"targets", targets_},
                      {"objects", objects_},
                      {"rearranged", rearranged_},
                      {"digest", digest_},
                      {"progress", progress},
                      {"round_id", round_id_},
                      {"epoch", epoch_},
                      {"finished", phase_ == RunPhase::kFinished},
                      {"success", success_},
                      {"summary", summary_}};
  if (allocation_) {
    j["allocation"] = {{"round_id", allocation_->round_id},
                       {"epoch", allocation_->epoch},
                       {"assignments", AssignmentsToJson(allocation_->assignments)},
                       {"robots", allocated_to_},
                       {"agent_epochs", invited_epochs_}};
  }
  return j;
}

void RunCoordinator::Restore(const nlohmann::json& j, double now) {
  try {
    if (!j.at("scene_known").get<bool>()) return;  // nothing happened yet
    robots_ = j.at("robots").get<std::vector<std::string>>();
    targets_ = j.at("targets").get<std::vector<std::string>>();
    objects_ = j.at("objects").get<std::set<std::string>>();
    // Journals of builds before failures were tied to the table have neither field.
    rearranged_ = j.value("rearranged", std::set<std::string>{});
    digest_ = j.at("digest");
    round_id_ = j.at("round_id");
    epoch_ = j.at("epoch");
    progress_.clear();
    for (const auto& [t, p] : j.at("progress").items()) {
      TargetProgress& tp = progress_[t];
      tp.status = StatusFromName(p.at("status"));
      tp.robot = p.at("robot");
      tp.failed_by = p.at("failed_by").get<std::set<std::string>>();
      tp.failed_after = p.value("failed_after", std::map<std::string, std::size_t>{});
      tp.reason = p.at("reason");
      tp.removed = p.at("removed").get<std::vector<std::string>>();
      tp.depth = p.at("depth");
    }
    if (j.contains("allocation")) {
      const auto& a = j.at("allocation");
      allocation_ =
          Allocation{a.at("round_id"), a.at("epoch"), AssignmentsFromJson(a.at("assignments")), {}};
      allocated_to_ = a.at("robots").get<std::vector<std::string>>();
      invited_epochs_ = a.at("agent_epochs").get<std::map<std::string, std::uint64_t>>();
    }
    // A finished course keeps its allocation: a work cell's picks stay in what the cells
    // publish together, and its epoch in the count.
    if (j.at("finished").get<bool>()) {
      Finish(j.at("success"), j.at("summary"));
      return;
    }
    scene_time_ = now;
    restored_at_ = now;
    phase_ = RunPhase::kWaitingForAgents;
    if (allocation_) {
      // Handed out again; the agents alive accept it anew (Tick waits for them).
      allocation_taken_ = false;
      accepted_ = false;
      acked_.clear();
      allocation_time_ = now;
      times_ = {now, now, -1};
      phase_ = RunPhase::kAllocated;
    }
    ++revision_;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("malformed allocator state: ") + e.what());
  }
}

}  // namespace mrtmp::allocator
