// Round trips through the wire: what the world encodes, a reader decodes to the same
// scene, an arm command, a round, a bid, an allocation, progress, motion claims and grants; every status survives; bad messages
// are refused by the check their readers run.
#include "mrtmp/wire/scene_info.h"

#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/wire/convert.h"

namespace mrtmp::wire {
namespace {

void ExpectSamePose(const Pose& a, const Pose& b, const std::string& what) {
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-12) << what;
  EXPECT_LT((a.linear() - b.linear()).norm(), 1e-12) << what;
}

// Two work cells, a fixture of each shape kind, two Pandas per cell.
Scene TwoCells() {
  ClutterOptions o;
  o.cells = 2;
  o.objects = 10;
  o.seed = 4;
  Scene s = GenerateClutterScene(o);
  s.fixtures.push_back({"post", Shape::Cylinder(0.02, 0.3), MakePose({0.1, 0.2, 0.9}, 0, 0, 0.3), {}});
  s.fixtures.push_back({"wall", Shape::Box(0.02, 0.4, 0.2), MakePose({-0.1, 0.0, 0.85}, 0.1, 0, 0), {}});
  return s;
}

TEST(WireTest, TheSceneComesBackAsItWasSent) {
  for (const Scene& scene : {LoadScene(DataDir() / "scenes" / "two_pandas_example.yaml"), TwoCells()}) {
    const msg::SceneInfo info = EncodeScene(scene);
    ASSERT_EQ(CheckSceneInfo(info), "") << scene.name;
    const Scene back = DecodeScene(info);
    EXPECT_EQ(back.name, scene.name);
    EXPECT_EQ(back.source, "world");
    ASSERT_EQ(back.tables.size(), scene.tables.size());
    for (std::size_t i = 0; i < scene.tables.size(); ++i) {
      EXPECT_EQ(back.tables[i].id, scene.tables[i].id);
      ExpectSamePose(back.tables[i].X_WT, scene.tables[i].X_WT, "table");
      EXPECT_EQ(back.tables[i].size_x, scene.tables[i].size_x);
      EXPECT_EQ(back.tables[i].size_y, scene.tables[i].size_y);
      EXPECT_EQ(back.tables[i].thickness, scene.tables[i].thickness);
    }
    ASSERT_EQ(back.robots.size(), scene.robots.size());
    for (std::size_t i = 0; i < scene.robots.size(); ++i) {
      EXPECT_EQ(back.robots[i].id, scene.robots[i].id);
      EXPECT_EQ(back.robots[i].description, scene.robots[i].description);
      EXPECT_EQ(back.robots[i].initial_joints, scene.robots[i].initial_joints);
      ExpectSamePose(back.robots[i].X_WB, scene.robots[i].X_WB, "robot " + scene.robots[i].id);
    }
    // One description entry per distinct reference.
    EXPECT_EQ(info.descriptions().size(), 1u);
    ASSERT_EQ(back.safe_regions.size(), scene.safe_regions.size());
    for (std::size_t i = 0; i < scene.safe_regions.size(); ++i) {
      EXPECT_EQ(back.safe_regions[i].id, scene.safe_regions[i].id);
      ExpectSamePose(back.safe_regions[i].X_WS, scene.safe_regions[i].X_WS, "region");
      EXPECT_EQ(back.safe_regions[i].size_x, scene.safe_regions[i].size_x);
      EXPECT_EQ(back.safe_regions[i].size_y, scene.safe_regions[i].size_y);
    }
    ASSERT_EQ(back.fixtures.size(), scene.fixtures.size());
    for (std::size_t i = 0; i < scene.fixtures.size(); ++i) {
      EXPECT_EQ(back.fixtures[i].id, scene.fixtures[i].id);
      EXPECT_EQ(back.fixtures[i].shape.kind, scene.fixtures[i].shape.kind);
      EXPECT_EQ(back.fixtures[i].shape.box_size, scene.fixtures[i].shape.box_size);
      EXPECT_EQ(back.fixtures[i].shape.radius, scene.fixtures[i].shape.radius);
      EXPECT_EQ(back.fixtures[i].shape.length, scene.fixtures[i].shape.length);
      ExpectSamePose(back.fixtures[i].X_WF, scene.fixtures[i].X_WF, "fixture");
    }
    EXPECT_EQ(back.targets, scene.targets);
    // Objects travel on their own topic: ids and cells only.
    EXPECT_TRUE(back.objects.empty());
    ASSERT_EQ(info.object_ids().size(), scene.objects.size());
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      EXPECT_EQ(info.object_ids()[i].to_string(), scene.objects[i].id);
      EXPECT_EQ(info.object_cells()[i].to_string(),
                scene.NearestTable(scene.objects[i].X_WO.translation().head<2>()).id);
    }
    EXPECT_EQ(info.fixed_digest().to_string(), FixedSceneDigest(scene));
  }
}

