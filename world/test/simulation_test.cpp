#include "mrtmp/world/simulation.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "../src/contact_monitor.h"
#include "../src/shards.h"
#include "arm_helpers.h"
#include "mrtmp/common/joint_spline.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::world {
namespace {

using testing::CommandBuilder;
using testing::TopDown;

Scene Example() { return LoadScene(DataDir() / "scenes" / "two_pandas_example.yaml"); }

SceneObject Can(const std::string& id, double x, double y) {
  SceneObject o;
  o.id = id;
  o.shape = Shape::Cylinder(0.03, 0.12);
  o.X_WO = MakePose({x, y, 0.81}, 0, 0, 0);
  o.mass = 0.2;
  return o;
}

// Runs the simulation to time t in steps of a 30 Hz publisher, collecting every event.
struct Runner {
  WorldState& state;
  Simulation& sim;
  SimEvents all;
  void To(double t) {
    while (sim.time() < t - 1e-9) {
      SimEvents e;
      sim.AdvanceTo(std::min(t, sim.time() + 1.0 / 30), e);
      for (auto& r : e.results) all.results.push_back(r);
      for (auto& c : e.contacts) all.contacts.push_back(c);
    }
  }
  // The next result of `robot` not returned before: runs until it arrives or `timeout` s
  // of simulated time pass.
  std::optional<ExecResult> Until(const std::string& robot, double timeout = 60) {
    const double end = sim.time() + timeout;
    while (true) {
      for (std::size_t& i = cursor[robot]; i < all.results.size(); ++i) {
        if (all.results[i].robot_id == robot) return all.results[i++];
      }
      if (sim.time() >= end) return std::nullopt;
      To(sim.time() + 1.0 / 30);
    }
  }
  std::map<std::string, std::size_t> cursor;
  const ObjectRecord& Object(const std::string& id) const {
    return state.objects()[state.ObjectIndex(id)];
  }
  Eigen::VectorXd Joints(const std::string& robot) const {
    const auto& j = state.robots()[state.RobotIndex(robot)].joints;
    return Eigen::Map<const Eigen::VectorXd>(j.data(), static_cast<Eigen::Index>(j.size()));
  }
  CommandBuilder Command(const std::string& robot, std::uint64_t request) const {
    const auto& r = state.robots()[state.RobotIndex(robot)];
    return std::move(
        CommandBuilder(robot, r.robot.X_WB, Joints(robot), request).Version(state.version()));
  }
};

// The example scene with only `objects` on the table, simulated for `settle` s.
struct Table {
  explicit Table(std::vector<SceneObject> objects, const SimulationOptions& options = {},
                 double settle = 0.5)
      : state(WithObjects(std::move(objects))), sim(state, options), run{state, sim, {}, {}} {
    run.To(settle);
  }
  static Scene WithObjects(std::vector<SceneObject> objects) {
    Scene scene = Example();
    scene.targets = {objects.front().id};
    scene.objects = std::move(objects);
    return scene;
  }
  WorldState state;
  Simulation sim;
  Runner run;
};

double Drift(const Pose& a, const Pose& b) { return (a.translation() - b.translation()).norm(); }
double Turn(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

class ObjectsAtRest : public ::testing::TestWithParam<bool> {};

// Objects at rest stay at rest over 60 s of simulated time, with every object in the
// dynamics (no sleeping) and with sleeping.
TEST_P(ObjectsAtRest, StayWithinAMillimetre) {
  const Scene scene = Example();
  WorldState state(scene);
  SimulationOptions o;
  o.sleeping = GetParam();
  Simulation sim(state, o);
  Runner run{state, sim, {}, {}};
  run.To(60);
  EXPECT_NEAR(sim.time(), 60, 1e-9);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const auto& r = state.objects()[i];
    EXPECT_LT(Drift(r.object.X_WO, scene.objects[i].X_WO), 1e-3) << r.object.id;
    EXPECT_LT(Turn(r.object.X_WO, scene.objects[i].X_WO), 0.01) << r.object.id;
    EXPECT_EQ(r.status, ObjectStatus::kOnTable) << r.object.id;
  }
  EXPECT_TRUE(run.all.contacts.empty());
  if (GetParam()) {
    EXPECT_EQ(sim.stats().awake_objects, 0) << "settled objects sleep";
    EXPECT_FALSE(sim.Active());
  } else {
    EXPECT_EQ(sim.stats().awake_objects, static_cast<int>(scene.objects.size()));
  }
}

INSTANTIATE_TEST_SUITE_P(Sleeping, ObjectsAtRest, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "Sleeping" : "AllAwake"; });

TEST(SimulationTest, DroppedObjectFallsAndSettles) {
  Scene scene = Example();
  scene.objects[2].X_WO.translation().z() += 0.03;
  WorldState state(scene);
  Simulation sim(state);
  Runner run{state, sim, {}, {}};
  run.To(2);
  const Pose& X = state.objects()[2].object.X_WO;
  EXPECT_NEAR(X.translation().z(), 0.81, 2e-3);
  EXPECT_LT(TiltOf(X.linear()), 0.02);
  EXPECT_EQ(sim.stats().awake_objects, 0);
}

