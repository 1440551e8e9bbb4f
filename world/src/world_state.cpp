#include "mrtmp/world/world_state.h"

#include <map>

namespace mrtmp::world {

InitialPlace InitialStatus(const Scene& scene, const SceneObject& object) {
  const Eigen::Vector2d c = object.X_WO.translation().head<2>();
  for (const auto& s : scene.safe_regions) {
    if (PointInConvexPolygon(RectangleFootprint(s.X_WS, s.size_x / 2, s.size_y / 2), c))
      return {ObjectStatus::kInSafeRegion, s.id};
  }
  return {};
}

WorldState::WorldState(Scene scene) : scene_(std::move(scene)) {
  digest_ = SceneDigest(scene_);
  for (const auto& o : scene_.objects) {
    ObjectRecord r;
    r.object = o;
    InitialPlace place = InitialStatus(scene_, o);
    r.status = place.status;
    r.safe_slot = std::move(place.region);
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

nlohmann::json WorldState::JournalRecord(double sim_time) const {
  nlohmann::json objects = nlohmann::json::object();
  for (const auto& o : objects_) {
    const Eigen::Vector3d p = o.object.X_WO.translation();
    const Eigen::Quaterniond q(o.object.X_WO.rotation());
    objects[o.object.id] = {{"p", {p.x(), p.y(), p.z()}},
                            {"q", {q.w(), q.x(), q.y(), q.z()}},
                            {"status", ObjectStatusName(o.status)},
                            {"held_by", o.held_by},
                            {"slot", o.safe_slot}};
  }
  nlohmann::json robots = nlohmann::json::object();
  for (const auto& r : robots_) {
    robots[r.robot.id] = {
        {"joints", r.joints}, {"opening", r.gripper_opening}, {"held", r.held_object}};
  }
  return {{"version", version_}, {"sim_time", sim_time}, {"objects", objects}, {"robots", robots}};
}

double WorldState::Restore(const nlohmann::json& record) {
  try {
    for (const auto& [id, j] : record.at("objects").items()) {
      const int i = ObjectIndex(id);
      if (i < 0)
        throw std::runtime_error("the journal names object '" + id + "', not in the scene");
      ObjectRecord& o = objects_[i];
      const auto p = j.at("p").get<std::vector<double>>();
      const auto q = j.at("q").get<std::vector<double>>();
      if (p.size() != 3 || q.size() != 4) throw std::runtime_error("object '" + id + "': bad pose");
      o.object.X_WO = MakePose({p[0], p[1], p[2]}, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
      const std::string status = j.at("status");
      bool known = false;
      for (auto st : {ObjectStatus::kOnTable, ObjectStatus::kHeld, ObjectStatus::kInSafeRegion,
                      ObjectStatus::kFallen}) {
        if (status == ObjectStatusName(st)) {
          o.status = st;
          known = true;
        }
      }
      if (!known) throw std::runtime_error("object '" + id + "': unknown status '" + status + "'");
      o.held_by = j.at("held_by");
      o.safe_slot = j.at("slot");
    }
    for (const auto& [id, j] : record.at("robots").items()) {
      const int i = RobotIndex(id);
      if (i < 0) throw std::runtime_error("the journal names robot '" + id + "', not in the scene");
      RobotRecord& r = robots_[i];
      const auto joints = j.at("joints").get<std::vector<double>>();
      if (joints.size() != r.joints.size())
        throw std::runtime_error("robot '" + id + "': " + std::to_string(joints.size()) +
                                 " joints, the description has " + std::to_string(r.joints.size()));
      r.joints = joints;
      r.velocities.assign(joints.size(), 0.0);
      r.gripper_opening = j.at("opening");
      r.held_object = j.at("held");
      if (!r.held_object.empty() && ObjectIndex(r.held_object) < 0)
        throw std::runtime_error("robot '" + id + "' holds '" + r.held_object +
                                 "', not in the scene");
    }
    // The dead world may have published versions its journal had not caught up with (it
    // journals at most twice a second while things move): a restarted world's versions
    // start at the next multiple of 2^32, newer than anything its predecessor sent.
    const std::uint64_t recorded = std::max(version_, record.at("version").get<std::uint64_t>());
    version_ = ((recorded >> 32) + 1) << 32;
    for (auto& o : objects_) o.version = version_;
    for (auto& r : robots_) r.version = version_;
    return record.at("sim_time");
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("malformed world journal record: ") + e.what());
  }
}

}  // namespace mrtmp::world
