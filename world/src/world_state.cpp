#include "mrtmp/world/world_state.h"

#include <map>

namespace mrtmp::world {

ObjectStatus InitialStatus(const Scene& scene, const SceneObject& object, std::string* region) {
  const Eigen::Vector2d c = object.X_WO.translation().head<2>();
  for (const auto& s : scene.safe_regions) {
    if (PointInConvexPolygon(RectangleFootprint(s.X_WS, s.size_x / 2, s.size_y / 2), c)) {
      if (region) *region = s.id;
      return ObjectStatus::kInSafeRegion;
    }
  }
  return ObjectStatus::kOnTable;
}

WorldState::WorldState(Scene scene) : scene_(std::move(scene)) {
  digest_ = SceneDigest(scene_);
  for (const auto& o : scene_.objects) {
    ObjectRecord r;
    r.object = o;
    r.status = InitialStatus(scene_, o, &r.safe_slot);
    for (const auto& t : scene_.targets) r.is_target = r.is_target || t == o.id;
    r.version = version_;
    objects_.push_back(std::move(r));
  }
  // One description per distinct reference, as the scene writes it.
  std::map<std::string, std::size_t> by_reference;
  for (const auto& robot : scene_.robots) {
    auto it = by_reference.find(robot.description);
    if (it == by_reference.end()) {
      const std::string path =
          robot.description_path.empty() ? robot.description : robot.description_path.string();
      descriptions_.push_back(LoadRobotDescription(path));
      it = by_reference.emplace(robot.description, descriptions_.size() - 1).first;
    }
    RobotRecord r;
    r.robot = robot;
    r.description_index = it->second;
    r.joints = robot.initial_joints;
    r.velocities.assign(r.joints.size(), 0.0);
    r.gripper_opening = GripperOpening(descriptions_[it->second], r.joints);
    r.version = version_;
    robots_.push_back(std::move(r));
  }
}

int WorldState::ObjectIndex(const std::string& id) const {
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].object.id == id) return static_cast<int>(i);
  }
  return -1;
}

int WorldState::RobotIndex(const std::string& id) const {
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    if (robots_[i].robot.id == id) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace mrtmp::world