// Grasp, lift, carry to a safe-region slot, set down, release: the object moves with
// the hand and stays where it was put.
TEST(SimulationTest, GraspLiftAndPlaceInASafeRegion) {
  Table t({Can("c1", -0.25, -0.2)});
  auto& [state, sim, run] = t;
  const auto slots = SafeSlots(state.scene().safe_regions[0]);
  const Eigen::Vector3d slot = slots[4];
  // The tool 4.5 cm above the can's centre: the pads hold its upper half and the hand
  // clears its top.
  const double grip = 0.045;
  const double place_z = slot.z() + 0.003 + 0.06 + grip;
  auto cmd = run.Command("r1", 1)
                 .JointMoveTo(TopDown({-0.25, -0.2, 0.81 + grip + 0.1}))
                 .LineTo(TopDown({-0.25, -0.2, 0.81 + grip}))
                 .Gripper(true, 0.0, "c1")
                 .LineTo(TopDown({-0.25, -0.2, 0.81 + grip + 0.12}))
                 .LineTo(TopDown({slot.x(), slot.y(), place_z + 0.12}))
                 .LineTo(TopDown({slot.x(), slot.y(), place_z}))
                 .Gripper(false, 0.08)
                 .LineTo(TopDown({slot.x(), slot.y(), place_z + 0.1}))
                 .Build();
  ASSERT_FALSE(sim.Submit(cmd).has_value());
  // The close, its 0.2 s rest, then 0.3 s into the lift.
  run.To(sim.time() + cmd.gripper[0].time + 0.5);
  EXPECT_EQ(run.Object("c1").status, ObjectStatus::kHeld);
  EXPECT_EQ(run.Object("c1").held_by, "r1");
  EXPECT_EQ(state.robots()[0].held_object, "c1");
  EXPECT_NEAR(state.robots()[0].gripper_opening, 0.06, 1e-3);

  const auto result = run.Until("r1");
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->status, ExecStatus::kDone) << result->reason;
  EXPECT_TRUE(result->contacts.empty())
      << result->contacts.front().body_a << " - " << result->contacts.front().body_b;
  const ObjectRecord& c = run.Object("c1");
  EXPECT_EQ(c.status, ObjectStatus::kInSafeRegion);
  EXPECT_EQ(c.safe_slot, "safe_r1/4");
  EXPECT_TRUE(state.robots()[0].held_object.empty());
  EXPECT_LT((c.object.X_WO.translation().head<2>() - slot.head<2>()).norm(), 0.01);
  EXPECT_LT(TiltOf(c.object.X_WO.linear()), 0.03);
  const Pose placed = c.object.X_WO;
  run.To(sim.time() + 5);
  EXPECT_LT(Drift(run.Object("c1").object.X_WO, placed), 1e-3) << "it stays where it was put";
  const auto taken = sim.Slots();
  EXPECT_EQ(
      std::count_if(taken.begin(), taken.end(), [](const auto& s) { return s.object_id == "c1"; }),
      1);
  EXPECT_TRUE(run.all.contacts.empty());
}

// A world restarted from its journal goes on from the last record: the time, the arm's
// joints, and the object it held, still held where it was (it neither falls nor moves),
// and carried on when the arm moves again; a record of another scene is refused.
TEST(SimulationTest, ARestoredWorldGoesOnFromItsJournalRecord) {
  Table t({Can("c1", -0.25, -0.2)});
  auto& [state, sim, run] = t;
  const double grip = 0.045;
  auto cmd = run.Command("r1", 1)
                 .JointMoveTo(TopDown({-0.25, -0.2, 0.81 + grip + 0.1}))
                 .LineTo(TopDown({-0.25, -0.2, 0.81 + grip}))
                 .Gripper(true, 0.0, "c1")
                 .LineTo(TopDown({-0.25, -0.2, 0.81 + grip + 0.12}))
                 .Build();
  ASSERT_FALSE(sim.Submit(cmd).has_value());
  const auto done = run.Until("r1");
  ASSERT_TRUE(done && done->status == ExecStatus::kDone) << (done ? done->reason : "");
  ASSERT_EQ(run.Object("c1").status, ObjectStatus::kHeld);
  const nlohmann::json record = nlohmann::json::parse(state.JournalRecord(sim.time()).dump());

  WorldState again(Table::WithObjects({Can("c1", -0.25, -0.2)}));
  SimulationOptions o;
  o.start_time = again.Restore(record);
  EXPECT_GT(again.version(), state.version());
  Simulation sim2(again, o);
  Runner run2{again, sim2, {}, {}};
  EXPECT_NEAR(sim2.time(), sim.time(), 1e-12);
  EXPECT_EQ(again.robots()[0].held_object, "c1");
  EXPECT_EQ(run2.Object("c1").held_by, "r1");
  EXPECT_LT((run2.Joints("r1") - run.Joints("r1")).norm(), 1e-9);
  const Pose held = run2.Object("c1").object.X_WO;
  EXPECT_LT(Drift(held, run.Object("c1").object.X_WO), 1e-9);
  run2.To(sim2.time() + 2);
  EXPECT_EQ(run2.Object("c1").status, ObjectStatus::kHeld);
  EXPECT_LT(Drift(run2.Object("c1").object.X_WO, held), 1e-3) << "still in the hand";
  // The next command starts where the arm is and carries the can along.
  auto lift = run2.Command("r1", 2).LineTo(TopDown({-0.25, -0.1, 0.81 + grip + 0.12})).Build();
  // The same command made against the world before the restart is refused: its agent
  // may have given it up on seeing the restart.
  ArmCommand stale = lift;
  stale.world_version = state.version();
  const auto refused = sim2.Submit(stale);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->status, ExecStatus::kRejected);
  EXPECT_NE(refused->reason.find("sent to an earlier world"), std::string::npos) << refused->reason;
  ASSERT_FALSE(sim2.Submit(lift).has_value());
  const auto lifted = run2.Until("r1");
  ASSERT_TRUE(lifted && lifted->status == ExecStatus::kDone) << (lifted ? lifted->reason : "");
  EXPECT_NEAR(run2.Object("c1").object.X_WO.translation().y(), held.translation().y() + 0.1, 0.01);
  EXPECT_TRUE(run2.all.contacts.empty());

  WorldState other(Table::WithObjects({Can("c9", 0.1, 0.1)}));
  EXPECT_THROW(other.Restore(record), std::runtime_error);
}

// An arm swept through an object it does not hold reports the collision and pushes it.
TEST(SimulationTest, SweepThroughAnObjectIsACollisionAndPushesIt) {
  Table t({Can("c1", -0.15, 0.2)});
  auto& [state, sim, run] = t;
  const Pose before = run.Object("c1").object.X_WO;
  auto cmd = run.Command("r1", 1)
                 .JointMoveTo(TopDown({-0.15, 0.0, 0.83}))
                 .LineTo(TopDown({-0.15, 0.35, 0.83}))
                 .Build();
  ASSERT_FALSE(sim.Submit(cmd).has_value());
  const auto result = run.Until("r1");
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->status, ExecStatus::kDone);
  ASSERT_FALSE(result->contacts.empty());
  bool with_can = false;
  for (const auto& c : result->contacts) {
    with_can = with_can || c.body_b == "c1";
    EXPECT_EQ(c.robot_id, "r1");
    EXPECT_EQ(c.request_id, 1u);
    EXPECT_GT(c.depth, 0);
    EXPECT_EQ(c.body_a.rfind("r1/", 0), 0u) << c.body_a;
  }
  EXPECT_TRUE(with_can);
  EXPECT_FALSE(run.all.contacts.empty()) << "also published as collision events";
  run.To(sim.time() + 2);
  EXPECT_GT(Drift(run.Object("c1").object.X_WO, before), 0.02) << "the can was pushed";
}

