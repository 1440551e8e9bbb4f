// Round trips through the wire: what one role encodes, another decodes to the same scene,
// object, arm, world clock, arm command and result, contact, round, bid, allocation and
// its acknowledgement, progress, target request and reply, agent and run status, motion
// claims and grants; every status survives; bad messages are refused by
// the check their readers run.
#include "mrtmp/wire/scene_info.h"

#include "mrtmp/wire/allocation.h"
#include "mrtmp/wire/execution.h"
#include "mrtmp/wire/motion_claims.h"
#include "mrtmp/wire/run_status.h"
#include "mrtmp/wire/world_state.h"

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

// What the world adds to the scene for the agents (digests, each cell's reads, the URDF
// texts) comes back in the served scene.
TEST(WireTest, TheServedSceneCarriesEachCellsReadsAndTheDescriptions) {
  const Scene scene = TwoCells();
  msg::SceneInfo info = EncodeScene(scene);
  info.scene_digest("d-all");
  info.fixed_digest("f-all");
  info.first_version(9);
  info.tables()[0].scene_digest("d-1");
  info.tables()[0].fixed_digest("f-1");
  info.tables()[0].object_count(10);
  info.tables()[0].simulated_with().push_back(scene.tables[1].id);
  info.descriptions()[0].urdf("<robot name='x'/>");
  info.descriptions()[0].srdf("<robot name='x'/>");
  info.descriptions()[0].config("tool_frame: t");
  info.robots()[2].meets().push_back("r3");
  info.robots()[2].meets().push_back("r4");
  ASSERT_TRUE(CheckSceneInfo(info));
  const ServedScene s = DecodeServedScene(info);
  EXPECT_EQ(s.statics.robots.size(), scene.robots.size());
  EXPECT_EQ(s.object_ids.size(), scene.objects.size());
  EXPECT_EQ(s.digest, "d-all");
  EXPECT_EQ(s.fixed_digest, "f-all");
  EXPECT_EQ(s.first_version, 9u);
  ASSERT_EQ(s.cells.size(), 2u);
  EXPECT_EQ(s.cells[0].id, scene.tables[0].id);
  EXPECT_EQ(s.cells[0].digest, "d-1");
  EXPECT_EQ(s.cells[0].fixed_digest, "f-1");
  EXPECT_EQ(s.cells[0].objects, 10u);
  EXPECT_EQ(s.cells[0].simulated_with, std::vector<std::string>{scene.tables[1].id});
  EXPECT_TRUE(s.cells[1].simulated_with.empty());
  ASSERT_EQ(s.descriptions.size(), scene.robots.size());
  EXPECT_EQ(s.descriptions.at("r3").uri, scene.robots[2].description);
  EXPECT_EQ(s.descriptions.at("r3").urdf, "<robot name='x'/>");
  EXPECT_EQ(s.descriptions.at("r3").srdf, "<robot name='x'/>");
  EXPECT_EQ(s.descriptions.at("r3").config, "tool_frame: t");
  ASSERT_EQ(s.meets.size(), 1u);  // the others: every robot
  EXPECT_EQ(s.meets.at("r3"), (std::vector<std::string>{"r3", "r4"}));
}

