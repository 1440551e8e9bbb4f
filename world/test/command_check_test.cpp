// The command check on its own, without Simbody: what the world refuses before anything
// moves, judged on the spline it would execute.
#include "../src/command_check.h"

#include <gtest/gtest.h>

#include "arm_helpers.h"

namespace mrtmp::world::internal {
namespace {

using testing::Panda;

CommandedArm PandaArm() {
  CommandedArm a;
  a.id = "r1";
  a.model = &Panda();
  for (int j = 0; j < 7; ++j) a.arm_q.push_back(j);
  a.has_gripper = true;
  a.max_width = 0.08;
  a.joints.resize(7);
  a.joints << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  return a;
}

// Joint 1 (index 0) from the arm's pose by `dq` in `seconds`, with the velocity and
// acceleration `v_mid`, `a_mid` at the middle waypoint.
ArmCommand Swing(const CommandedArm& arm, double dq, double seconds, double v_mid, double a_mid) {
  ArmCommand c;
  c.robot_id = "r1";
  for (int j : arm.arm_q) c.joint_names.push_back(arm.model->description().joints[j].name);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 3; ++k) {
    JointWaypoint w{seconds * k / 2, arm.joints, zero, zero};
    w.q[0] += dq * k / 2;
    if (k == 1) {
      w.qd[0] = v_mid;
      w.qdd[0] = a_mid;
    }
    c.waypoints.push_back(w);
  }
  return c;
}

const auto kNoObjects = [](const std::string&) { return false; };

TEST(CommandCheckTest, AMotionWithinTheLimitsPasses) {
  const CommandedArm arm = PandaArm();
  EXPECT_TRUE(CheckCommand(Swing(arm, 0.5, 1.0, 0.75, 0.0), arm, {}, kNoObjects));
}

// Every waypoint within the velocity limit (2.175 rad/s for joint 1), but the spline
// between them is not: the exact range finds the peak.
TEST(CommandCheckTest, TheSplineBetweenWaypointsIsJudged) {
  const CommandedArm arm = PandaArm();
  const auto why = CheckCommand(Swing(arm, 1.0, 0.6, 2.0, 0.0), arm, {}, kNoObjects);
  ASSERT_FALSE(why);
  EXPECT_NE(why.error().find("joint panda_joint1 would move at"), std::string::npos) << why.error();
  // Waypoints inside joint 1's limits (+-2.8973), the spline past the upper one.
  CommandedArm near = arm;
  near.joints[0] = 2.80;
  const auto past = CheckCommand(Swing(near, 0.09, 0.4, 1.2, 0.0), near, {}, kNoObjects);
  ASSERT_FALSE(past);
  EXPECT_NE(past.error().find("outside its limits"), std::string::npos) << past.error();
}

TEST(CommandCheckTest, WhatIsWrongIsNamed) {
  const CommandedArm arm = PandaArm();
  const ArmCommand good = Swing(arm, 0.5, 1.0, 0.75, 0.0);
  ArmCommand c = good;
  c.waypoints[0].q[2] += 0.01;
  EXPECT_NE(CheckCommand(c, arm, {}, kNoObjects)
                .error()
                .find("the first waypoint puts joint panda_joint3"),
            std::string::npos);
  c = good;
  c.waypoints[1].qdd.resize(0);
  EXPECT_NE(
      CheckCommand(c, arm, {}, kNoObjects).error().find("waypoint 1: accelerations given for some"),
      std::string::npos);
  c = good;
  c.gripper.push_back({0.5, true, 0.0, "o3"});
  EXPECT_NE(CheckCommand(c, arm, {}, kNoObjects).error().find("unknown object 'o3'"),
            std::string::npos);
  EXPECT_TRUE(CheckCommand(c, arm, {}, [](const std::string& id) { return id == "o3"; }));
  CommandedArm bare = arm;
  bare.has_gripper = false;
  EXPECT_NE(CheckCommand(c, bare, {}, kNoObjects).error().find("has no gripper"),
            std::string::npos);
}

}  // namespace
}  // namespace mrtmp::world::internal
