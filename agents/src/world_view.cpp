#include "mrtmp/agents/world_view.h"

#include <fmt/format.h>

namespace mrtmp::agents {

void WorldView::SetScene(Scene statics, std::string world_digest,
                         std::vector<std::string> object_ids, std::size_t objects_expected) {
  statics_ = std::move(statics);
  statics_.objects.clear();
  world_digest_ = std::move(world_digest);
  object_ids_ = std::move(object_ids);
  objects_expected_ = objects_expected;
  has_scene_ = true;
}

void WorldView::SetFixedDigest(std::string fixed_digest, std::uint64_t first_version) {
  fixed_digest_ = std::move(fixed_digest);
  first_version_ = first_version;
}

std::size_t WorldView::objects_changed() const {
  std::size_t n = 0;
  for (const auto& [id, o] : objects_) n += o.version > first_version_;
  return n;
}

WorldView::SceneCheck WorldView::CheckScene() const {
  const Scene scene = AssembledScene();
  const std::string digest = SceneDigest(scene);
  if (digest == world_digest_) return {};
  const std::size_t changed = fixed_digest_.empty() ? 0 : objects_changed();
  if (changed == 0) {
    return {fmt::format("the scene rebuilt here (digest {}) differs from the world's ({})", digest,
                        world_digest_)};
  }
  const std::string fixed = FixedSceneDigest(scene);
  if (fixed == fixed_digest_) return {"", true};
  return {fmt::format(
      "the scene rebuilt here, without the poses of the {} objects changed since the start "
      "(digest {}), differs from the world's ({})",
      changed, fixed, fixed_digest_)};
}

void WorldView::UpdateObject(ObjectView object) {
  auto& slot = objects_[object.object.id];
  if (object.version >= slot.version) slot = std::move(object);
}

void WorldView::UpdateArm(const std::string& robot_id, ArmView arm) {
  auto it = arms_.find(robot_id);
  if (it != arms_.end() && arm.version < it->second.version) return;
  if (robot_id == robot_id_) own_arm_ = arm;
  arms_[robot_id] = std::move(arm);
}

bool WorldView::own_robot_in_scene() const { return statics_.FindRobot(robot_id_) != nullptr; }

std::size_t WorldView::objects_known() const {
  std::size_t n = 0;
  for (const auto& id : object_ids_) n += objects_.count(id);
  return n;
}

bool WorldView::complete() const {
  return has_scene_ && own_robot_in_scene() && own_arm_.has_value() &&
         objects_known() >= objects_expected_;  // more: the digest check says so
}

Scene WorldView::AssembledScene() const {
  Scene scene = statics_;
  for (const auto& id : object_ids_) {
    auto it = objects_.find(id);
    if (it != objects_.end()) scene.objects.push_back(it->second.object);
  }
  return scene;
}

const ObjectView* WorldView::FindObject(const std::string& id) const {
  auto it = objects_.find(id);
  return it == objects_.end() ? nullptr : &it->second;
}

}  // namespace mrtmp::agents