TEST(SimulationTest, ObjectPushedOffTheTableHasFallen) {
  Table t({Can("c1", -0.2, 0.45)});
  auto& [state, sim, run] = t;
  auto cmd = run.Command("r1", 1)
                 .JointMoveTo(TopDown({-0.2, 0.3, 0.83}))
                 .LineTo(TopDown({-0.2, 0.62, 0.83}))
                 .Build();
  ASSERT_FALSE(sim.Submit(cmd).has_value());
  ASSERT_TRUE(run.Until("r1").has_value());
  run.To(sim.time() + 1);
  EXPECT_EQ(run.Object("c1").status, ObjectStatus::kFallen);
}

// Two arms driven into each other over the table's centre.
TEST(SimulationTest, ArmsDrivenIntoEachOtherCollide) {
  Table t({Can("c1", 0.0, 0.4)}, {}, 0.2);
  auto& [state, sim, run] = t;
  ASSERT_FALSE(sim.Submit(run.Command("r1", 1).JointMoveTo(TopDown({0.0, 0, 0.95})).Build()));
  ASSERT_FALSE(sim.Submit(run.Command("r2", 1).JointMoveTo(TopDown({0.0, 0, 0.95})).Build()));
  ASSERT_TRUE(run.Until("r1").has_value());
  ASSERT_TRUE(run.Until("r2").has_value());
  bool arm_arm = false;
  for (const auto& c : run.all.contacts) {
    const bool r1_r2 = c.body_a.rfind("r1/", 0) == 0 && c.body_b.rfind("r2/", 0) == 0;
    const bool r2_r1 = c.body_a.rfind("r2/", 0) == 0 && c.body_b.rfind("r1/", 0) == 0;
    arm_arm = arm_arm || r1_r2 || r2_r1;
    // The event counts to the arm that moved into the other.
    if (r1_r2 || r2_r1) {
      EXPECT_EQ(c.robot_id, "r2") << c.body_a << " - " << c.body_b;
    }
  }
  EXPECT_TRUE(arm_arm);
}

// Both arms execute at the same time, each its own command.
// Both arms start a move away from each other at once.
struct TwoMoves {
  ArmCommand c1, c2;
  double t0;
};
TwoMoves StartTwoMoves(Simulation& sim, Runner& run) {
  TwoMoves m{run.Command("r1", 1).JointMoveTo(TopDown({-0.3, 0.3, 1.0})).Build(),
             run.Command("r2", 1).JointMoveTo(TopDown({0.3, -0.3, 1.0})).Build(), sim.time()};
  EXPECT_FALSE(sim.Submit(m.c1));
  EXPECT_FALSE(sim.Submit(m.c2));
  return m;
}

TEST(SimulationTest, TwoArmsExecuteAtOnce) {
  WorldState state(Example());
  Simulation sim(state);
  Runner run{state, sim, {}, {}};
  run.To(0.2);
  const auto [c1, c2, t0] = StartTwoMoves(sim, run);
  run.To(t0 + 0.3);
  EXPECT_EQ(state.robots()[0].activity, RobotActivity::kExecuting);
  EXPECT_EQ(state.robots()[1].activity, RobotActivity::kExecuting);
  run.To(t0 + std::max(c1.waypoints.back().time, c2.waypoints.back().time) + 0.1);
  ASSERT_EQ(run.all.results.size(), 2u);
  for (const auto& r : run.all.results) {
    EXPECT_EQ(r.status, ExecStatus::kDone) << r.robot_id << ": " << r.reason;
    EXPECT_TRUE(r.contacts.empty());
  }
  EXPECT_LT((run.Joints("r1").head(7) - c1.waypoints.back().q).norm(), 1e-9);
  EXPECT_LT((run.Joints("r2").head(7) - c2.waypoints.back().q).norm(), 1e-9);
  EXPECT_EQ(state.robots()[0].activity, RobotActivity::kIdle);
}

// An arm whose agent is gone stops where it is: its command ends aborted with the reason,
// the joints stay put afterwards, and the other arm's motion goes on.
TEST(SimulationTest, AbortingOneArmLeavesItWhereItIsAndTheOtherGoesOn) {
  WorldState state(Example());
  Simulation sim(state);
  Runner run{state, sim, {}, {}};
  run.To(0.2);
  const auto [c1, c2, t0] = StartTwoMoves(sim, run);
  run.To(t0 + 0.4 * c1.waypoints.back().time);
  SimEvents events;
  EXPECT_TRUE(sim.Abort("r1", "its agent is gone", events));
  ASSERT_EQ(events.results.size(), 1u);
  EXPECT_EQ(events.results[0].status, ExecStatus::kAborted);
  EXPECT_EQ(events.results[0].reason, "its agent is gone");
  EXPECT_FALSE(sim.Abort("r1", "again", events)) << "nothing runs any more";
  EXPECT_FALSE(sim.Abort("nobody", "no such robot", events));
  const Eigen::VectorXd stopped = run.Joints("r1");
  EXPECT_GT((stopped.head(7) - c1.waypoints.back().q).norm(), 0.05) << "stopped on its way";
  run.To(t0 + std::max(c1.waypoints.back().time, c2.waypoints.back().time) + 0.5);
  EXPECT_LT((run.Joints("r1") - stopped).norm(), 1e-3) << "and stays there";
  EXPECT_LT((run.Joints("r2").head(7) - c2.waypoints.back().q).norm(), 1e-9);
  EXPECT_EQ(state.robots()[0].activity, RobotActivity::kIdle);
}

