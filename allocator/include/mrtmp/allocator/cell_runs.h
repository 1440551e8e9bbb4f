#pragma once

/// @file
/// Work cells, each with a course of rounds of its own: one RunCoordinator per cell (a
/// table and the robots whose bases stand at it), so that the agents of one cell never
/// wait for those of another. A round of cell A may be announced, bid for and allocated
/// while a round of cell B waits for a slow bidder; a cell whose agents never come fails
/// its own targets only. The paper's allocation (sec. 3.2) runs within each cell: no robot
/// reaches another cell's table. Round ids and allocation epochs are numbered across the
/// cells, and every published allocation is the merge of every cell's standing
/// assignments, so that the agents, and the world's ownership guard, see one allocation
/// that only grows newer. With one table there is one coordinator and nothing changes.
/// Pure logic; nothing here knows about DDS.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/allocator/run_coordinator.h"

namespace mrtmp::allocator {

/// The work cell (table id, Scene::CellOf) of each robot and each object of the scene (the
/// table it started nearest). Empty: one cell.
struct WorkCells {
  std::map<std::string, std::string> robots;
  std::map<std::string, std::string> objects;
  /// Per cell, the digest of the scene its agents rebuild (the statics and the objects they
  /// read); a cell without one: the scene's digest.
  std::map<std::string, std::string> digests;
};

/// The run's course over its work cells. Not thread-safe: the allocator process serialises
/// events. The calls are RunCoordinator's, routed to the cell of the robot or target they
/// concern.
class CellRuns {
 public:
  explicit CellRuns(RunCoordinator::Options options);
  CellRuns(const CellRuns&) = delete;
  CellRuns& operator=(const CellRuns&) = delete;

  /// The world's scene. With more than one cell (robots and objects both placed), a
  /// coordinator per cell takes that cell's robots and targets (and the agents heard before
  /// the scene); the targets of a table no robot works at fail at once, saying so, and a
  /// cell without targets is done until some are added.
  void OnScene(const std::vector<std::string>& robots, const std::vector<std::string>& targets,
               const std::set<std::string>& objects, const std::string& digest, double now,
               WorkCells cells = {});
  Check OnBid(const std::string& robot_id, std::uint64_t round_id, const std::string& target,
              const Bid& bid);
  void OnAck(const std::string& robot_id, std::uint64_t epoch, std::uint64_t agent_epoch);
  Check OnProgress(const std::string& robot_id, const std::string& target,
                   RunCoordinator::Progress progress, const std::string& reason,
                   const std::vector<std::string>& removed, int depth, double now);
  /// Each id goes to its object's cell (RunCoordinator::AddTargets); returns, per refused
  /// id, why.
  std::vector<std::pair<std::string, std::string>> AddTargets(const std::vector<std::string>& ids,
                                                              double now);
  void OnAgent(const AgentInfo& agent, double now);
  void OnAgentLost(const std::string& robot_id, double now);
  std::vector<std::string> ExpireSilentAgents(double now, double timeout);
  /// Advances every cell; returns the announcements due now (at most one per cell).
  std::vector<Announcement> Tick(double now);
  /// With defer_allocation: a round's problem (of any cell), once; Install goes to the cell
  /// whose round it is.
  std::optional<std::pair<std::uint64_t, AllocationProblem>> TakeProblem();
  void Install(std::uint64_t round, const std::vector<std::string>& robots, AllocationResult result,
               double now);
  /// The allocation to publish, once, when some cell has a new one: every cell's standing
  /// assignments (targets still their robot's, or picked by it), under the newest epoch;
  /// mode, order and search figures are those of the newest cell allocation.
  std::optional<RunCoordinator::Allocation> TakeAllocation();
  /// The allocation TakeAllocation handed out went out now.
  void MarkPublished(double now);
  /// Every cell's (RunCoordinator::TakeUnacknowledged).
  std::vector<std::pair<std::string, std::uint64_t>> TakeUnacknowledged();

  /// One cell: the coordinator's own state (the journal form of builds before cells).
  /// Several: {"cells": {cell: state}, "work_cells", "orphans", "round_id", "epoch"}.
  nlohmann::json DurableState() const;
  /// Takes up either form, before any other event. Throws std::runtime_error for a
  /// malformed state.
  void Restore(const nlohmann::json& state, double now);

  /// Finished when every cell is; otherwise the least advanced phase of the cells that go on.
  RunPhase phase() const;
  bool success() const;
  /// One cell: its summary. Several: "picked N of M targets: ...; failed: ..." over every
  /// cell (see targets()).
  std::string summary() const;
  /// The newest round id and allocation epoch of any cell.
  std::uint64_t round_id() const { return counters_.round; }
  std::uint64_t epoch() const { return counters_.epoch; }
  std::vector<std::string> LiveAgents() const;
  std::map<std::string, AgentInfo> agents() const;
  /// Every target's progress; with several cells, a target a finished cell left unsettled
  /// (its agents never came, say) counts as failed, with that cell's summary as the reason.
  std::map<std::string, TargetProgress> targets() const;
  const std::set<std::string>& strangers() const;
  /// Allocations sent again, over every cell (RunCoordinator::resent).
  std::uint64_t resent() const;
  /// The times of the round accepted last, over every cell (a newer round of another cell
  /// may still wait for its bids, or never be allocated); before any was accepted, those
  /// of the newest round.
  RunCoordinator::RoundTimes round_times() const;
  std::uint64_t revision() const;
  /// The cells' names ("" for the single cell of a one-table scene), and each one's course.
  std::vector<std::string> cells() const;
  const RunCoordinator& cell(const std::string& name) const { return *cells_.at(name); }

 private:
  std::unique_ptr<RunCoordinator> Make(const std::string& name) const;
  RunCoordinator& Add(const std::string& name);
  /// The coordinator of the cell `cell_of` gives `id` (with one cell: that one), or null.
  RunCoordinator* InCell(const std::map<std::string, std::string>& cell_of, const std::string& id);
  RunCoordinator* ForRobot(const std::string& robot_id) {
    return InCell(cell_of_.robots, robot_id);
  }
  RunCoordinator* ForTarget(const std::string& target) { return InCell(cell_of_.objects, target); }
  bool single() const { return cell_of_.robots.empty(); }

  RunCoordinator::Options options_;
  RunCoordinator::Counters counters_;
  WorkCells cell_of_;
  std::map<std::string, std::unique_ptr<RunCoordinator>> cells_;
  std::map<std::string, TargetProgress> orphans_;       // targets of tables without robots
  std::set<std::string> strangers_;                     // agents of robots of no cell
  std::vector<std::string> published_;                  // cells of the allocation handed out
  std::map<std::uint64_t, std::string> problem_cells_;  // round -> cell, being allocated
  std::uint64_t revision_ = 0;
};

}  // namespace mrtmp::allocator
