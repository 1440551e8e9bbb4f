#include "mrtmp/agents/world_view.h"

#include <gtest/gtest.h>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::agents {
namespace {

TEST(WorldViewTest, CompleteOnceSceneObjectsAndOwnArmAreKnown) {
  ClutterOptions o;
  o.objects = 5;
  const Scene scene = GenerateClutterScene(o);
  std::vector<std::string> ids;
  for (const auto& obj : scene.objects) ids.push_back(obj.id);

  WorldView view("r2");
  EXPECT_FALSE(view.complete());
  view.SetScene(scene, SceneDigest(scene), ids);
  EXPECT_TRUE(view.own_robot_in_scene());
  EXPECT_EQ(view.objects_known(), 0u);
  // Objects in any order; a stale update never replaces a newer one.
  for (auto it = scene.objects.rbegin(); it != scene.objects.rend(); ++it) {
    view.UpdateObject({*it, ObjectStatus::kOnTable, "", 2});
  }
  SceneObject stale = scene.objects[0];
  stale.X_WO.translation().x() += 1;
  view.UpdateObject({stale, ObjectStatus::kOnTable, "", 1});
  EXPECT_EQ(view.objects_known(), 5u);
  EXPECT_FALSE(view.complete());  // own arm missing
  view.UpdateArm("r1", {{"j"}, {0.1}, 0.08, "", 1});
  EXPECT_FALSE(view.complete());  // someone else's arm
  view.UpdateArm("r2", {{"j"}, {0.2}, 0.08, "", 1});
  EXPECT_TRUE(view.complete());
  EXPECT_DOUBLE_EQ(view.own_arm()->positions[0], 0.2);
  // The assembled scene is the world's scene.
  EXPECT_EQ(SceneDigest(view.AssembledScene()), SceneDigest(scene));
}

TEST(WorldViewTest, KnowsWhenItsRobotIsNotInTheScene) {
  const Scene scene = GenerateClutterScene({});
  WorldView view("r7");
  view.SetScene(scene, SceneDigest(scene), {});
  EXPECT_TRUE(view.has_scene());
  EXPECT_FALSE(view.own_robot_in_scene());
  EXPECT_FALSE(view.complete());
}

}  // namespace
}  // namespace mrtmp::agents