TEST(SimulationTest, ClosingOnNothingOrOnTheWrongObjectIsReported) {
  WorldState state(Example());
  Simulation sim(state);
  Runner run{state, sim, {}, {}};
  run.To(0.2);
  ASSERT_FALSE(sim.Submit(run.Command("r1", 1).Gripper(true, 0.0).Build()));
  auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kAborted);
  EXPECT_NE(r->reason.find("closed on nothing"), std::string::npos) << r->reason;
  ASSERT_FALSE(sim.Submit(run.Command("r1", 2).Gripper(false, 0.08).Build()));
  ASSERT_TRUE(run.Until("r1"));
  ASSERT_FALSE(sim.Submit(run.Command("r1", 3).Gripper(true, 0.0, "t1").Build()));
  r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kAborted);
  EXPECT_NE(r->reason.find("expected 't1' between the fingers, found nothing"), std::string::npos)
      << r->reason;
}

// Every invalid command is rejected with its reason, and nothing moves.
TEST(SimulationTest, InvalidCommandsAreRejectedAndNothingMoves) {
  WorldState state(Example());
  Simulation sim(state);
  Runner run{state, sim, {}, {}};
  run.To(0.5);
  const auto q0 = run.Joints("r1");
  const std::uint64_t version = state.version();
  const ArmCommand good = run.Command("r1", 5).JointMoveTo(TopDown({-0.3, 0.2, 1.0})).Build();
  ASSERT_TRUE(sim.Validate(good)) << sim.Validate(good).error();

  struct Case {
    const char* name;
    std::function<void(ArmCommand&)> edit;
    const char* reason;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"unknown robot", [](ArmCommand& c) { c.robot_id = "r9"; }, "unknown robot 'r9'"},
      {"joint names", [](ArmCommand& c) { std::swap(c.joint_names[0], c.joint_names[1]); },
       "joint_names"},
      {"empty", [](ArmCommand& c) { c.waypoints.clear(); }, "empty command"},
      {"nan position", [&](ArmCommand& c) { c.waypoints[3].q[2] = nan; }, "not finite"},
      {"inf time", [](ArmCommand& c) { c.waypoints[3].time = INFINITY; }, "bad time"},
      {"negative time", [](ArmCommand& c) { c.waypoints[0].time = -1; }, "bad time"},
      {"inf position", [](ArmCommand& c) { c.waypoints[2].q[0] = -INFINITY; }, "not finite"},
      {"nan velocity",
       [&](ArmCommand& c) {
         for (auto& w : c.waypoints) w.qd = Eigen::VectorXd::Zero(7);
         c.waypoints[2].qd[1] = nan;
       },
       "velocity is not finite"},
      {"times", [](ArmCommand& c) { c.waypoints[3].time = c.waypoints[2].time; }, "is not after"},
      {"limits", [](ArmCommand& c) { c.waypoints.back().q[3] = 0.5; }, "outside its limits"},
      {"velocity",
       [](ArmCommand& c) {
         for (auto& w : c.waypoints) w.time *= 0.1;
       },
       "beyond its limit"},
      {"start", [](ArmCommand& c) { c.waypoints[0].q[0] += 0.05; }, "the first waypoint"},
      {"size", [](ArmCommand& c) { c.waypoints[1].q.conservativeResize(6); },
       "6 positions for 7 joints"},
      {"gripper time",
       [](ArmCommand& c) {
         c.gripper.push_back({99, true, 0, ""});
       },
       "gripper action 0: time"},
      {"gripper width",
       [](ArmCommand& c) {
         c.gripper.push_back({0, false, 0.5, ""});
       },
       "width 0.5"},
      {"gripper object",
       [](ArmCommand& c) {
         c.gripper.push_back({0, true, 0, "nope"});
       },
       "unknown object"},
      {"not at rest",
       [](ArmCommand& c) {
         for (auto& w : c.waypoints) w.qd = Eigen::VectorXd::Constant(7, 0.01);
       },
       "at rest"},
      {"accelerations without velocities",
       [](ArmCommand& c) {
         for (auto& w : c.waypoints) w.qdd = Eigen::VectorXd::Zero(7);
       },
       "0 velocities"},
      {"accelerations for some waypoints",
       [](ArmCommand& c) {
         for (auto& w : c.waypoints) w.qd = Eigen::VectorXd::Zero(7);
         c.waypoints[2].qdd = Eigen::VectorXd::Zero(7);
       },
       "accelerations given for some waypoints only"},
      {"nan acceleration",
       [&](ArmCommand& c) {
         for (auto& w : c.waypoints) w.qd = w.qdd = Eigen::VectorXd::Zero(7);
         c.waypoints[2].qdd[4] = nan;
       },
       "acceleration is not finite"},
      {"accelerating at the end",
       [](ArmCommand& c) {
         for (auto& w : c.waypoints) w.qd = w.qdd = Eigen::VectorXd::Zero(7);
         c.waypoints.back().qdd[0] = 1;
       },
       "at rest"},
  };
  for (const Case& k : cases) {
    ArmCommand c = good;
    k.edit(c);
    const auto r = sim.Submit(c);
    ASSERT_TRUE(r.has_value()) << k.name;
    EXPECT_EQ(r->status, ExecStatus::kRejected) << k.name;
    EXPECT_NE(r->reason.find(k.reason), std::string::npos) << k.name << ": " << r->reason;
  }
  // Nothing moved and nothing changed.
  run.To(sim.time() + 1);
  EXPECT_EQ(state.version(), version);
  EXPECT_EQ(run.Joints("r1"), q0);
  EXPECT_EQ(state.robots()[0].activity, RobotActivity::kIdle);
  EXPECT_TRUE(run.all.results.empty());
  // Stale and duplicate requests, and a busy arm.
  ASSERT_FALSE(sim.Submit(good).has_value());
  ArmCommand again = good;
  again.request_id = 6;
  auto r = sim.Submit(again);
  ASSERT_TRUE(r);
  EXPECT_NE(r->reason.find("busy with request 5"), std::string::npos) << r->reason;
  ASSERT_TRUE(run.Until("r1"));
  ArmCommand back = run.Command("r1", 5).Wait(0.5).Build();
  r = sim.Submit(back);
  ASSERT_TRUE(r);
  EXPECT_NE(r->reason.find("duplicate"), std::string::npos) << r->reason;
  back.epoch = 0;
  back.request_id = 100;
  r = sim.Submit(back);
  ASSERT_TRUE(r);
  EXPECT_NE(r->reason.find("stale epoch 0"), std::string::npos) << r->reason;
  // The good command moved the arm, and made new world versions.
  EXPECT_GT(state.version(), version);
  EXPECT_LT((run.Joints("r1").head(7) - good.waypoints.back().q).norm(), 1e-9);
}

