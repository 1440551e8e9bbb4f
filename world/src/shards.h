#pragma once

// Internal to mrtmp::world: which work cells the world may simulate apart. Two cells go
// into one Simbody system when an arm of one could touch anything of the other (its arms,
// tables, safe regions or objects); otherwise nothing of one can ever act on the other,
// and separate systems cost far less (a held object's weld makes every integration step
// solve for the constraints of the whole system, and the contact checks of one cell's
// fast arm would set the pace of every cell).

#include <cstddef>
#include <string>
#include <vector>

#include "mrtmp/world/world_state.h"

namespace mrtmp::world::internal {

/// Work cells simulated together, with what they hold.
struct Shard {
  std::vector<std::size_t> tables;   ///< into Scene::tables, ascending
  std::vector<std::size_t> objects;  ///< into WorldState::objects(), ascending
  std::vector<std::size_t> robots;   ///< into WorldState::robots(), ascending
  std::vector<std::size_t> regions;  ///< into Scene::safe_regions, ascending
};

/// The shards of `state` as it stands: one per group of cells no arm of another group can
/// reach, by RobotModel::Reach grown by the largest object an arm could hold, and whose
/// tables and safe regions lie more than an object's diameter apart (bounding circles),
/// so that no object slides across. A robot belongs to its cell (Scene::CellOf), an
/// object to its holder's cell, the cell of the safe region under it, or the table
/// nearest it, a safe region to the table nearest it. With `separate` false, or one table,
/// a single shard holds everything. Shards come in the order of their first table.
std::vector<Shard> PlanShards(const WorldState& state, bool separate = true);

/// For each robot of `state`, the robots whose arms can meet its arm (itself included),
/// ascending: those whose reach spheres (RobotModel::Reach), each grown by the diameter of
/// the largest object of the scene, touch. Two robots not listed for each other can never
/// touch each other, nor what they hold: their motions need no arbitration, and neither
/// need know where the other's arm is.
std::vector<std::vector<std::size_t>> ArmsThatCanMeet(const WorldState& state);

/// `scene` restricted to a shard: its tables, safe regions, objects, robots and targets;
/// every fixture (they are static and cheap).
Scene ShardScene(const WorldState& state, const Shard& shard);

}  // namespace mrtmp::world::internal
