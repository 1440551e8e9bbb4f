#include "mrtmp/world/target_ownership.h"

#include <gtest/gtest.h>

namespace mrtmp::world {
namespace {

TEST(TargetOwnershipTest, AReallocatedTargetIsRefusedToItsFormerRobotOnly) {
  TargetOwnership o;
  EXPECT_TRUE(o.MayGrasp("r1", "t1")) << "nothing known yet: nothing refused";
  o.OnAllocation(1, {{"t1", "r1"}, {"t2", "r2"}});
  EXPECT_TRUE(o.MayGrasp("r1", "t1"));
  EXPECT_TRUE(o.MayGrasp("r1", "t2")) << "another robot's target, moved as a blocker";
  EXPECT_TRUE(o.MayGrasp("r1", "b1")) << "not a target at all";
  // r1 was cut off; t1 went to r2.
  o.OnAllocation(2, {{"t1", "r2"}, {"t2", "r2"}});
  ASSERT_FALSE(o.MayGrasp("r1", "t1"));
  EXPECT_EQ(o.MayGrasp("r1", "t1").error(),
            "target 't1' was reallocated to 'r2' (allocation epoch 2)");
  EXPECT_TRUE(o.MayGrasp("r2", "t1"));
  EXPECT_TRUE(o.MayGrasp("r1", "t2"));
  // An older epoch arriving late changes nothing.
  o.OnAllocation(1, {{"t1", "r1"}});
  EXPECT_FALSE(o.MayGrasp("r1", "t1"));
  EXPECT_EQ(o.epoch(), 2u);
  // Given back to r1 later, it may pick it again; a target dropped from the allocation is
  // refused to everyone who had it.
  o.OnAllocation(3, {{"t1", "r1"}});
  EXPECT_TRUE(o.MayGrasp("r1", "t1"));
  ASSERT_FALSE(o.MayGrasp("r2", "t2"));
  EXPECT_EQ(o.MayGrasp("r2", "t2").error(),
            "target 't2' was reallocated away (allocation epoch 3)");
  // Through the world's journal: the restored one refuses the same.
  TargetOwnership restored;
  restored.FromJson(nlohmann::json::parse(o.ToJson().dump()));
  EXPECT_EQ(restored.epoch(), 3u);
  EXPECT_EQ(restored.MayGrasp("r2", "t2").error(), o.MayGrasp("r2", "t2").error());
  EXPECT_TRUE(restored.MayGrasp("r1", "t1"));
}

}  // namespace
}  // namespace mrtmp::world