// Waypoints with velocities and accelerations: every joint follows the shared quintic
// spline through them (joint_spline.h, the one the agents time and check with), read
// back from the world state part way and at the end.
TEST(SimulationTest, AnArmFollowsTheSharedSplineThroughItsWaypoints) {
  WorldState state(Example());
  Simulation sim(state);
  Runner run{state, sim, {}, {}};
  run.To(0.2);
  const Eigen::VectorXd q0 = run.Joints("r1").head(7);
  ArmCommand c = run.Command("r1", 1).Build();
  c.waypoints.clear();
  // Joint 0 and joint 3 swing out and back: at rest at the ends, not in between.
  const std::vector<double> times = {0.0, 0.3, 0.7, 1.0};
  const std::vector<double> dq = {0.0, 0.2, 0.1, 0.0}, dv = {0.0, 0.5, -0.6, 0.0},
                            da = {0.0, -2.0, 1.5, 0.0};
  std::vector<SplineKnot> knots;
  for (std::size_t k = 0; k < times.size(); ++k) {
    JointWaypoint w{times[k], q0, Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)};
    for (int j : {0, 3}) {
      w.q[j] += dq[k];
      w.qd[j] = dv[k];
      w.qdd[j] = da[k];
    }
    knots.push_back({times[k], w.q[0], w.qd[0], w.qdd[0]});
    c.waypoints.push_back(w);
  }
  const JointSpline joint0(knots);
  ASSERT_FALSE(sim.Submit(c).has_value());
  const double t0 = sim.time();
  for (double at : {0.15, 0.5, 0.85}) {
    run.To(t0 + at);
    const double t = sim.time() - t0;
    EXPECT_NEAR(run.Joints("r1")[0], joint0.Evaluate(t, 0), 1e-9) << t;
    EXPECT_NEAR(state.robots()[0].velocities[0], joint0.Evaluate(t, 1), 1e-9) << t;
  }
  const auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kDone) << r->reason;
  EXPECT_LT((run.Joints("r1").head(7) - c.waypoints.back().q).norm(), 1e-9);
}

TEST(SimulationTest, SafeRegionAwayFromTheTableHeightIsAConfigError) {
  Scene scene = Example();
  scene.safe_regions[0].X_WS.translation().z() = 0.6;
  WorldState state(scene);
  EXPECT_THROW(Simulation sim(state), ConfigError);
}

// The hand lowered over a can, ready to close on it (r1, the tool 4.5 cm above its centre).
ArmCommand DownOnto(const Runner& run, const Eigen::Vector3d& c, std::uint64_t request) {
  return run.Command("r1", request)
      .JointMoveTo(TopDown({c.x(), c.y(), c.z() + 0.045 + 0.1}))
      .LineTo(TopDown({c.x(), c.y(), c.z() + 0.045}))
      .Build();
}

TEST(SimulationTest, ClosingOnAnotherObjectThanExpectedIsReported) {
  Table t({Can("c1", -0.25, -0.2), Can("c2", -0.2, 0.25)});
  auto& [state, sim, run] = t;
  ASSERT_FALSE(sim.Submit(DownOnto(run, {-0.25, -0.2, 0.81}, 1)));
  ASSERT_EQ(run.Until("r1")->status, ExecStatus::kDone);
  ASSERT_FALSE(sim.Submit(run.Command("r1", 2).Gripper(true, 0.0, "c2").Build()));
  const auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kAborted);
  EXPECT_NE(r->reason.find("expected 'c2' between the fingers, found 'c1'"), std::string::npos)
      << r->reason;
  EXPECT_EQ(run.Object("c1").status, ObjectStatus::kOnTable) << "nothing was grasped";
}

// Opening while the fingers still close on an object ends the grasp: nothing is held.
TEST(SimulationTest, OpeningDuringACloseHoldsNothing) {
  Table t({Can("c1", -0.25, -0.2)});
  auto& [state, sim, run] = t;
  ASSERT_FALSE(sim.Submit(DownOnto(run, {-0.25, -0.2, 0.81}, 1)));
  ASSERT_EQ(run.Until("r1")->status, ExecStatus::kDone);
  ArmCommand c = run.Command("r1", 2).Wait(0.5).Build();
  c.gripper = {{0.0, true, 0.0, "c1"}, {0.01, false, 0.08, ""}};
  ASSERT_FALSE(sim.Submit(c));
  const auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kDone) << r->reason;
  EXPECT_EQ(run.Object("c1").status, ObjectStatus::kOnTable);
  EXPECT_TRUE(state.robots()[0].held_object.empty());
  EXPECT_NEAR(state.robots()[0].gripper_opening, 0.08, 1e-6);
}

// Released in the air, an object falls and comes to rest on the table.
TEST(SimulationTest, ReleasedObjectFallsAndSettles) {
  Table t({Can("c1", -0.25, -0.2)});
  auto& [state, sim, run] = t;
  ASSERT_FALSE(sim.Submit(run.Command("r1", 1)
                              .JointMoveTo(TopDown({-0.25, -0.2, 0.81 + 0.045 + 0.1}))
                              .LineTo(TopDown({-0.25, -0.2, 0.81 + 0.045}))
                              .Gripper(true, 0.0, "c1")
                              .LineTo(TopDown({-0.25, -0.2, 0.81 + 0.045 + 0.05}))
                              .Gripper(false, 0.08)
                              .Build()));
  const auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kDone) << r->reason;
  run.To(sim.time() + 2);
  const ObjectRecord& c = run.Object("c1");
  EXPECT_EQ(c.status, ObjectStatus::kOnTable);
  EXPECT_NEAR(LowestPoint(c.object.shape, c.object.X_WO), 0.75, 3e-3) << "on the table";
  EXPECT_LT((c.object.X_WO.translation().head<2>() - Eigen::Vector2d(-0.25, -0.2)).norm(), 0.02);
  EXPECT_EQ(sim.stats().awake_objects, 0) << "and at rest";
}

