#pragma once

/// @file
/// The world's knowledge base (the paper's Knowledge Base, sec. 3.5): every object with
/// its status, every arm with its joints, the world version. The world process is its
/// only writer and publishes it; nothing here knows about DDS.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/common/world_messages.h"

namespace mrtmp::world {

// Objects are kept as the records the wire carries (world_messages.h).
using mrtmp::ObjectRecord;
using mrtmp::RobotActivity;

struct RobotRecord {
  SceneRobot robot;
  std::size_t description_index = 0;  ///< into WorldState::descriptions()
  std::vector<double> joints;         ///< actuated joints, URDF chain order
  std::vector<double> velocities;     ///< same order
  double gripper_opening = 0;         ///< m
  std::string held_object;
  RobotActivity activity = RobotActivity::kIdle;
  std::uint64_t active_request = 0;  ///< request being executed, 0 if none
  std::uint64_t version = 0;
};

/// The state of the table-top world. Not thread-safe: the world process owns it.
class WorldState {
 public:
  /// The version every object and robot starts at; a record at a newer one has changed
  /// since (or was restored from a journal).
  static constexpr std::uint64_t kFirstVersion = 1;

  /// Takes a validated scene and reads each distinct robot description once.
  /// Throws ConfigError when a description cannot be read.
  explicit WorldState(Scene scene);

  const Scene& scene() const { return scene_; }
  const std::string& digest() const { return digest_; }
  std::uint64_t version() const { return version_; }
  const std::vector<ObjectRecord>& objects() const { return objects_; }
  const std::vector<RobotRecord>& robots() const { return robots_; }
  /// Mutable records for the simulation, the state's only writer. After changing some,
  /// it calls Bump() once and stamps the changed records with the new version.
  ObjectRecord& object(std::size_t i) { return objects_.at(i); }
  RobotRecord& robot(std::size_t i) { return robots_.at(i); }
  /// Index of an object or a robot by id, or -1.
  int ObjectIndex(const std::string& id) const;
  int RobotIndex(const std::string& id) const;
  /// Starts a new world version and returns it.
  std::uint64_t Bump() { return ++version_; }

  /// The changing part of the state, for the world's journal: the version, the simulated
  /// time `sim_time`, every object's pose, status, holder and slot, every arm's joints,
  /// opening and held object.
  nlohmann::json JournalRecord(double sim_time) const;
  /// Takes up a JournalRecord of this scene (a world restarted after a crash): objects and
  /// arms as recorded, the version from the record's. Returns the record's simulated time.
  /// Throws std::runtime_error naming what does not fit (an unknown id, a wrong count).
  double Restore(const nlohmann::json& record);
  /// One robot description per distinct reference (SceneRobot::description), in order of
  /// first use.
  const std::vector<RobotDescription>& descriptions() const { return descriptions_; }

 private:
  Scene scene_;
  std::string digest_;
  std::uint64_t version_ = kFirstVersion;
  std::vector<ObjectRecord> objects_;
  std::vector<RobotRecord> robots_;
  std::vector<RobotDescription> descriptions_;
};

/// Where an object rests as the scene puts it: in a safe region (`region` its id) when its
/// centre lies over one, otherwise on the table.
struct InitialPlace {
  ObjectStatus status = ObjectStatus::kOnTable;
  std::string region;
};
InitialPlace InitialStatus(const Scene& scene, const SceneObject& object);

}  // namespace mrtmp::world