// A command with velocities and accelerations, and one with positions only (the world
// then fills the rest): every field comes back, empty ones empty.
TEST(WireTest, AnArmCommandComesBackAsItWasSent) {
  ArmCommand full;
  full.robot_id = "r2";
  full.epoch = 1'234'567'890'123ull;
  full.request_id = 42;
  full.world_version = 977;
  full.joint_names = {"panda_joint1", "panda_joint2"};
  for (int k = 0; k < 3; ++k) {
    JointWaypoint w;
    w.time = 0.02 * k;
    w.q = Eigen::Vector2d(0.1 * k, -0.3 + k);
    w.qd = Eigen::Vector2d(k == 1 ? 0.5 : 0.0, 0.0);
    w.qdd = Eigen::Vector2d(k == 1 ? -2.5 : 0.0, 1e-9);
    full.waypoints.push_back(w);
  }
  full.gripper = {{0.02, true, 0.0, "o7"}, {0.04, false, 0.08, ""}};
  ArmCommand bare = full;
  for (auto& w : bare.waypoints) w.qd = w.qdd = Eigen::VectorXd();
  for (const ArmCommand& a : {full, bare}) {
    const ArmCommand b = DecodeCommand(EncodeCommand(a));
    EXPECT_EQ(b.robot_id, a.robot_id);
    EXPECT_EQ(b.epoch, a.epoch);
    EXPECT_EQ(b.request_id, a.request_id);
    EXPECT_EQ(b.world_version, a.world_version);
    EXPECT_EQ(b.joint_names, a.joint_names);
    ASSERT_EQ(b.waypoints.size(), a.waypoints.size());
    for (std::size_t k = 0; k < a.waypoints.size(); ++k) {
      EXPECT_EQ(b.waypoints[k].time, a.waypoints[k].time);
      EXPECT_EQ(b.waypoints[k].q, a.waypoints[k].q);
      EXPECT_EQ(b.waypoints[k].qd, a.waypoints[k].qd);
      EXPECT_EQ(b.waypoints[k].qdd, a.waypoints[k].qdd);
    }
    ASSERT_EQ(b.gripper.size(), a.gripper.size());
    for (std::size_t k = 0; k < a.gripper.size(); ++k) {
      EXPECT_EQ(b.gripper[k].time, a.gripper[k].time);
      EXPECT_EQ(b.gripper[k].close, a.gripper[k].close);
      EXPECT_EQ(b.gripper[k].width, a.gripper[k].width);
      EXPECT_EQ(b.gripper[k].object_id, a.gripper[k].object_id);
    }
  }
}

TEST(WireTest, AnAllocationComesBackAsItWasSent) {
  AssignmentSet set;
  set.round = 3;
  set.epoch = 7;
  set.mode = "optimal";
  set.items.push_back({"t1", "r2", 0, AssignmentItem::Kind::kClear, {"o1", "o2"}, 0.25, 5});
  set.items.push_back({"t1", "r1", 0, AssignmentItem::Kind::kPick, {"o3"}, 0.5, 7});
  set.items.push_back({"t2", "r1", 1, AssignmentItem::Kind::kPick, {}, 1.0, 7});
  set.unallocatable = {"t3"};
  EXPECT_EQ(DecodeAssignment(EncodeAssignment(set)), set);
  // An item that carries no epoch of its own is the set's.
  msg::AssignmentSet m = EncodeAssignment(set);
  m.items()[0].allocation_epoch(0);
  EXPECT_EQ(DecodeAssignment(m).items[0].epoch, 7u);
}

TEST(WireTest, ARoundABidAndProgressComeBackAsTheyWereSent) {
  const RoundAnnouncement round{4, {"t1", "t2"}, {"r1", "r2"}, 15.0, "cell2"};
  EXPECT_EQ(DecodeAnnouncement(EncodeAnnouncement(round)), round);
  ObstacleBid bid{4, "r1", 99, "t1", true, 1.4, -1.2, {"o1", "o7"},
                  {{0.1, 0.2}, {0.3, -0.4}, {-0.5, 0.6}}, 0.11, ""};
  EXPECT_EQ(DecodeBid(EncodeBid(bid)), bid);
  bid.feasible = false;
  bid.reason = std::string(300, 'x');  // cut to the message's bound
  EXPECT_EQ(DecodeBid(EncodeBid(bid)).reason, std::string(256, 'x'));
  using S = TaskProgressReport::State;
  for (S state : {S::kQueued, S::kActive, S::kRearranging, S::kPicked, S::kFailed, S::kReleased}) {
    const TaskProgressReport p{"t1", "r2", 3, state, {"o1", "o2"}, 4, "why"};
    EXPECT_EQ(DecodeProgress(EncodeProgress(p)), p);
  }
}

