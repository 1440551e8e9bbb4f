#include "mrtmp/world/world_state.h"

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::world {
namespace {

TEST(WorldStateTest, StartsFromTheScene) {
  ClutterOptions o;
  o.objects = 12;
  o.seed = 9;
  const Scene scene = GenerateClutterScene(o);
  const WorldState world(scene);
  EXPECT_EQ(world.version(), 1u);
  EXPECT_EQ(world.digest(), SceneDigest(scene));
  ASSERT_EQ(world.objects().size(), 12u);
  int targets = 0;
  for (const auto& r : world.objects()) {
    EXPECT_EQ(r.status, ObjectStatus::kOnTable) << r.object.id;
    targets += r.is_target;
  }
  EXPECT_EQ(targets, 2);
  // Two Pandas share one description.
  ASSERT_EQ(world.robots().size(), 2u);
  EXPECT_EQ(world.descriptions().size(), 1u);
  EXPECT_EQ(world.robots()[1].description_index, 0u);
  EXPECT_EQ(world.robots()[0].joints, scene.robots[0].initial_joints);
  EXPECT_DOUBLE_EQ(world.robots()[0].gripper_opening, 0.08);
}

TEST(WorldStateTest, ObjectInASafeRegionStartsThere) {
  Scene scene = LoadScene(DataDir() / "scenes" / "two_pandas_example.yaml");
  scene.objects[2].X_WO.translation().head<2>() =
      scene.safe_regions[1].X_WS.translation().head<2>();
  const WorldState world(scene);
  EXPECT_EQ(world.objects()[2].status, ObjectStatus::kInSafeRegion);
  EXPECT_EQ(world.objects()[2].safe_slot, "safe_r2");
  EXPECT_STREQ(ObjectStatusName(world.objects()[2].status), "in_safe_region");
}

TEST(WorldStateTest, UnreadableDescriptionIsAConfigError) {
  Scene scene = GenerateClutterScene({});
  scene.robots[0].description_path = "/nonexistent/robot.urdf";
  EXPECT_THROW(WorldState world(scene), ConfigError);
}

}  // namespace
}  // namespace mrtmp::world
