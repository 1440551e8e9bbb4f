#pragma once

/// @file
/// An agent's knowledge of the world (its copy of the paper's Knowledge Base, sec. 3.5),
/// assembled from what the world publishes: the static scene, every object, its own arm.
/// Nothing here knows about DDS.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mrtmp/common/scene.h"

namespace mrtmp::agents {

/// One object as the world last reported it.
struct ObjectView {
  SceneObject object;
  ObjectStatus status = ObjectStatus::kOnTable;
  std::string held_by;
  std::uint64_t version = 0;
};

/// An arm as the world last reported it.
struct ArmView {
  std::vector<std::string> joint_names;
  std::vector<double> positions;
  double gripper_width = 0;
  std::string held_object;
  std::uint64_t version = 0;
};

/// Not thread-safe: the agent process serialises updates.
class WorldView {
 public:
  explicit WorldView(std::string robot_id) : robot_id_(std::move(robot_id)) {}

  /// The static scene (its `objects` are ignored: they come one by one), the ids of every
  /// object it holds, and what this agent reads of them: `objects_expected` of those
  /// objects (its work cell's; all of them when it reads every cell) and the world's digest
  /// of the scene of the statics and those objects. A newer scene replaces the older one.
  void SetScene(Scene statics, std::string world_digest, std::vector<std::string> object_ids,
                std::size_t objects_expected);
  /// The world's digest of that scene without the objects' poses, and the world version
  /// its objects start at (SceneInfo's fixed_digest and first_version). Empty: none.
  void SetFixedDigest(std::string fixed_digest, std::uint64_t first_version);
  void UpdateObject(ObjectView object);
  /// The state of any arm (the newest version of each is kept).
  void UpdateArm(const std::string& robot_id, ArmView arm);
  void set_sim_time(double t) { sim_time_ = std::max(sim_time_, t); }
  double sim_time() const { return sim_time_; }

  const std::string& robot_id() const { return robot_id_; }
  bool has_scene() const { return has_scene_; }
  /// True when the scene names this agent's robot (meaningful once has_scene()).
  bool own_robot_in_scene() const;
  /// Scene, as many of its objects as this agent reads, and its own arm are known.
  bool complete() const;
  std::size_t objects_known() const;
  std::size_t objects_expected() const { return objects_expected_; }
  const std::string& world_digest() const { return world_digest_; }
  const std::optional<ArmView>& own_arm() const { return own_arm_; }
  const std::map<std::string, ArmView>& arms() const { return arms_; }
  const Scene& statics() const { return statics_; }

  /// Checks the scene this agent rebuilt (once complete()) against the world's. While no
  /// object it knows has changed since the start, its digest must be world_digest(). Once
  /// some have (a late or restarted agent), their starting poses are gone from the states:
  /// the scene must then have the world's fixed digest (all but the objects' poses).
  struct SceneCheck {
    std::string failure;         ///< empty: the scene agrees
    bool without_poses = false;  ///< it agrees with the fixed digest only
  };
  SceneCheck CheckScene() const;
  /// Known objects at a version newer than the first: changed since the world began.
  std::size_t objects_changed() const;

  /// The scene as this agent knows it: the statics with every known object, in the
  /// world's order. Once complete(), its SceneDigest equals world_digest() when nothing has
  /// moved.
  Scene AssembledScene() const;
  /// An object as the world last reported it, or nullptr.
  const ObjectView* FindObject(const std::string& id) const;

 private:
  std::string robot_id_;
  bool has_scene_ = false;
  Scene statics_;
  std::string world_digest_;
  std::string fixed_digest_;
  std::uint64_t first_version_ = 0;
  std::vector<std::string> object_ids_;
  std::size_t objects_expected_ = 0;
  std::map<std::string, ObjectView> objects_;
  std::optional<ArmView> own_arm_;
  std::map<std::string, ArmView> arms_;
  double sim_time_ = 0;
};

}  // namespace mrtmp::agents