// What an arm holds is part of it: carried into another object, that is a collision.
TEST(SimulationTest, AHeldObjectCarriedIntoAnotherIsACollision) {
  Table t({Can("c1", -0.25, -0.2), Can("c2", -0.25, 0.0)});
  auto& [state, sim, run] = t;
  const double grip = 0.045;
  ASSERT_FALSE(sim.Submit(run.Command("r1", 1)
                              .JointMoveTo(TopDown({-0.25, -0.2, 0.81 + grip + 0.1}))
                              .LineTo(TopDown({-0.25, -0.2, 0.81 + grip}))
                              .Gripper(true, 0.0, "c1")
                              .LineTo(TopDown({-0.25, -0.2, 0.81 + grip + 0.02}))
                              .LineTo(TopDown({-0.25, 0.05, 0.81 + grip + 0.02}))
                              .Build()));
  const auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(run.Object("c1").status, ObjectStatus::kHeld);
  bool held_into_other = false;
  for (const auto& c : r->contacts)
    held_into_other = held_into_other || (c.body_a == "c1" && c.body_b == "c2");
  EXPECT_TRUE(held_into_other);
}

// An arm driven into the table is a collision with the table; with --stop-on-collision the
// command stops there.
TEST(SimulationTest, ArmIntoTheTableStopsOnCollision) {
  SimulationOptions o;
  o.stop_on_collision = true;
  Table t({Can("c1", 0.2, 0.4)}, o, 0.2);
  auto& [state, sim, run] = t;
  const ArmCommand c = run.Command("r1", 1)
                           .JointMoveTo(TopDown({-0.2, 0, 0.85}))
                           .LineTo(TopDown({-0.2, 0, 0.70}))
                           .Build();
  ASSERT_FALSE(sim.Submit(c));
  const auto r = run.Until("r1");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kAborted);
  EXPECT_NE(r->reason.find("with table"), std::string::npos) << r->reason;
  EXPECT_LT(r->execution_time, c.waypoints.back().time);
  ASSERT_FALSE(r->contacts.empty());
  EXPECT_EQ(r->contacts.front().body_b, "table");
  EXPECT_LT(r->contacts.front().depth, 0.01) << "stopped within a centimetre";
  // The arm stays where it stopped.
  const auto q = run.Joints("r1");
  run.To(sim.time() + 0.5);
  EXPECT_EQ(run.Joints("r1"), q);
}

// Work cells: objects rest on every table, and a collision names the table it was with.
TEST(SimulationTest, EveryWorkCellsTableHoldsItsObjectsAndIsNamedInContacts) {
  ClutterOptions g;
  g.cells = 2;
  g.objects = 4;
  Scene scene = GenerateClutterScene(g);
  const double y2 = scene.tables[1].X_WT.translation().y();
  scene.objects = {Can("c1", 0.2, scene.tables[0].X_WT.translation().y() + 0.3),
                   Can("c2", 0.2, y2 + 0.3)};
  scene.targets = {"c1"};
  ASSERT_TRUE(ValidateScene(scene).empty());
  SimulationOptions o;
  o.stop_on_collision = true;
  WorldState state(scene);
  Simulation sim(state, o);
  Runner run{state, sim, {}, {}};
  run.To(1);
  for (const char* id : {"c1", "c2"}) {
    EXPECT_EQ(run.Object(id).status, ObjectStatus::kOnTable) << id;
    EXPECT_LT(Drift(run.Object(id).object.X_WO, scene.FindObject(id)->X_WO), 1e-3) << id;
  }
  // r3 works at cell2.
  ASSERT_EQ(scene.CellOf(*scene.FindRobot("r3")), "cell2");
  const ArmCommand c = run.Command("r3", 1)
                           .JointMoveTo(TopDown({-0.2, y2, 0.85}))
                           .LineTo(TopDown({-0.2, y2, 0.70}))
                           .Build();
  ASSERT_FALSE(sim.Submit(c));
  const auto r = run.Until("r3");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, ExecStatus::kAborted);
  ASSERT_FALSE(r->contacts.empty());
  EXPECT_EQ(r->contacts.front().body_b, "cell2");
  EXPECT_NE(r->reason.find("with cell2"), std::string::npos) << r->reason;
}

// Two work cells 3 m apart, a can on each table in front of r1 (cell1) and r3 (cell2).
Scene TwoCellsWithCans() {
  ClutterOptions g;
  g.cells = 2;
  g.objects = 4;
  Scene scene = GenerateClutterScene(g);
  const double y1 = scene.tables[0].X_WT.translation().y(),
               y2 = scene.tables[1].X_WT.translation().y();
  scene.objects = {Can("c1", -0.25, y1 - 0.2), Can("c2", -0.25, y2 - 0.2), Can("c3", 0.2, y1 + 0.3),
                   Can("c4", 0.2, y2 + 0.3)};
  scene.targets = {"c1", "c2"};
  return scene;
}

// The top grasp of a can, carried to slot 4 of a safe region and let go above it.
ArmCommand CanToSlot(const Runner& run, const std::string& robot, const std::string& can,
                     const std::string& region, std::uint64_t request) {
  const Eigen::Vector3d c = run.Object(can).object.X_WO.translation();
  const SafeRegion* r = nullptr;
  for (const auto& s : run.state.scene().safe_regions) {
    if (s.id == region) r = &s;
  }
  const Eigen::Vector3d slot = SafeSlots(*r)[4];
  const double grip = 0.045;
  const double place_z = slot.z() + 0.003 + 0.06 + grip;
  return run.Command(robot, request)
      .JointMoveTo(TopDown({c.x(), c.y(), c.z() + grip + 0.1}))
      .LineTo(TopDown({c.x(), c.y(), c.z() + grip}))
      .Gripper(true, 0.0, can)
      .LineTo(TopDown({c.x(), c.y(), c.z() + grip + 0.12}))
      .LineTo(TopDown({slot.x(), slot.y(), place_z + 0.12}))
      .LineTo(TopDown({slot.x(), slot.y(), place_z}))
      .Gripper(false, 0.08)
      .LineTo(TopDown({slot.x(), slot.y(), place_z + 0.1}))
      .Build();
}