TEST(WireTest, MotionClaimsAndGrantsComeBackAsTheyWereSent) {
  MotionClaim c;
  c.ref = {"r3", 9'876'543'210ull, 17};
  c.stamp = 123'456;
  c.released = false;
  c.executing = true;
  c.valid_from = 1.25;
  c.valid_until = 7.5;
  c.world_version = 4321;
  c.boxes = {{Eigen::Vector3d(-0.1, -0.2, 0.75), Eigen::Vector3d(0.3, 0.1, 1.2)},
             {Eigen::Vector3d(0.5, 0.5, 0.8), Eigen::Vector3d(0.6, 0.7, 0.9)}};
  const MotionClaim d = DecodeClaim(EncodeClaim(c));
  EXPECT_EQ(d.ref, c.ref);
  EXPECT_EQ(d.stamp, c.stamp);
  EXPECT_EQ(d.released, c.released);
  EXPECT_EQ(d.executing, c.executing);
  EXPECT_EQ(d.valid_from, c.valid_from);
  EXPECT_EQ(d.valid_until, c.valid_until);
  EXPECT_EQ(d.world_version, c.world_version);
  ASSERT_EQ(d.boxes.size(), c.boxes.size());
  for (std::size_t k = 0; k < c.boxes.size(); ++k) {
    EXPECT_EQ(d.boxes[k].min(), c.boxes[k].min());
    EXPECT_EQ(d.boxes[k].max(), c.boxes[k].max());
  }
  EXPECT_EQ(CheckClaim(EncodeClaim(c)), "");
  c.boxes[1].max().y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(CheckClaim(EncodeClaim(c)), "");

  MotionGrants g;
  g.robot = "r1";
  g.epoch = 55;
  g.clock = 999;
  g.grants = {{"r2", 7, 3}, {"r3", 9'876'543'210ull, 17}};
  const MotionGrants h = DecodeGrants(EncodeGrants(g));
  EXPECT_EQ(h.robot, g.robot);
  EXPECT_EQ(h.epoch, g.epoch);
  EXPECT_EQ(h.clock, g.clock);
  EXPECT_EQ(h.grants, g.grants);
}

TEST(WireTest, EveryObjectStatusComesBack) {
  for (ObjectStatus s : {ObjectStatus::kOnTable, ObjectStatus::kHeld, ObjectStatus::kInSafeRegion,
                         ObjectStatus::kFallen}) {
    EXPECT_EQ(DecodeStatus(EncodeStatus(s)), s) << ObjectStatusName(s);
  }
}

TEST(WireTest, FieldsComeBack) {
  const Pose X = MakePose({0.3, -0.2, 1.1}, 0.4, -0.2, 2.5);
  msg::Pose m;
  PoseToMsg(X, m);
  EXPECT_EQ(CheckPose(m), "");
  ExpectSamePose(PoseFromMsg(m), X, "pose");
  for (const Shape& s : {Shape::Box(0.1, 0.2, 0.3), Shape::Cylinder(0.03, 0.12)}) {
    msg::Shape ms;
    ShapeToMsg(s, ms);
    EXPECT_EQ(CheckShape(ms), "");
    const Shape back = ShapeFromMsg(ms);
    EXPECT_EQ(back.kind, s.kind);
    EXPECT_EQ(back.box_size, s.box_size);
    EXPECT_EQ(back.radius, s.radius);
    EXPECT_EQ(back.length, s.length);
  }
}

// What the readers' check refuses never reaches DecodeScene: a description index out of
// range, a NaN pose, a shape of no kind, no table.
TEST(WireTest, TheCheckRefusesWhatDecodingCouldNotRead) {
  const msg::SceneInfo good = EncodeScene(TwoCells());
  msg::SceneInfo bad = good;
  bad.robots()[1].description_index(7);
  EXPECT_NE(CheckSceneInfo(bad).find("names description 7 of 1"), std::string::npos);
  bad = good;
  bad.fixtures()[0].pose().position().x(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(CheckSceneInfo(bad).find("NaN"), std::string::npos);
  bad = good;
  bad.fixtures()[1].shape().kind(static_cast<msg::ShapeKind>(9));
  EXPECT_NE(CheckSceneInfo(bad).find("unknown shape kind 9"), std::string::npos);
  bad = good;
  bad.tables().clear();
  EXPECT_EQ(CheckSceneInfo(bad), "no table");
  bad = good;
  bad.safe_regions()[0].pose().orientation().w(3);
  EXPECT_NE(CheckSceneInfo(bad).find("unit quaternion"), std::string::npos);
}

}  // namespace
}  // namespace mrtmp::wire
