#include "mrtmp/allocator/cell_runs.h"

#include <algorithm>

#include <fmt/format.h>

namespace mrtmp::allocator {

CellRuns::CellRuns(RunCoordinator::Options options) : options_(options) {
  // One coordinator until the scene shows several cells: it keeps the agents heard before.
  Add("");
}

std::unique_ptr<RunCoordinator> CellRuns::Make(const std::string& name) const {
  RunCoordinator::Options o = options_;
  // A cell done while others still work may get targets again; alone, its end is the run's.
  o.reopen = !name.empty();
  return std::make_unique<RunCoordinator>(o);
}

RunCoordinator& CellRuns::Add(const std::string& name) {
  auto& c = cells_[name];
  c = Make(name);
  c->ShareCounters(&counters_);
  return *c;
}

RunCoordinator* CellRuns::InCell(const std::map<std::string, std::string>& cell_of,
                                 const std::string& id) {
  if (single()) return cells_.begin()->second.get();
  const auto cell = cell_of.find(id);
  if (cell == cell_of.end()) return nullptr;
  const auto c = cells_.find(cell->second);
  return c == cells_.end() ? nullptr : c->second.get();
}

void CellRuns::OnScene(const std::vector<std::string>& robots,
                       const std::vector<std::string>& targets,
                       const std::set<std::string>& objects, const std::string& digest, double now,
                       WorkCells cells) {
  if (!single()) return;  // known already (restored from a journal)
  RunCoordinator& only = *cells_.begin()->second;
  // Without the objects' cells (a world of a build before them) there is nothing to split.
  if (cells.robots.empty() || cells.objects.empty() || only.phase() != RunPhase::kWaitingForWorld) {
    only.OnScene(robots, targets, objects, digest, now);
    return;
  }
  std::map<std::string, std::vector<std::string>> cell_robots, cell_targets;
  for (const auto& r : robots) {
    const auto c = cells.robots.find(r);
    if (c != cells.robots.end()) cell_robots[c->second].push_back(r);
  }
  if (cell_robots.empty()) {  // no robot in any cell: nothing to split
    only.OnScene(robots, targets, objects, digest, now);
    return;
  }
  std::unique_ptr<RunCoordinator> early = std::move(cells_.begin()->second);
  cells_.clear();
  cell_of_ = std::move(cells);
  for (const auto& t : targets) {
    const auto c = cell_of_.objects.find(t);
    if (c != cell_of_.objects.end() && cell_robots.count(c->second)) {
      cell_targets[c->second].push_back(t);
    } else {
      TargetProgress& p = orphans_[t];
      p.status = TargetProgress::Status::kFailed;
      p.reason = c == cell_of_.objects.end()
                     ? "the world named no work cell for it"
                     : fmt::format("on table '{}', where no robot works", c->second);
    }
  }
  for (const auto& [name, ids] : cell_robots) {
    const auto d = cell_of_.digests.find(name);
    Add(name).OnScene(ids, cell_targets[name], objects,
                      d == cell_of_.digests.end() ? digest : d->second, now);
  }
  for (const auto& [id, agent] : early->agents()) OnAgent(agent, now);
  for (const auto& id : early->strangers()) strangers_.insert(id);
  revision_ += early->revision() + 1;  // only grows
}

Check CellRuns::OnBid(const std::string& robot_id, std::uint64_t round_id,
                      const std::string& target, const Bid& bid) {
  RunCoordinator* c = ForRobot(robot_id);
  if (!c) return Fails(fmt::format("robot '{}' works at no cell of the scene", robot_id));
  return c->OnBid(robot_id, round_id, target, bid);
}

void CellRuns::OnAck(const std::string& robot_id, std::uint64_t epoch, std::uint64_t agent_epoch) {
  if (RunCoordinator* c = ForRobot(robot_id)) c->OnAck(robot_id, epoch, agent_epoch);
}

Check CellRuns::OnProgress(const std::string& robot_id, const std::string& target,
                           RunCoordinator::Progress progress, const std::string& reason,
                           const std::vector<std::string>& removed, int depth, double now) {
  RunCoordinator* c = ForTarget(target);
  if (!c) return Fails(fmt::format("'{}' is not a target of a cell with robots", target));
  return c->OnProgress(robot_id, target, progress, reason, removed, depth, now);
}

std::vector<std::pair<std::string, std::string>> CellRuns::AddTargets(
    const std::vector<std::string>& ids, double now) {
  if (single()) return cells_.begin()->second->AddTargets(ids, now);
  std::vector<std::pair<std::string, std::string>> refused;
  const bool finished = phase() == RunPhase::kFinished;
  for (const auto& id : ids) {
    const auto cell = cell_of_.objects.find(id);
    RunCoordinator* c = ForTarget(id);
    if (finished) {
      refused.emplace_back(id, "the run has finished");
    } else if (cell == cell_of_.objects.end()) {
      refused.emplace_back(id, "no object of the scene has this id");
    } else if (orphans_.count(id)) {
      refused.emplace_back(id, fmt::format("already a target ({})", orphans_.at(id).reason));
    } else if (!c) {
      refused.emplace_back(id, fmt::format("on table '{}', where no robot works", cell->second));
    } else {
      for (auto& r : c->AddTargets({id}, now)) refused.push_back(std::move(r));
    }
  }
  return refused;
}

void CellRuns::OnAgent(const AgentInfo& agent, double now) {
  if (RunCoordinator* c = ForRobot(agent.robot_id)) {
    c->OnAgent(agent, now);
  } else if (strangers_.insert(agent.robot_id).second) {
    ++revision_;
  }
}

void CellRuns::OnAgentLost(const std::string& robot_id, double now) {
  if (RunCoordinator* c = ForRobot(robot_id)) c->OnAgentLost(robot_id, now);
}

std::vector<std::string> CellRuns::ExpireSilentAgents(double now, double timeout) {
  std::vector<std::string> out;
  for (auto& [name, c] : cells_) {
    for (auto& id : c->ExpireSilentAgents(now, timeout)) out.push_back(std::move(id));
  }
  return out;
}

std::vector<Announcement> CellRuns::Tick(double now) {
  std::vector<Announcement> out;
  for (auto& [name, c] : cells_) {
    if (auto a = c->Tick(now)) {
      a->cell = name;
      out.push_back(std::move(*a));
    }
  }
  return out;
}

std::optional<std::pair<std::uint64_t, AllocationProblem>> CellRuns::TakeProblem() {
  for (auto& [name, c] : cells_) {
    if (auto p = c->TakeProblem()) {
      problem_cells_[p->first] = name;
      return p;
    }
  }
  return std::nullopt;
}

void CellRuns::Install(std::uint64_t round, const std::vector<std::string>& robots,
                       AllocationResult result, double now) {
  // To the cell that handed the problem out, even if its round moved on meanwhile: it
  // waits for the answer either way.
  const auto it = problem_cells_.find(round);
  if (it == problem_cells_.end()) return;
  const auto c = cells_.find(it->second);
  problem_cells_.erase(it);
  if (c != cells_.end()) c->second->Install(round, robots, std::move(result), now);
}

std::optional<RunCoordinator::Allocation> CellRuns::TakeAllocation() {
  published_.clear();
  if (single()) {
    auto a = cells_.begin()->second->TakeAllocation();
    if (a) published_.push_back(cells_.begin()->first);
    return a;
  }
  std::optional<RunCoordinator::Allocation> newest;
  for (auto& [name, c] : cells_) {
    auto a = c->TakeAllocation();
    if (!a) continue;
    published_.push_back(name);
    if (!newest || a->epoch > newest->epoch) newest = std::move(a);
  }
  if (!newest) return std::nullopt;
  RunCoordinator::Allocation merged = *newest;
  merged.assignments.assignments.clear();
  merged.assignments.queues.clear();
  merged.assignments.unallocatable.clear();
  for (const auto& [name, c] : cells_) {
    const auto& a = c->allocation();
    if (!a) continue;
    merged.epoch = std::max(merged.epoch, a->epoch);
    for (const auto& s : a->assignments.assignments) {
      // What still stands: a target that failed or went back to a round is not handed out
      // again with another cell's allocation.
      const auto p = c->targets().find(s.target);
      const bool stands = p != c->targets().end() && p->second.robot == s.robot &&
                          (p->second.status == TargetProgress::Status::kAssigned ||
                           p->second.status == TargetProgress::Status::kPicked);
      if (!stands) continue;
      merged.assignments.assignments.push_back(s);
      merged.target_epochs[s.target] = a->epoch;
      merged.assignments.queues[s.robot].push_back(s.target);
    }
    for (const auto& t : a->assignments.unallocatable)
      merged.assignments.unallocatable.push_back(t);
  }
  return merged;
}

void CellRuns::MarkPublished(double now) {
  for (const auto& name : published_) {
    const auto c = cells_.find(name);
    if (c != cells_.end()) c->second->MarkPublished(now);
  }
}

std::vector<std::pair<std::string, std::uint64_t>> CellRuns::TakeUnacknowledged() {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (auto& [name, c] : cells_) {
    for (auto& l : c->TakeUnacknowledged()) out.push_back(std::move(l));
  }
  return out;
}

nlohmann::json CellRuns::DurableState() const {
  if (single()) return cells_.begin()->second->DurableState();
  nlohmann::json cells = nlohmann::json::object();
  for (const auto& [name, c] : cells_) cells[name] = c->DurableState();
  nlohmann::json orphans = nlohmann::json::object();
  for (const auto& [t, p] : orphans_) orphans[t] = p.reason;
  return {{"scene_known", true},
          {"work_cells", {{"robots", cell_of_.robots}, {"objects", cell_of_.objects}}},
          {"cells", cells},
          {"orphans", orphans},
          {"round_id", counters_.round},
          {"epoch", counters_.epoch}};
}

void CellRuns::Restore(const nlohmann::json& state, double now) {
  if (!state.contains("cells")) {
    RunCoordinator& only = *cells_.begin()->second;
    only.Restore(state, now);
    counters_ = {only.round_id(), only.epoch()};
    return;
  }
  // Built aside and taken up only once the whole state has been read.
  WorkCells cell_of;
  RunCoordinator::Counters counters;
  std::map<std::string, std::unique_ptr<RunCoordinator>> cells;
  std::map<std::string, TargetProgress> orphans;
  try {
    cell_of.robots = state.at("work_cells").at("robots").get<std::map<std::string, std::string>>();
    cell_of.objects =
        state.at("work_cells").at("objects").get<std::map<std::string, std::string>>();
    counters = {state.at("round_id"), state.at("epoch")};
    for (const auto& [name, s] : state.at("cells").items()) {
      auto c = Make(name);
      c->Restore(s, now);
      counters.round = std::max(counters.round, c->round_id());
      counters.epoch = std::max(counters.epoch, c->epoch());
      cells[name] = std::move(c);
    }
    for (const auto& [t, reason] : state.at("orphans").items()) {
      TargetProgress& p = orphans[t];
      p.status = TargetProgress::Status::kFailed;
      p.reason = reason.get<std::string>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("malformed allocator state: ") + e.what());
  }
  if (cell_of.robots.empty() || cells.empty())
    throw std::runtime_error("malformed allocator state: work cells without robots");
  cell_of_ = std::move(cell_of);
  counters_ = counters;
  cells_ = std::move(cells);
  for (auto& [name, c] : cells_) c->ShareCounters(&counters_);
  orphans_ = std::move(orphans);
  ++revision_;
}

RunPhase CellRuns::phase() const {
  bool all_finished = true, announced = false, waiting = false, world = false;
  for (const auto& [name, c] : cells_) {
    const RunPhase p = c->phase();
    all_finished = all_finished && p == RunPhase::kFinished;
    world = world || p == RunPhase::kWaitingForWorld;
    announced = announced || p == RunPhase::kAnnounced;
    waiting = waiting || p == RunPhase::kWaitingForAgents;
  }
  if (all_finished) return RunPhase::kFinished;
  if (world) return RunPhase::kWaitingForWorld;
  if (announced) return RunPhase::kAnnounced;
  if (waiting) return RunPhase::kWaitingForAgents;
  return RunPhase::kAllocated;
}

bool CellRuns::success() const {
  if (phase() != RunPhase::kFinished || !orphans_.empty()) return false;
  return std::all_of(cells_.begin(), cells_.end(),
                     [](const auto& c) { return c.second->success(); });
}

std::string CellRuns::summary() const {
  if (single()) return cells_.begin()->second->summary();
  if (phase() != RunPhase::kFinished) return "";
  return TargetsSummary(targets());
}

std::vector<std::string> CellRuns::LiveAgents() const {
  std::vector<std::string> out;
  for (const auto& [name, c] : cells_) {
    for (auto& id : c->LiveAgents()) out.push_back(std::move(id));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::map<std::string, AgentInfo> CellRuns::agents() const {
  std::map<std::string, AgentInfo> out;
  for (const auto& [name, c] : cells_) out.insert(c->agents().begin(), c->agents().end());
  return out;
}

std::map<std::string, TargetProgress> CellRuns::targets() const {
  std::map<std::string, TargetProgress> out = orphans_;
  for (const auto& [name, c] : cells_) {
    for (auto [t, p] : c->targets()) {
      // A cell that stopped short (no agents, no bids) failed what it had not settled.
      if (!single() && c->phase() == RunPhase::kFinished &&
          (p.status == TargetProgress::Status::kPending ||
           p.status == TargetProgress::Status::kAssigned)) {
        p.status = TargetProgress::Status::kFailed;
        p.reason = c->summary();
      }
      out.emplace(t, std::move(p));
    }
  }
  return out;
}

const std::set<std::string>& CellRuns::strangers() const {
  return single() ? cells_.begin()->second->strangers() : strangers_;
}

std::uint64_t CellRuns::resent() const {
  std::uint64_t n = 0;
  for (const auto& [name, c] : cells_) n += c->resent();
  return n;
}

RunCoordinator::RoundTimes CellRuns::round_times() const {
  const RunCoordinator* newest = cells_.begin()->second.get();
  const RunCoordinator* accepted = nullptr;
  for (const auto& [name, c] : cells_) {
    if (c->round_id() > newest->round_id()) newest = c.get();
    const double at = c->round_times().accepted;
    if (at >= 0 && (!accepted || at > accepted->round_times().accepted)) accepted = c.get();
  }
  return (accepted ? accepted : newest)->round_times();
}

std::uint64_t CellRuns::revision() const {
  std::uint64_t r = revision_;
  for (const auto& [name, c] : cells_) r += c->revision();
  return r;
}

std::vector<std::string> CellRuns::cells() const {
  std::vector<std::string> out;
  for (const auto& [name, c] : cells_) out.push_back(name);
  return out;
}

}  // namespace mrtmp::allocator