// Cells out of each other's reach are simulated apart, with the same outcome as one
// system: both arms carry their can to their safe region at the same time, every change
// reaches the world's state under its one version sequence, and nothing touches.
TEST(SimulationTest, WorkCellsSimulatedApartEndAsInOneSystem) {
  std::map<std::string, Pose> placed[2];
  for (const bool apart : {true, false}) {
    WorldState state(TwoCellsWithCans());
    SimulationOptions o;
    o.shard_cells = apart;
    Simulation sim(state, o);
    using Groups = std::vector<std::vector<std::string>>;
    const Groups expected = apart ? Groups{{"cell1"}, {"cell2"}} : Groups{{"cell1", "cell2"}};
    EXPECT_EQ(sim.Shards(), expected);
    Runner run{state, sim, {}, {}};
    run.To(0.5);
    ASSERT_FALSE(sim.Submit(CanToSlot(run, "r1", "c1", "safe_r1", 1)));
    ASSERT_FALSE(sim.Submit(CanToSlot(run, "r3", "c2", "safe_r3", 1)));
    EXPECT_EQ(state.robots()[state.RobotIndex("r3")].activity, RobotActivity::kExecuting);
    std::uint64_t last = state.version();
    bool both_held = false;
    while (sim.time() < 30 && run.all.results.size() < 2) {
      SimEvents e;
      sim.AdvanceTo(sim.time() + 1.0 / 30, e);
      for (auto& r : e.results) {
        EXPECT_EQ(r.world_version, state.version());
        run.all.results.push_back(r);
      }
      for (auto& c : e.contacts) run.all.contacts.push_back(c);
      for (std::size_t i : e.changed_objects) {
        EXPECT_EQ(state.objects()[i].version, state.version()) << state.objects()[i].object.id;
      }
      EXPECT_GE(state.version(), last);
      last = state.version();
      both_held =
          both_held || (run.Object("c1").held_by == "r1" && run.Object("c2").held_by == "r3");
    }
    EXPECT_TRUE(both_held) << "the two arms carry their cans at the same time";
    ASSERT_EQ(run.all.results.size(), 2u);
    for (const auto& r : run.all.results) EXPECT_EQ(r.status, ExecStatus::kDone) << r.reason;
    EXPECT_TRUE(run.all.contacts.empty());
    EXPECT_EQ(run.Object("c1").safe_slot, "safe_r1/4");
    EXPECT_EQ(run.Object("c2").safe_slot, "safe_r3/4");
    run.To(sim.time() + 1);
    const auto slots = sim.Slots();
    EXPECT_EQ(slots.size(), SafeSlots(state.scene().safe_regions[0]).size() * 8);
    EXPECT_EQ(slots.front().region_id, state.scene().safe_regions[0].id) << "in the scene's order";
    for (const auto& r : state.objects()) placed[apart][r.object.id] = r.object.X_WO;
  }
  for (const auto& [id, X] : placed[0]) {
    EXPECT_LT(Drift(X, placed[1][id]), 2e-3) << id;
    EXPECT_LT(Turn(X, placed[1][id]), 0.02) << id;
  }
}

// An object over a safe region goes with the region's cell, though it lies nearer the
// other table: simulated apart from the region, it would have nothing under it and fall.
TEST(SimulationTest, AnObjectOverASafeRegionIsSimulatedWithTheRegion) {
  Scene scene = TwoCellsWithCans();
  // cell1's second region moved between the tables, its centre nearer cell2's table; a
  // can on its edge nearer cell1's.
  SafeRegion* region = nullptr;
  for (auto& s : scene.safe_regions) {
    if (s.id == "safe_r1_left") region = &s;
  }
  ASSERT_NE(region, nullptr);
  region->X_WS = MakePose({-0.65, 0.05, 0.75}, 0, 0, 0);
  scene.objects.push_back(Can("c5", -0.65, -0.15));
  ASSERT_EQ(scene.NearestTable(Eigen::Vector2d(-0.65, 0.05)).id, "cell2");
  ASSERT_EQ(scene.NearestTable(Eigen::Vector2d(-0.65, -0.15)).id, "cell1");
  WorldState state(scene);
  Simulation sim(state);
  ASSERT_EQ(sim.Shards(), (std::vector<std::vector<std::string>>{{"cell1"}, {"cell2"}}));
  const int c5 = state.ObjectIndex("c5");
  EXPECT_EQ(sim.CellsOfObject(c5), std::vector<std::string>{"cell2"});
  Runner run{state, sim, {}, {}};
  run.To(1);
  EXPECT_EQ(run.Object("c5").status, ObjectStatus::kInSafeRegion);
  EXPECT_LT(Drift(run.Object("c5").object.X_WO, scene.objects.back().X_WO), 1e-3);
}

