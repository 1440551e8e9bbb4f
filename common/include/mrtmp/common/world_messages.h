#pragma once

/// @file
/// What the world tells every role about the table (the paper's Knowledge Base, sec. 3.5):
/// each object with its status, each arm with its joints, and the world's clock. The world
/// keeps its objects as these records; mrtmp::wire makes the messages (msg::ObjectState,
/// msg::RobotState, msg::WorldStatus) and reads them back (wire/world_state.h).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mrtmp/common/scene.h"

namespace mrtmp {

/// One object as the world knows it.
struct ObjectRecord {
  SceneObject object;  ///< id, shape, mass and X_WO (its origin stays with the world)
  ObjectStatus status = ObjectStatus::kOnTable;
  std::string held_by;    ///< robot id when held
  std::string safe_slot;  ///< slot when in a safe region
  bool is_target = false;
  std::uint64_t version = 0;  ///< world version of its last change
};

enum class RobotActivity { kIdle, kExecuting, kStopped };

/// One arm as the world simulates it (topic robot/state).
struct ArmReport {
  std::string robot_id;
  std::vector<std::string> joint_names;  ///< actuated joints, URDF chain order
  std::vector<double> positions;         ///< rad or m, in joint_names order
  std::vector<double> velocities;        ///< same order
  double gripper_width = 0;              ///< m between the fingers
  std::string held_object;               ///< empty when nothing is held
  RobotActivity activity = RobotActivity::kIdle;
  std::uint64_t active_request = 0;  ///< the request being executed, 0 if none
  std::uint64_t world_version = 0;
  double sim_time = 0;  ///< s of simulated time
};

/// A safe-region slot and the object in it.
struct SafeSlotUse {
  std::string region_id;
  std::string slot_id;
  std::string object_id;
};

/// The scene as the world serves it (topic world/scene): the statics (the objects travel
/// on their own topic), and per work cell what that cell's agents read. mrtmp::wire reads
/// it (wire/scene_info.h).
struct ServedScene {
  Scene statics;                        ///< with `source` "world", no objects
  std::vector<std::string> object_ids;  ///< every object of the scene
  std::string digest;                   ///< of the whole scene
  std::string fixed_digest;             ///< of what never moves
  std::uint64_t first_version = 0;      ///< the world version the objects start at
  /// What one work cell's agents read (the world writes each cell's states in a scope of
  /// its own): the digests of the cell's scene, its object count, and the cells simulated
  /// with it (their arms can reach into it).
  struct Cell {
    std::string id;
    std::string digest;
    std::string fixed_digest;
    std::size_t objects = 0;
    std::vector<std::string> simulated_with;
  };
  std::vector<Cell> cells;
  /// Each robot's description as the world sent it: its URI, URDF text, and the texts of
  /// the SRDF and robot YAML beside it (empty: none).
  struct Description {
    std::string uri;
    std::string urdf;
    std::string srdf;
    std::string config;
  };
  std::map<std::string, Description> descriptions;  ///< by robot id
  /// Around one table, by robot id: the robots whose arms can meet its arm, itself
  /// included, as the world judges by reach (their agents arbitrate its motions; the world
  /// writes its states in the scope "reach/<robot>" of each). A robot not in it: every
  /// robot of the scene.
  std::map<std::string, std::vector<std::string>> meets;
};

/// The world's clock and bookkeeping (topic world/status).
struct WorldClock {
  std::uint64_t world_version = 0;
  double sim_time = 0;    ///< s of simulated time
  double time_scale = 0;  ///< 1 = real time, 0 = as fast as the CPU allows
  std::uint32_t object_count = 0;
  std::vector<SafeSlotUse> safe_slots_taken;
};

}  // namespace mrtmp
