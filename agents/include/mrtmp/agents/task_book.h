#pragma once

/// @file
/// An agent's share of the allocation (paper sec. 3.2: each robot works through the targets
/// allocated to it, in order) and what became of each task. Every item of an allocation
/// carries the epoch of the allocation it comes from: with several work cells the published
/// allocation merges each cell's newest one, so an allocation of another cell reaches this
/// agent too, with this agent's items unchanged and still of their older epoch. Only an item
/// newer than the one a task failed under runs it again; a clearing task is one item's.
/// Pure bookkeeping; nothing here knows about DDS.

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "mrtmp/agents/tmp_loop.h"

namespace mrtmp::agents {

/// One task of this robot's share, with the epoch of the allocation it was handed out in.
struct AllocatedTask {
  Task task;
  std::uint64_t epoch = 0;
};

/// The tasks of the newest allocation and the record of those already run. Not
/// thread-safe: the agent holds its lock around every call.
class TaskBook {
 public:
  /// This robot's share of a newer allocation, in queue order (it replaces the one before).
  /// A task given up before is tried again only when its item here is newer than the one
  /// it failed under: the allocator handed it out again after hearing of the failure.
  void Assign(std::vector<AllocatedTask> tasks);
  /// The first task of the share neither done nor given up, or null.
  const AllocatedTask* Next() const;
  /// The task ran to its end: done, or given up (`success` false). A task given up is
  /// tried again only for an item newer than any that held it meanwhile.
  void Finish(const AllocatedTask& t, bool success);
  /// Whether the share still holds a task of this kind for this target (a newer allocation
  /// may have given it to another robot).
  bool Holds(const Task& t) const;
  /// A new allocator: one resumed from its journal hands out the allocation it had under
  /// the same epoch, a fresh one counts from 1 again. Either way what failed under the old
  /// one is tried again when the new one hands it out; a clearing task done stays done.
  void ForgetEpochs();

  /// "pick/<target>" or "clear/<epoch>/<target>": a pick is the target's, once done; a
  /// clearing task is one allocation's (a later one may ask again).
  static std::string Key(const AllocatedTask& t);
  const std::vector<AllocatedTask>& tasks() const { return tasks_; }

 private:
  std::vector<AllocatedTask> tasks_;
  std::set<std::string> finished_;               // done or given up
  std::map<std::string, std::uint64_t> failed_;  // given up: the epoch of the item it ran under
};

}  // namespace mrtmp::agents
