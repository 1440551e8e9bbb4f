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

TEST(RobotDescriptionTest, TheRobotYamlAndSrdfLiveBesideTheUrdf) {
  const std::string urdf = ResolveDataUri("mrtmp://robots/panda.urdf", {}).string();
  const RobotDescription panda = LoadRobotDescription(urdf);
  ASSERT_TRUE(panda.config.has_value());
  const RobotConfig& c = panda.Config();
  EXPECT_EQ(c.source, RobotConfigPath(urdf));
  EXPECT_EQ(c.tool_frame, "panda_hand_tcp");
  EXPECT_EQ(c.hand_link, "panda_hand");
  EXPECT_EQ(c.gripper_joints, std::vector<std::string>{"panda_finger_joint1"});
  EXPECT_DOUBLE_EQ(c.open_width, 0.08);
  EXPECT_DOUBLE_EQ(c.closed_width, 0.0);
  EXPECT_EQ(c.grasp_families, (std::vector<std::string>{"side", "top", "lying"}));
  const DynamicLimits& limits = c.limits;
  ASSERT_EQ(limits.max_acceleration.size(), 8u);
  EXPECT_DOUBLE_EQ(limits.max_acceleration[1], 7.5);
  EXPECT_DOUBLE_EQ(limits.max_acceleration[6], 20.0);
  ASSERT_EQ(limits.max_jerk.size(), 8u);
  EXPECT_DOUBLE_EQ(limits.max_jerk[1], 3750);
  EXPECT_TRUE(std::isinf(limits.max_jerk[7]));  // the finger: none published
  EXPECT_FALSE(panda.config_text.empty());

  ASSERT_TRUE(panda.srdf.has_value());
  const Srdf& srdf = *panda.srdf;
  EXPECT_EQ(srdf.robot, "panda");
  ASSERT_NE(srdf.FindGroup("arm"), nullptr);
  ASSERT_EQ(srdf.FindGroup("arm")->chains.size(), 1u);
  EXPECT_EQ(srdf.FindGroup("arm")->chains[0].second, "panda_hand_tcp");
  ASSERT_EQ(srdf.end_effectors.size(), 1u);
  EXPECT_EQ(srdf.end_effectors[0].group, "hand");
  EXPECT_EQ(srdf.end_effectors[0].parent_group, "arm");
  EXPECT_EQ(srdf.disabled.size(), 11u);
  EXPECT_EQ(srdf.disabled.back().reason, "Default");

  // Parsed from the texts the world ships, the same.
  RobotDescription shipped = ParseRobotDescription(panda.urdf_text, "mrtmp://robots/panda.urdf");
  EXPECT_FALSE(shipped.config.has_value());
  EXPECT_THROW(shipped.Config(), ConfigError);
  AddSemantics(shipped, panda.srdf_text, "panda.srdf", panda.config_text, "panda.yaml");
  EXPECT_EQ(shipped.Config().tool_frame, "panda_hand_tcp");
  EXPECT_EQ(shipped.srdf->disabled.size(), 11u);
}

// The ConfigError a broken robot YAML raises: file, field and value named.
ConfigError ConfigErrorOf(const std::string& yaml, const RobotDescription& robot) {
  try {
    ParseRobotConfig(yaml, "arm.yaml", robot);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return ConfigError("", "", "", "");
}

TEST(RobotDescriptionTest, ABrokenRobotYamlNamesFileFieldAndValue) {
  const RobotDescription panda =
      LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string());
  const std::string good = panda.config_text;
  ASSERT_NO_THROW(ParseRobotConfig(good, "arm.yaml", panda));
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string y = good;
    const std::size_t at = y.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return y.replace(at, from.size(), to);
  };
  struct Case {
    std::string yaml, field, value;
  };
  const std::vector<Case> cases = {
      {with("tool_frame: panda_hand_tcp", "tool_frame: tcp"), "tool_frame", "tcp"},
      {with("hand_link: panda_hand", "hand_link: palm"), "hand_link", "palm"},
      {with("joints: [panda_finger_joint1]", "joints: [panda_joint7]"), "gripper.joints[0]",
       "panda_joint7"},
      {with("open_width: 0.08", "open_width: 0.09"), "gripper.open_width", "0.09"},
      {with("closed_width: 0.0", "closed_width: 0.08"), "gripper.closed_width", "0.08"},
      {with("[side, top, lying]", "[side, pinch]"), "grasp_families[1]", "pinch"},
      {with("  panda_joint4: {max_acceleration: 12.5, max_jerk: 6250}\n", ""),
       "limits.panda_joint4", ""},
      {with("max_acceleration: 7.5", "max_acceleration: -7.5"),
       "limits.panda_joint2.max_acceleration", "-7.5"},
      {with("\ntool_frame:", "\ntool_fram:"), "", "tool_fram"},
  };
  for (const Case& c : cases) {
    const ConfigError e = ConfigErrorOf(c.yaml, panda);
    EXPECT_EQ(e.source(), "arm.yaml") << c.field;
    if (!c.field.empty()) {
      EXPECT_EQ(e.field(), c.field) << e.what();
    }
    if (!c.value.empty()) {
      EXPECT_NE(std::string(e.what()).find(c.value), std::string::npos) << e.what();
    }
  }
}

TEST(RobotDescriptionTest, ABrokenSrdfNamesFileElementAndValue) {
  const RobotDescription panda =
      LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string());
  const auto error = [&](const std::string& srdf) -> std::string {
    try {
      RobotDescription r = ParseRobotDescription(panda.urdf_text, "arm.urdf");
      AddSemantics(r, srdf, "arm.srdf", "", "");
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.source(), "arm.srdf") << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no ConfigError for " << srdf;
    return "";
  };
  EXPECT_NE(error("<robot name='panda'><group name='arm'>").find("not valid XML"),
            std::string::npos);
  EXPECT_NE(error("<robot name='ur5e'/>").find("'panda'"), std::string::npos);
  EXPECT_NE(error("<robot name='panda'><disable_collisions link1='panda_link1' "
                  "link2='panda_link9'/></robot>")
                .find("panda_link9"),
            std::string::npos);
  EXPECT_NE(error("<robot name='panda'><end_effector name='hand' parent_link='panda_link8' "
                  "group='gripper'/></robot>")
                .find("gripper"),
            std::string::npos);
  EXPECT_NE(
      error("<robot name='panda'><group name='arm'><joint name='panda_joint9'/></group></robot>")
          .find("panda_joint9"),
      std::string::npos);
  EXPECT_NE(
      error("<robot name='panda'><disable_collisions link1='panda_link1'/></robot>").find("link2"),
      std::string::npos);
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