TEST(WireTest, TheSceneComesBackAsItWasSent) {
  for (const Scene& scene : {LoadScene(DataDir() / "scenes" / "two_pandas_example.yaml"), TwoCells()}) {
    const msg::SceneInfo info = EncodeScene(scene);
    ASSERT_TRUE(CheckSceneInfo(info)) << scene.name;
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
  EXPECT_TRUE(CheckClaim(EncodeClaim(c)));
  c.boxes[1].max().y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(CheckClaim(EncodeClaim(c)));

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

TEST(WireTest, AnObjectComesBackAsItWasSent) {
  ObjectRecord r;
  r.object.id = "o12";
  r.object.shape = Shape::Cylinder(0.03, 0.12);
  r.object.X_WO = MakePose({0.3, -0.2, 0.8}, 0.1, 0.2, -1.3);
  r.object.mass = 0.35;
  r.status = ObjectStatus::kInSafeRegion;
  r.held_by = "";
  r.safe_slot = "left/3";
  r.is_target = true;
  r.version = 9'000'000'001ull;
  const msg::ObjectState m = EncodeObject(r);
  ASSERT_TRUE(CheckObject(m));
  const ObjectRecord b = DecodeObject(m);
  EXPECT_EQ(b.object.id, r.object.id);
  EXPECT_EQ(b.object.shape.kind, r.object.shape.kind);
  EXPECT_EQ(b.object.shape.radius, r.object.shape.radius);
  EXPECT_EQ(b.object.shape.length, r.object.shape.length);
  ExpectSamePose(b.object.X_WO, r.object.X_WO, "object");
  EXPECT_EQ(b.object.mass, r.object.mass);
  EXPECT_EQ(b.status, r.status);
  EXPECT_EQ(b.held_by, r.held_by);
  EXPECT_EQ(b.safe_slot, r.safe_slot);
  EXPECT_EQ(b.is_target, r.is_target);
  EXPECT_EQ(b.version, r.version);

  r.status = ObjectStatus::kHeld;
  r.held_by = "r2";
  r.object.shape = Shape::Box(0.05, 0.06, 0.07);
  const ObjectRecord held = DecodeObject(EncodeObject(r));
  EXPECT_EQ(held.status, ObjectStatus::kHeld);
  EXPECT_EQ(held.held_by, "r2");
  EXPECT_EQ(held.object.shape.box_size, r.object.shape.box_size);

  // What the agents' check refuses: no id, a shape of no kind, a NaN pose.
  msg::ObjectState bad = m;
  bad.object_id("");
  EXPECT_EQ(CheckObject(bad).error(), "empty object id");
  bad = m;
  bad.shape().kind(static_cast<msg::ShapeKind>(9));
  EXPECT_NE(CheckObject(bad).error().find("unknown shape kind 9"), std::string::npos);
  bad = m;
  bad.pose().orientation().x(std::numeric_limits<double>::infinity());
  EXPECT_NE(CheckObject(bad).error().find("NaN or infinite"), std::string::npos);
}

TEST(WireTest, AnArmAndTheWorldClockComeBackAsTheyWereSent) {
  for (RobotActivity activity :
       {RobotActivity::kIdle, RobotActivity::kExecuting, RobotActivity::kStopped}) {
    ArmReport a;
    a.robot_id = "r3";
    a.joint_names = {"panda_joint1", "panda_joint2", "panda_finger_joint1"};
    a.positions = {0.1, -0.7, 0.04};
    a.velocities = {0.0, 0.25, -0.01};
    a.gripper_width = 0.08;
    a.held_object = activity == RobotActivity::kExecuting ? "o4" : "";
    a.activity = activity;
    a.active_request = 17;
    a.world_version = 123;
    a.sim_time = 45.125;
    const ArmReport b = DecodeArm(EncodeArm(a));
    EXPECT_EQ(b.robot_id, a.robot_id);
    EXPECT_EQ(b.joint_names, a.joint_names);
    EXPECT_EQ(b.positions, a.positions);
    EXPECT_EQ(b.velocities, a.velocities);
    EXPECT_EQ(b.gripper_width, a.gripper_width);
    EXPECT_EQ(b.held_object, a.held_object);
    EXPECT_EQ(b.activity, a.activity);
    EXPECT_EQ(b.active_request, a.active_request);
    EXPECT_EQ(b.world_version, a.world_version);
    EXPECT_EQ(b.sim_time, a.sim_time);
  }
  msg::RobotState odd = EncodeArm({});
  odd.activity(static_cast<msg::RobotActivity>(7));
  EXPECT_EQ(DecodeArm(odd).activity, RobotActivity::kStopped) << "an unknown activity";

  WorldClock c;
  c.world_version = 88;
  c.sim_time = 12.5;
  c.time_scale = 0;
  c.object_count = 64;
  c.safe_slots_taken = {{"left", "left/0", "o3"}, {"right", "right/2", "o9"}};
  const WorldClock d = DecodeClock(EncodeClock(c));
  EXPECT_EQ(d.world_version, c.world_version);
  EXPECT_EQ(d.sim_time, c.sim_time);
  EXPECT_EQ(d.time_scale, c.time_scale);
  EXPECT_EQ(d.object_count, c.object_count);
  ASSERT_EQ(d.safe_slots_taken.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(d.safe_slots_taken[i].region_id, c.safe_slots_taken[i].region_id);
    EXPECT_EQ(d.safe_slots_taken[i].slot_id, c.safe_slots_taken[i].slot_id);
    EXPECT_EQ(d.safe_slots_taken[i].object_id, c.safe_slots_taken[i].object_id);
  }
}

void ExpectSameContact(const ContactEvent& b, const ContactEvent& a) {
  EXPECT_EQ(b.robot_id, a.robot_id);
  EXPECT_EQ(b.request_id, a.request_id);
  EXPECT_EQ(b.body_a, a.body_a);
  EXPECT_EQ(b.body_b, a.body_b);
  EXPECT_EQ(b.time, a.time);
  EXPECT_EQ(b.depth, a.depth);
  EXPECT_EQ(b.p_W, a.p_W);
}

TEST(WireTest, AResultAndAContactComeBackAsTheyWereSent) {
  const ContactEvent contact{"r1", 5, "r1/panda_hand", "o7", 3.25, 0.004, {0.1, -0.2, 0.83}};
  ExpectSameContact(DecodeCollision(EncodeCollision(contact)), contact);
  for (ExecStatus status : {ExecStatus::kDone, ExecStatus::kRejected, ExecStatus::kAborted}) {
    ExecResult r;
    r.robot_id = "r1";
    r.epoch = 1'234'567'890'123ull;
    r.request_id = 5;
    r.status = status;
    r.reason = status == ExecStatus::kDone ? "" : "joint 3 beyond its limit";
    r.execution_time = 2.75;
    r.contacts = {contact, contact};
    r.contacts[1].body_b = "table";
    r.world_version = 31;
    const ExecResult b = DecodeResult(EncodeResult(r));
    EXPECT_EQ(b.robot_id, r.robot_id);
    EXPECT_EQ(b.epoch, r.epoch);
    EXPECT_EQ(b.request_id, r.request_id);
    EXPECT_EQ(b.status, r.status) << ExecStatusName(status);
    EXPECT_EQ(b.reason, r.reason);
    EXPECT_EQ(b.execution_time, r.execution_time);
    ASSERT_EQ(b.contacts.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) ExpectSameContact(b.contacts[i], r.contacts[i]);
    EXPECT_EQ(b.world_version, r.world_version);
  }
  // The message's bounds: the reason cut at 512 characters, the first 1024 contacts kept.
  ExecResult big;
  big.status = ExecStatus::kAborted;
  big.reason = std::string(600, 'x');
  big.contacts.assign(1100, contact);
  big.contacts[1023].depth = 0.5;
  const ExecResult cut = DecodeResult(EncodeResult(big));
  EXPECT_EQ(cut.reason, std::string(512, 'x'));
  ASSERT_EQ(cut.contacts.size(), 1024u);
  EXPECT_EQ(cut.contacts.back().depth, 0.5);
  msg::ExecutionResult odd = EncodeResult({});
  odd.status(static_cast<msg::ExecutionStatus>(5));
  EXPECT_EQ(DecodeResult(odd).status, ExecStatus::kAborted) << "an unknown status";
}

TEST(WireTest, AnAcknowledgementAndATargetRequestComeBackAsTheyWereSent) {
  const AssignmentAcknowledgement ack{"r4", 77, 12};
  EXPECT_EQ(DecodeAck(EncodeAck(ack)), ack);
  const TargetRequestMessage request{"00000000deadbeef", {"o3", "o17", "o40"}};
  EXPECT_EQ(DecodeTargetRequest(EncodeTargetRequest(request)), request);
  const TargetReplyMessage reply{"00000000deadbeef", {"o3"}, {{"o17", "already picked"},
                                                             {"o40", std::string(300, 'y')}}};
  const TargetReplyMessage back = DecodeTargetReply(EncodeTargetReply(reply));
  EXPECT_EQ(back.request_id, reply.request_id);
  EXPECT_EQ(back.accepted, reply.accepted);
  ASSERT_EQ(back.refused.size(), 2u);
  EXPECT_EQ(back.refused[0], reply.refused[0]);
  EXPECT_EQ(back.refused[1].second, std::string(255, 'y')) << "cut at its bound";
  msg::TargetReply short_of_reasons = EncodeTargetReply(reply);
  short_of_reasons.reasons().pop_back();
  EXPECT_EQ(DecodeTargetReply(short_of_reasons).refused[1].second, "no reason given");
}

TEST(WireTest, TheAgentAndRunStatusComeBackAsTheyWereSent) {
  for (AgentActivity activity :
       {AgentActivity::kStarting, AgentActivity::kWaiting, AgentActivity::kReady,
        AgentActivity::kBidding, AgentActivity::kPlanning, AgentActivity::kExecuting,
        AgentActivity::kFailed, AgentActivity::kStopping}) {
    const AgentStatusReport s{"r2", 9'876'543'210ull, activity, true, "a1b2c3", 55, 64, 3, "o8",
                              4242, "cell-host"};
    EXPECT_EQ(DecodeAgentStatus(EncodeAgentStatus(s)), s) << AgentActivityName(activity);
  }
  msg::AgentStatus odd_agent = EncodeAgentStatus({});
  odd_agent.activity(static_cast<msg::AgentActivity>(40));
  EXPECT_EQ(DecodeAgentStatus(odd_agent).activity, AgentActivity::kFailed);

  for (RunPhase phase : {RunPhase::kWaitingForWorld, RunPhase::kWaitingForAgents,
                         RunPhase::kAnnounced, RunPhase::kAllocated, RunPhase::kFinished}) {
    const RunStatusReport s{phase, phase == RunPhase::kFinished, "2 of 2 targets picked", 4, 6,
                            {"r1", "r2"}, {"o8"}, {"o15"}};
    EXPECT_EQ(DecodeRunStatus(EncodeRunStatus(s)), s) << RunPhaseName(phase);
  }
  msg::RunStatus odd_run = EncodeRunStatus({});
  odd_run.state(static_cast<msg::RunState>(40));
  EXPECT_EQ(DecodeRunStatus(odd_run).phase, RunPhase::kFinished);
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
  EXPECT_TRUE(CheckPose(m));
  ExpectSamePose(PoseFromMsg(m), X, "pose");
  for (const Shape& s : {Shape::Box(0.1, 0.2, 0.3), Shape::Cylinder(0.03, 0.12)}) {
    msg::Shape ms;
    ShapeToMsg(s, ms);
    EXPECT_TRUE(CheckShape(ms));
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
  EXPECT_NE(CheckSceneInfo(bad).error().find("names description 7 of 1"), std::string::npos);
  bad = good;
  bad.fixtures()[0].pose().position().x(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(CheckSceneInfo(bad).error().find("NaN"), std::string::npos);
  bad = good;
  bad.fixtures()[1].shape().kind(static_cast<msg::ShapeKind>(9));
  EXPECT_NE(CheckSceneInfo(bad).error().find("unknown shape kind 9"), std::string::npos);
  bad = good;
  bad.tables().clear();
  EXPECT_EQ(CheckSceneInfo(bad).error(), "no table");
  bad = good;
  bad.safe_regions()[0].pose().orientation().w(3);
  EXPECT_NE(CheckSceneInfo(bad).error().find("unit quaternion"), std::string::npos);
}

}  // namespace
}  // namespace mrtmp::wire