// Around one table of 16 Pandas, two robots not listed as meeting never come near each
// other: over random joint vectors within the limits, every collision geometry of one
// (its bounding sphere) stays farther from the other's than two of the largest objects
// (what each hand may hold). And each arm meets at most two thirds of the others: that is
// what spares the agents the others' states and claims.
TEST(SimulationTest, ArmsNotListedAsMeetingNeverComeNearEachOther) {
  ClutterOptions g;
  g.robots = 16;
  g.objects = 24;
  g.seed = 31;
  const Scene scene = GenerateClutterScene(g);
  WorldState state(scene);
  const auto meets = internal::ArmsThatCanMeet(state);
  ASSERT_EQ(meets.size(), 16u);
  double largest = 0;
  for (const auto& o : scene.objects)
    largest = std::max(largest, internal::BoundingRadius(o.shape));
  // Where each arm's geometry goes: bounding spheres in the world at random joint vectors,
  // and stretched out flat towards the other robot's base (the Panda's shoulder turned
  // to it, the elbow straight, the wrist at three angles): random vectors seldom come near
  // the reach's edge.
  const RobotModel model(state.descriptions()[0]);
  std::mt19937_64 rng(7);
  const int samples = MRTMP_TEST_SANITIZED ? 10 : 30;
  std::vector<Pose> X_BL;
  using Spheres = std::vector<std::pair<Eigen::Vector3d, double>>;
  const auto add = [&](std::size_t r, const Eigen::VectorXd& q, Spheres& out) {
    model.ForwardKinematics(q.cwiseMax(model.lower()).cwiseMin(model.upper()), X_BL);
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      for (const auto& c : model.links()[l].collisions)
        out.push_back({scene.robots[r].X_WB * X_BL[l] * c.X_LG.translation(), BoundingRadius(c)});
    }
  };
  std::vector<Spheres> swept(scene.robots.size());
  for (std::size_t r = 0; r < scene.robots.size(); ++r) {
    for (int k = 0; k < samples; ++k) {
      Eigen::VectorXd q(model.num_q());
      for (int i = 0; i < model.num_q(); ++i)
        q[i] = std::uniform_real_distribution<double>(model.lower()[i], model.upper()[i])(rng);
      add(r, q, swept[r]);
    }
  }
  const auto towards = [&](std::size_t a, std::size_t b) {
    Spheres out = swept[a];
    const Eigen::Vector3d p_B = scene.robots[a].X_WB.inverse() * scene.robots[b].X_WB.translation();
    for (double wrist : {0.0, 1.57, 3.0}) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
      q[0] = std::atan2(p_B.y(), p_B.x());
      q[1] = 1.57;
      q[3] = model.upper()[3];
      q[5] = wrist;
      q[model.num_q() - 1] = model.upper()[model.num_q() - 1];
      add(a, q, out);
    }
    return out;
  };
  for (std::size_t a = 0; a < meets.size(); ++a) {
    EXPECT_TRUE(std::binary_search(meets[a].begin(), meets[a].end(), a)) << "r" << a + 1;
    // 7 to 9 each, r1 to r16 round the table.
    EXPECT_LE(meets[a].size(), 16u * 2 / 3) << scene.robots[a].id << " meets most of the others";
    for (std::size_t b = a + 1; b < meets.size(); ++b) {
      const bool listed_ab = std::binary_search(meets[a].begin(), meets[a].end(), b);
      EXPECT_EQ(listed_ab, std::binary_search(meets[b].begin(), meets[b].end(), a));
      if (listed_ab) continue;
      double nearest = std::numeric_limits<double>::infinity();
      const Spheres of_a = towards(a, b), of_b = towards(b, a);
      for (const auto& [p, rp] : of_a) {
        for (const auto& [q, rq] : of_b) nearest = std::min(nearest, (p - q).norm() - rp - rq);
      }
      EXPECT_GT(nearest, 4 * largest) << scene.robots[a].id << " and " << scene.robots[b].id;
    }
  }
}

// Cells go into one system when an arm of one can reach into the other.
TEST(SimulationTest, CellsWithinAnArmsReachShareOneSystem) {
  ClutterOptions g;
  g.cells = 3;
  g.objects = 4;
  Scene scene = GenerateClutterScene(g);
  {
    WorldState state(scene);
    const auto shards = internal::PlanShards(state);
    ASSERT_EQ(shards.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(shards[k].tables, std::vector<std::size_t>{k});
      EXPECT_EQ(shards[k].robots, (std::vector<std::size_t>{2 * k, 2 * k + 1}));
      EXPECT_EQ(shards[k].objects.size(), 4u);
      for (std::size_t i : shards[k].objects) {
        EXPECT_EQ(scene.NearestTable(scene.objects[i].X_WO.translation().head<2>()).id,
                  scene.tables[k].id);
      }
      const Scene sub = internal::ShardScene(state, shards[k]);
      EXPECT_EQ(sub.safe_regions.size(), 4u);
      EXPECT_EQ(sub.targets.size(), 2u);
    }
    EXPECT_EQ(internal::PlanShards(state, false).size(), 1u);
  }
  // Cell 3 moved to 1.8 m from cell 2: r5 at cell 3 reaches cell 2's arms.
  const Eigen::Isometry3d shift(Eigen::Translation3d(0, -1.2, 0));
  for (auto& r : scene.robots) {
    if (scene.CellOf(r) == "cell3") r.X_WB = shift * r.X_WB;
  }
  for (auto& o : scene.objects) {
    if (scene.NearestTable(o.X_WO.translation().head<2>()).id == "cell3") o.X_WO = shift * o.X_WO;
  }
  for (auto& s : scene.safe_regions) {
    if (scene.NearestTable(s.X_WS.translation().head<2>()).id == "cell3") s.X_WS = shift * s.X_WS;
  }
  scene.tables[2].X_WT = shift * scene.tables[2].X_WT;
  ASSERT_TRUE(ValidateScene(scene).empty());
  WorldState state(scene);
  Simulation sim(state);
  EXPECT_EQ(sim.Shards(), (std::vector<std::vector<std::string>>{{"cell1"}, {"cell2", "cell3"}}));
  // The world publishes their states to both cells' agents.
  EXPECT_EQ(sim.CellsOfRobot(state.RobotIndex("r5")), (std::vector<std::string>{"cell2", "cell3"}));
  EXPECT_EQ(sim.CellsOfRobot(state.RobotIndex("r1")), std::vector<std::string>{"cell1"});
  EXPECT_EQ(sim.CellsOfObject(0), std::vector<std::string>{"cell1"});
  // What each cell's agents read: cell1 its own objects; cell2 and cell3 both cells', and
  // each other's motion claims. The digests are those of the scene with those objects.
  const auto with_objects_of = [&](std::set<std::string> cells) {
    Scene s = scene;
    s.objects.clear();
    for (const auto& o : scene.objects) {
      if (cells.count(scene.NearestTable(o.X_WO.translation().head<2>()).id))
        s.objects.push_back(o);
    }
    return s;
  };
  const auto reads = CellReads(state, sim, true);
  ASSERT_EQ(reads.size(), 3u);
  EXPECT_EQ(reads[0].cell, "cell1");
  EXPECT_EQ(reads[0].objects, 4u);
  EXPECT_EQ(reads[0].digest, SceneDigest(with_objects_of({"cell1"})));
  EXPECT_TRUE(reads[0].simulated_with.empty());
  for (std::size_t k : {1, 2}) {
    EXPECT_EQ(reads[k].objects, 8u);
    EXPECT_EQ(reads[k].digest, SceneDigest(with_objects_of({"cell2", "cell3"})));
  }
  EXPECT_EQ(reads[1].simulated_with, std::vector<std::string>{"cell3"});
  EXPECT_EQ(reads[2].simulated_with, std::vector<std::string>{"cell2"});
  // Every state in one partition (DDS-Security): every cell reads the whole scene.
  for (const auto& r : CellReads(state, sim, false)) {
    EXPECT_EQ(r.objects, 12u) << r.cell;
    EXPECT_EQ(r.digest, SceneDigest(scene)) << r.cell;
  }
}

}  // namespace
}  // namespace mrtmp::world
