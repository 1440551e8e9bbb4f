#include "mrtmp/common/robot_description.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"

namespace mrtmp {
namespace {

TEST(RobotDescriptionTest, PandaHasSevenArmJointsAndOneFinger) {
  const RobotDescription panda =
      LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string());
  EXPECT_EQ(panda.name, "panda");
  ASSERT_EQ(panda.joints.size(), 8u);  // the second finger mimics the first
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(panda.joints[i].name, "panda_joint" + std::to_string(i + 1));
    EXPECT_EQ(panda.joints[i].type, ActuatedJoint::Type::kRevolute);
  }
  EXPECT_EQ(panda.joints[7].name, "panda_finger_joint1");
  EXPECT_EQ(panda.joints[7].type, ActuatedJoint::Type::kPrismatic);
  // Published limits (panda-facts.md).
  EXPECT_DOUBLE_EQ(panda.joints[3].lower, -3.0718);
  EXPECT_DOUBLE_EQ(panda.joints[3].upper, -0.0698);
  EXPECT_DOUBLE_EQ(panda.joints[5].upper, 3.7525);
  EXPECT_DOUBLE_EQ(panda.joints[4].velocity, 2.61);
  EXPECT_DOUBLE_EQ(panda.joints[7].upper, 0.04);
  EXPECT_EQ(panda.JointIndex("panda_joint6"), 5);
  EXPECT_EQ(panda.JointIndex("nope"), -1);
  // Both fingers open 4 cm: 8 cm between them.
  EXPECT_DOUBLE_EQ(GripperOpening(panda, {0, 0, 0, -1, 0, 1, 0, 0.04}), 0.08);
}

TEST(RobotDescriptionTest, DynamicLimitsLiveBesideTheUrdf) {
  const std::string urdf = ResolveDataUri("mrtmp://robots/panda.urdf", {}).string();
  const RobotDescription panda = LoadRobotDescription(urdf);
  const auto limits = LoadDynamicLimits(AccelerationLimitsPath(urdf), panda);
  ASSERT_EQ(limits.max_acceleration.size(), 8u);
  EXPECT_DOUBLE_EQ(limits.max_acceleration[1], 7.5);
  EXPECT_DOUBLE_EQ(limits.max_acceleration[6], 20.0);
  ASSERT_EQ(limits.max_jerk.size(), 8u);
  EXPECT_DOUBLE_EQ(limits.max_jerk[1], 3750);
  EXPECT_TRUE(std::isinf(limits.max_jerk[7]));  // the finger: none published
  EXPECT_THROW(LoadDynamicLimits("/nonexistent.limits.yaml", panda), ConfigError);
}

TEST(RobotDescriptionTest, BadUrdfNamesTheSource) {
  try {
    ParseRobotDescription(
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
        "<parent link='a'/><child link='missing'/></joint></robot>",
        "broken.urdf");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), "broken.urdf");
  }
  EXPECT_THROW(ParseRobotDescription("not xml", "x.urdf"), ConfigError);
  EXPECT_THROW(LoadRobotDescription("/nonexistent/robot.urdf"), ConfigError);
}

TEST(RobotDescriptionTest, RevoluteJointWithoutLimitsIsRejected) {
  const std::string urdf =
      "<robot name='x'><link name='a'/><link name='b'/>"
      "<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
      "<axis xyz='0 0 1'/></joint></robot>";
  EXPECT_THROW(ParseRobotDescription(urdf, "x.urdf"), ConfigError);
}

}  // namespace
}  // namespace mrtmp
