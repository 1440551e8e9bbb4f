// End to end through the launcher: world, allocator and agents as processes over DDS pick
// the targets of small hand-made scenes (tests/system/scenes), re-arranging what is in
// the way. What a user checks: the run's verdict, what was picked and moved, in what
// order, the network depth, and that nothing collided.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include <fmt/format.h>

#include "mrtmp/common/domain_lock.h"
#include "test_support.h"

namespace mrtmp::test {
namespace {

using json = nlohmann::json;

struct PickRunResult {
  Outcome out;
  json report;
};

// `scene`: a file of tests/system/scenes, or a path from the source tree's top.
PickRunResult PickRun(const std::string& scene, std::vector<std::string> extra = {}) {
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  std::vector<std::string> args = RunArgs(domain, dir, std::chrono::seconds(150));
  args.push_back("--scene");
  args.push_back(
      Source(scene.find('/') == std::string::npos ? "tests/system/scenes/" + scene : scene));
  args.insert(args.end(), extra.begin(), extra.end());
  PickRunResult r;
  r.out = RunCommand(Bin("mrtmp"), args, std::chrono::seconds(170));
  r.report = ReadJson(dir + "/report.json");
  return r;
}

const json& Robot(const json& report, const std::string& id) {
  for (const auto& r : report.at("robots")) {
    if (r.at("id") == id) return r;
  }
  throw std::runtime_error("no robot " + id);
}

// The one pick task of a robot.
const json& PickTask(const json& report, const std::string& robot, const std::string& target) {
  for (const auto& t : Robot(report, robot).at("tasks")) {
    if (t.at("kind") == "pick" && t.at("target") == target) return t;
  }
  throw std::runtime_error(robot + " has no task for " + target);
}

std::vector<std::string> Removed(const json& task) {
  return task.at("removed").get<std::vector<std::string>>();
}

std::string ObjectStatus(const json& report, const std::string& id) {
  return ProcessReport(report, "world").at("objects").at(id).at("status");
}

void ExpectPickedCleanly(const PickRunResult& r, int targets) {
  ASSERT_EQ(r.out.status, 0) << r.out.output;
  EXPECT_TRUE(r.report.at("success").get<bool>()) << r.report.at("summary");
  EXPECT_EQ(r.report.at("targets_picked"), targets);
  EXPECT_EQ(r.report.at("targets_total"), targets);
  EXPECT_EQ(r.report.at("collisions"), 0) << r.report.at("collision_events").dump();
  EXPECT_GT(r.report.at("makespan_s").get<double>(), 0);
  // The table the user reads.
  EXPECT_NE(r.out.output.find(fmt::format("targets picked {}/{}, collisions 0", targets, targets)),
            std::string::npos)
      << r.out.output;
}

// Only r1 has an agent (r2's arm stays where it is); the allocator waits a second for r2.
const std::vector<std::string> kOnlyR1 = {"--agents", "r1", "--agent-wait", "1"};

// The paper's side grasps only: the tests of clearing, where a grasp from above would
// take the target without moving anything.
std::vector<std::string> SideGraspsOnly(std::vector<std::string> args) {
  args.push_back("--grasps");
  args.push_back("side");
  return args;
}

TEST(PickTest, ATargetInTheOpenIsPickedAtOnce) {
  const PickRunResult r = PickRun("open_target.yaml", kOnlyR1);
  ExpectPickedCleanly(r, 1);
  const json& task = PickTask(r.report, "r1", "t1");
  EXPECT_TRUE(task.at("success").get<bool>());
  EXPECT_EQ(task.at("depth"), 1) << "one augmented graph: no re-arrangement";
  EXPECT_TRUE(Removed(task).empty());
  EXPECT_EQ(ObjectStatus(r.report, "t1"), "in_safe_region");
  EXPECT_EQ(ObjectStatus(r.report, "o1"), "on_table");
  EXPECT_EQ(ObjectStatus(r.report, "o2"), "on_table");
}

// The paper's side grasps (--grasps side): the can in front must go first. (From above,
// all grasps, the target is taken at once: TmpSimTest.ATargetWalledInAtItsSidesIsTakenFromAbove.)
TEST(PickTest, TheBlockerInFrontGoesFirst) {
  const PickRunResult r = PickRun("one_blocker.yaml", SideGraspsOnly(kOnlyR1));
  ExpectPickedCleanly(r, 1);
  const json& task = PickTask(r.report, "r1", "t1");
  const auto removed = Removed(task);
  ASSERT_FALSE(removed.empty());
  EXPECT_EQ(removed.front(), "b1") << "the can between the robot and the target";
  EXPECT_EQ(task.at("depth"), removed.size() + 1) << "one graph per re-arrangement, plus the first";
  EXPECT_EQ(ObjectStatus(r.report, "w3"), "on_table") << "the can behind the target stays";
  for (const auto& o : removed) EXPECT_EQ(ObjectStatus(r.report, o), "in_safe_region") << o;
  EXPECT_EQ(Robot(r.report, "r1").at("objects_rearranged"), removed.size());
}

// The agents answer every geometric query with the sphere checker (--checker spheres):
// the chain is cleared from the outside the same way, and the world, judging with its own
// geometry, sees no collision.
TEST(PickTest, TheAgentsPlanWithTheSphereChecker) {
  std::vector<std::string> args = SideGraspsOnly(kOnlyR1);
  args.insert(args.end(), {"--checker", "spheres"});
  const PickRunResult r = PickRun("blocker_chain.yaml", args);
  ExpectPickedCleanly(r, 1);
  const auto removed = Removed(PickTask(r.report, "r1", "t1"));
  const auto at = [&](const std::string& id) {
    return std::find(removed.begin(), removed.end(), id) - removed.begin();
  };
  ASSERT_LT(at("b1"), static_cast<long>(removed.size())) << "b1 was moved";
  EXPECT_LT(at("c1"), at("b1"));
}

// c1 blocks b1, b1 blocks t1: the number of moves is found while running, the blocker of
// the blocker first.
TEST(PickTest, AChainOfBlockersIsClearedFromTheOutside) {
  const PickRunResult r = PickRun("blocker_chain.yaml", SideGraspsOnly(kOnlyR1));
  ExpectPickedCleanly(r, 1);
  const auto removed = Removed(PickTask(r.report, "r1", "t1"));
  const auto at = [&](const std::string& id) {
    return std::find(removed.begin(), removed.end(), id) - removed.begin();
  };
  ASSERT_LT(at("c1"), static_cast<long>(removed.size())) << "c1 was moved";
  ASSERT_LT(at("b1"), static_cast<long>(removed.size())) << "b1 was moved";
  EXPECT_LT(at("c1"), at("b1"));
  EXPECT_GE(removed.size(), 2u);
  EXPECT_EQ(PickTask(r.report, "r1", "t1").at("depth"), removed.size() + 1);
}

// Two targets in one ring of blockers in the middle of the table: both arms work there
// (the reservations make one wait for the other), nothing is moved twice, no collision.
// The set rule of double counting shares the ring out; the paper's would give both
// targets to the first robot, whose second task starts once the ring is cleared.
TEST(PickTest, BothArmsWorkInTheMiddleAndShareTheBlockers) {
  const PickRunResult r =
      PickRun("middle_pair.yaml", SideGraspsOnly({"--double-counting", "set"}));
  ExpectPickedCleanly(r, 2);
  std::map<std::string, std::string> moved_by;
  std::set<std::string> pickers;
  for (const auto& robot : r.report.at("robots")) {
    for (const auto& task : robot.at("tasks")) {
      pickers.insert(robot.at("id").get<std::string>());
      for (const auto& o : Removed(task)) {
        EXPECT_FALSE(moved_by.count(o)) << o << " moved twice";
        moved_by[o] = robot.at("id");
        EXPECT_EQ(ObjectStatus(r.report, o), "in_safe_region") << o;
      }
    }
  }
  EXPECT_EQ(pickers, (std::set<std::string>{"r1", "r2"})) << "each arm picks one";
  EXPECT_FALSE(moved_by.empty());
  for (const char* t : {"t1", "t2"}) EXPECT_EQ(ObjectStatus(r.report, t), "in_safe_region");
  // The world judged every motion: no contact of one arm with the other, or with anything.
  EXPECT_EQ(ProcessReport(r.report, "world").at("execution").at("collision_events"), 0);
}

// One target as far from both robots inside a ring: with --split-subtasks the allocation
// names one robot to pick it and gives the other a share of the blockers to clear.
TEST(PickTest, SplitSubtasksTheHelperClearsItsShareAndTheOtherPicks) {
  const PickRunResult r = PickRun("shared_target.yaml", SideGraspsOnly({"--split-subtasks"}));
  ExpectPickedCleanly(r, 1);
  const json& a = r.report.at("allocation").at("assignments").at(0);
  ASSERT_EQ(a.at("helpers").size(), 1u) << r.report.at("allocation").dump();
  const std::string picker = a.at("robot");
  const std::string helper = a.at("helpers")[0][0];
  const auto share = a.at("helpers")[0][1].get<std::vector<std::string>>();
  EXPECT_NE(picker, helper);
  EXPECT_TRUE(PickTask(r.report, picker, "t1").at("success").get<bool>());
  const json* clear = nullptr;
  for (const auto& t : Robot(r.report, helper).at("tasks")) {
    if (t.at("kind") == "clear") clear = &t;
  }
  ASSERT_NE(clear, nullptr) << "the helper has a clearing task";
  const auto removed = Removed(*clear);
  EXPECT_FALSE(removed.empty());
  for (const auto& o : removed) {
    EXPECT_NE(std::find(share.begin(), share.end(), o), share.end()) << o << " is not its share";
  }
  EXPECT_EQ(ObjectStatus(r.report, "t1"), "in_safe_region");
}

TEST(PickTest, EachTargetGoesToTheOnlyRobotThatReachesIt) {
  const PickRunResult r = PickRun("one_robot_each.yaml");
  ExpectPickedCleanly(r, 2);
  EXPECT_TRUE(PickTask(r.report, "r1", "t1").at("success").get<bool>());
  EXPECT_TRUE(PickTask(r.report, "r2", "t2").at("success").get<bool>());
  // The bids said so: r2 cannot reach t1, r1 cannot reach t2.
  for (const auto& b : r.report.at("obstacle_selection")) {
    const bool own = (b.at("robot") == "r1") == (b.at("target") == "t1");
    EXPECT_EQ(b.at("feasible").get<bool>(), own) << b.dump();
  }
}

// With --reach the feasibility oracle agrees beforehand, and the report says so per target.
TEST(PickTest, AnUnreachableTargetFailsTheRunClearly) {
  const PickRunResult r = PickRun("unreachable_target.yaml", {"--reach"});
  EXPECT_NE(r.out.status, 0);
  EXPECT_FALSE(r.report.at("success").get<bool>());
  EXPECT_EQ(r.report.at("targets_picked"), 0);
  EXPECT_EQ(r.report.at("targets").at("t1").at("status"), "failed");
  EXPECT_NE(r.report.at("summary").get<std::string>().find("t1: no robot can reach it"),
            std::string::npos)
      << r.report.at("summary");
  EXPECT_NE(
      r.out.output.find("run failed: picked 0 of 1 targets; failed: t1: no robot can reach it"),
      std::string::npos)
      << r.out.output;
  EXPECT_EQ(ObjectStatus(r.report, "t1"), "on_table") << "nothing moved it";
  const json& oracle = r.report.at("targets").at("t1").at("oracle");
  EXPECT_FALSE(oracle.at("feasible").get<bool>());
  EXPECT_NE(oracle.at("reason").get<std::string>().find("r1: pick: "), std::string::npos)
      << oracle;
  EXPECT_EQ(r.report.at("summary").get<std::string>().find("oracle-feasible"), std::string::npos);
}

// A MotionBenchMaker scene (MoveIt PlanningScene YAML) runs as it is, with --targets: its
// interpenetrating obstacles stay as fixtures, the robot starts from the ready pose, and a
// safe region is added beside it; the can is picked.
TEST(PickTest, AMoveItSceneRunsWithTargets) {
  const PickRunResult r =
      PickRun("common/test/data/mbm_table_pick_scene0001.yaml", {"--targets", "Can1"});
  ExpectPickedCleanly(r, 1);
  EXPECT_TRUE(PickTask(r.report, "panda", "Can1").at("success").get<bool>());
  EXPECT_EQ(ObjectStatus(r.report, "Can1"), "in_safe_region");
  EXPECT_NE(r.out.output.find("added safe region 'safe_panda'"), std::string::npos) << r.out.output;
  EXPECT_NE(r.out.output.find("('Cube'): overlaps object 'Object3'; kept in place as a fixture"),
            std::string::npos)
      << r.out.output;
}

// A user asks a running run for one more target (`mrtmp add-targets`, paper sec. 3.2 has
// all targets known up front): an unknown id is refused with the reason, a real object is
// accepted, gets a round of its own and is picked; the report counts it.
TEST(PickTest, ATargetAddedDuringTheRunGetsANewRoundAndIsPicked) {
  using namespace std::chrono_literals;
  const DomainLock domain = DomainLock::Acquire();
  const std::string dir = FreshDir();
  const std::string d = std::to_string(domain.id());
  Background bg;
  // Three times real time: slow enough that the run is still going when the request comes.
  bg.Start("run", Bin("mrtmp"),
           {"run", "--domain", d, "--run-dir", dir, "--timeout", "150", "--time-scale", "3",
            "--scene", Source("tests/system/scenes/open_target.yaml")});
  ASSERT_TRUE(bg.WaitFor(
      [&] { return bg.output().find("round 1: allocation 1") != std::string::npos; }, 60s))
      << bg.output();
  const Outcome bad = RunCommand(Bin("mrtmp"), {"add-targets", "--domain", d, "zz"});
  EXPECT_NE(bad.status, 0) << bad.output;
  EXPECT_NE(bad.output.find("refused: zz: no object of the scene has this id"), std::string::npos)
      << bad.output;
  const Outcome good = RunCommand(Bin("mrtmp"), {"add-targets", "--domain", d, "o1"});
  EXPECT_EQ(good.status, 0) << good.output;
  EXPECT_NE(good.output.find("accepted: [o1]"), std::string::npos) << good.output;
  ASSERT_TRUE(bg.WaitAll(150s)) << bg.output();
  EXPECT_EQ(bg.child(0).status(), 0) << bg.output();
  const json report = ReadJson(dir + "/report.json");
  EXPECT_TRUE(report.at("success").get<bool>()) << report.at("summary");
  EXPECT_EQ(report.at("targets_total"), 2);
  EXPECT_EQ(report.at("targets_picked"), 2);
  EXPECT_EQ(report.at("targets").at("o1").at("status"), "picked");
  EXPECT_EQ(report.at("collisions"), 0);
  EXPECT_EQ(ObjectStatus(report, "o1"), "in_safe_region");
  const json& announcements = ProcessReport(report, "allocator").at("announcements");
  // A round of its own: o1 alone (t1 may be announced again after it, when a slow machine
  // made its agent miss a deadline).
  ASSERT_GE(announcements.size(), 2u);
  EXPECT_TRUE(std::any_of(announcements.begin() + 1, announcements.end(), [](const json& a) {
    return a.at("targets") == json::array({"o1"});
  })) << announcements.dump();
  ASSERT_EQ(report.at("target_requests").size(), 2u);
  EXPECT_EQ(report.at("target_requests")[1].at("accepted"), json::array({"o1"}));
}

}  // namespace
}  // namespace mrtmp::test
