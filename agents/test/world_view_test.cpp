#include "mrtmp/agents/world_view.h"

#include <gtest/gtest.h>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::agents {
namespace {

Scene Clutter(int objects) {
  ClutterOptions o;
  o.objects = objects;
  return GenerateClutterScene(o);
}

std::vector<std::string> Ids(const Scene& scene) {
  std::vector<std::string> ids;
  for (const auto& obj : scene.objects) ids.push_back(obj.id);
  return ids;
}

TEST(WorldViewTest, CompleteOnceSceneObjectsAndOwnArmAreKnown) {
  const Scene scene = Clutter(5);
  const std::vector<std::string> ids = Ids(scene);

  WorldView view("r2");
  EXPECT_FALSE(view.complete());
  view.SetScene(scene, SceneDigest(scene), ids, ids.size());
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

// Work cells: an agent reads its own cell's objects only, and is complete with those; the
// scene it assembles is the statics with them, as the world digests it for the cell.
TEST(WorldViewTest, CompleteWithTheObjectsOfItsOwnCell) {
  ClutterOptions o;
  o.cells = 2;
  o.objects = 3;
  const Scene scene = GenerateClutterScene(o);
  std::vector<std::string> ids;
  Scene cell2 = scene;
  cell2.objects.clear();
  for (const auto& obj : scene.objects) {
    ids.push_back(obj.id);
    if (scene.NearestTable(obj.X_WO.translation().head<2>()).id == "cell2")
      cell2.objects.push_back(obj);
  }
  ASSERT_EQ(cell2.objects.size(), 3u);
  ASSERT_EQ(ids.size(), 6u);
  WorldView view("r3");
  view.SetScene(scene, SceneDigest(cell2), ids, cell2.objects.size());
  view.UpdateArm("r3", {{"j"}, {0.2}, 0.08, "", 1});
  for (std::size_t i = 0; i + 1 < cell2.objects.size(); ++i)
    view.UpdateObject({cell2.objects[i], ObjectStatus::kOnTable, "", 1});
  EXPECT_FALSE(view.complete());
  view.UpdateObject({cell2.objects.back(), ObjectStatus::kOnTable, "", 1});
  EXPECT_TRUE(view.complete());
  EXPECT_EQ(view.objects_expected(), 3u);
  EXPECT_EQ(SceneDigest(view.AssembledScene()), view.world_digest());
  EXPECT_NE(view.world_digest(), SceneDigest(scene));
}

// An agent that joins once objects have moved (restarted mid-run) cannot rebuild the
// starting poses: it checks all but the poses. One that joins at the start checks them.
TEST(WorldViewTest, ALateAgentChecksTheSceneWithoutThePosesOfMovedObjects) {
  const Scene scene = Clutter(4);
  const std::vector<std::string> ids = Ids(scene);
  WorldView view("r1");
  view.SetScene(scene, SceneDigest(scene), ids, ids.size());
  view.SetFixedDigest(FixedSceneDigest(scene), 1);
  view.UpdateArm("r1", {{"j"}, {0.2}, 0.08, "", 1});
  for (const auto& obj : scene.objects) view.UpdateObject({obj, ObjectStatus::kOnTable, "", 1});
  ASSERT_TRUE(view.complete());
  EXPECT_EQ(view.CheckScene().failure, "");
  EXPECT_FALSE(view.CheckScene().without_poses);
  // A pose that differs at the first version: something is wrong.
  SceneObject shifted = scene.objects[1];
  shifted.X_WO.translation().x() += 0.1;
  WorldView wrong = view;
  wrong.UpdateObject({shifted, ObjectStatus::kOnTable, "", 1});
  EXPECT_NE(wrong.CheckScene().failure.find("differs from the world's"), std::string::npos);
  // Moved since the start (a newer version): fine without the poses.
  view.UpdateObject({shifted, ObjectStatus::kInSafeRegion, "", 7});
  EXPECT_EQ(view.objects_changed(), 1u);
  EXPECT_EQ(view.CheckScene().failure, "");
  EXPECT_TRUE(view.CheckScene().without_poses);
  // But what does not move must still agree.
  SceneObject heavier = scene.objects[2];
  heavier.mass += 1;
  view.UpdateObject({heavier, ObjectStatus::kOnTable, "", 8});
  EXPECT_NE(view.CheckScene().failure.find("without the poses of the 2 objects changed"),
            std::string::npos)
      << view.CheckScene().failure;
}

TEST(WorldViewTest, KnowsWhenItsRobotIsNotInTheScene) {
  const Scene scene = GenerateClutterScene({});
  WorldView view("r7");
  view.SetScene(scene, SceneDigest(scene), {}, 0);
  EXPECT_TRUE(view.has_scene());
  EXPECT_FALSE(view.own_robot_in_scene());
  EXPECT_FALSE(view.complete());
}

}  // namespace
}  // namespace mrtmp::agents
