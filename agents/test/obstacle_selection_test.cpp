#include "mrtmp/agents/obstacle_selection.h"

#include <gtest/gtest.h>

#include "motion/panda.h"
#include "test_objects.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::agents {
namespace {

using test::Can;

// A thin box 0.04 m deep and `width` wide, 0.1 m tall, on the table.
SceneObject Plank(double width, double x, double y) {
  SceneObject o;
  o.id = "plank";
  o.shape = Shape::Box(0.04, width, 0.1);
  o.X_WO = MakePose({x, y, 0.80}, 0, 0, 0);
  return o;
}

Scene WithObjects(std::vector<SceneObject> objects) {
  Scene scene = LoadScene(DataDir() / "scenes" / "two_pandas_example.yaml");
  scene.objects = std::move(objects);
  scene.targets = {scene.objects.front().id};
  return scene;
}

Selection SelectFor(const Scene& scene, const std::string& robot = "r1",
                    ObstacleSelectionOptions options = {}) {
  const ObstacleSelector selector(motion::test::PandaModel(), *scene.FindRobot(robot), scene,
                                  options);
  return selector.Select(scene, scene.targets.front());
}

TEST(ObstacleSelectionTest, TargetInTheOpenNeedsNothingMoved) {
  const Selection s = SelectFor(WithObjects({Can("t", -0.1, 0.0), Can("far", 0.35, 0.3)}));
  ASSERT_TRUE(s.feasible) << s.reason;
  EXPECT_GT(s.alpha, 0.5);
  EXPECT_LT(s.beta, -0.5);
  EXPECT_GE(s.feasible_angles.size(), 5u);
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_LT((s.triangle[1] - s.triangle[0]).norm(), 1e-12)
      << "nothing in the wedge: rays of no length";
}

// Boxed in on the robot's side only: those objects, not the one behind the target.
TEST(ObstacleSelectionTest, ObjectsOnTheRobotsSideAreSelected) {
  const Selection s = SelectFor(WithObjects(
      {Can("t", 0.0, 0.0), Can("front", -0.09, 0.0), Can("left", -0.07, 0.08),
       Can("right", -0.07, -0.08), Can("behind", 0.25, 0.0), Can("toward_base", -0.3, 0.02)}));
  ASSERT_TRUE(s.feasible) << s.reason;
  EXPECT_EQ(s.obstacles, (std::vector<std::string>{"front", "left", "right", "toward_base"}));
  // The rays reach past the farthest object in the wedge.
  EXPECT_GT((s.triangle[1] - s.triangle[0]).norm(), 0.27);
  EXPECT_GT(s.inflation, 0.05);
  EXPECT_LT(s.inflation, 0.2);
}

// Each robot sees the same target from its own side. (Objects closer to the target than
// the end-effector's radius count from every side: the inflation rounds the apex.)
TEST(ObstacleSelectionTest, EachRobotSelectsItsOwnSide) {
  const Scene scene =
      WithObjects({Can("t", 0.0, 0.0), Can("r1_side", -0.2, 0.0), Can("r2_side", 0.25, 0.0)});
  const Selection s1 = SelectFor(scene, "r1");
  const Selection s2 = SelectFor(scene, "r2");
  ASSERT_TRUE(s1.feasible && s2.feasible);
  EXPECT_EQ(s1.obstacles, std::vector<std::string>{"r1_side"});
  EXPECT_EQ(s2.obstacles, std::vector<std::string>{"r2_side"});
}

// An object lying across the approach counts though every corner of it is outside the
// wedge: the footprint is clipped to the wedge, not sampled at its corners.
TEST(ObstacleSelectionTest, AnObjectAcrossTheWedgeLengthensTheRays) {
  const Selection s = SelectFor(WithObjects({Can("t", 0.0, 0.0), Plank(1.3, -0.3, 0.0)}));
  ASSERT_TRUE(s.feasible) << s.reason;
  EXPECT_EQ(s.obstacles, std::vector<std::string>{"plank"});
  EXPECT_GT((s.triangle[1] - s.triangle[0]).norm(), 0.3);
}

// A wall beside the target rules out the grasps from its side: the wedge leans away from
// it, and of two objects placed symmetrically outside a symmetric wedge, only the one in
// the leaning wedge counts.
TEST(ObstacleSelectionTest, AOneSidedWallLeansTheWedge) {
  const Eigen::Vector2d c(-0.05, 0.0), d0(-1, 0);
  const auto at = [&](const std::string& id, double angle) {
    const Eigen::Vector2d p =
        c + 0.25 * Eigen::Vector2d(d0.x() * std::cos(angle) - d0.y() * std::sin(angle),
                                   d0.x() * std::sin(angle) + d0.y() * std::cos(angle));
    return Can(id, p.x(), p.y());
  };
  Scene scene = WithObjects({Can("t", c.x(), c.y()), at("plus", 1.22), at("minus", -1.22)});
  const Selection open = SelectFor(scene);
  ASSERT_TRUE(open.feasible);
  EXPECT_TRUE(open.obstacles.empty()) << "both beyond the 120-degree wedge";
  Fixture wall;
  wall.id = "wall";
  wall.shape = Shape::Box(0.35, 0.02, 0.3);
  wall.X_WF = MakePose({-0.075, 0.08, 0.90}, 0, 0, 0);
  scene.fixtures.push_back(wall);
  const Selection s = SelectFor(scene);
  ASSERT_TRUE(s.feasible) << s.reason;
  EXPECT_GT(std::abs(s.alpha + s.beta), 0.3) << "alpha " << s.alpha << " beta " << s.beta;
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0], s.alpha + s.beta > 0 ? "plus" : "minus");
}

// Walls on both sides leave one feasible angle, straight from the robot: the wedge is a
// ray, and what lies across it counts, what lies beside it does not.
TEST(ObstacleSelectionTest, ASingleFeasibleAngleSelectsAlongItsRay) {
  Scene scene =
      WithObjects({Can("t", -0.05, 0.0), Plank(0.1, -0.35, 0.0), Can("beside", -0.25, 0.17)});
  for (double y : {0.1, -0.1}) {
    Fixture wall;
    wall.id = y > 0 ? "wall_left" : "wall_right";
    wall.shape = Shape::Box(0.06, 0.02, 0.3);
    wall.X_WF = MakePose({-0.05, y, 0.90}, 0, 0, 0);
    scene.fixtures.push_back(wall);
  }
  ObstacleSelectionOptions options;
  options.angles = 3;  // -pi/2, 0, pi/2
  const Selection s = SelectFor(scene, "r1", options);
  ASSERT_TRUE(s.feasible) << s.reason;
  ASSERT_EQ(s.feasible_angles, std::vector<double>{0.0});
  EXPECT_EQ(s.obstacles, std::vector<std::string>{"plank"});
  EXPECT_NEAR((s.triangle[1] - s.triangle[0]).norm(), 0.32, 0.005) << "to the plank's far side";
}

// Footprints count, not centres.
TEST(ObstacleSelectionTest, AFootprintInsideCountsEvenWithItsCentreOutside) {
  Scene scene = WithObjects({Can("t", 0.0, 0.0), Plank(0.2, -0.2, 0.2), Can("can", -0.2, 0.2)});
  const std::array<Eigen::Vector2d, 3> tri = {Eigen::Vector2d(0, 0), Eigen::Vector2d(-0.4, 0.2),
                                              Eigen::Vector2d(-0.4, -0.2)};
  // Both centres lie 0.089 m from the triangle, beyond the 0.05 m inflation; the plank
  // reaches down to its edge, the can does not.
  const auto inside = ObjectsInInflatedTriangle(scene, tri, 0.05, "t");
  EXPECT_EQ(inside, std::vector<std::string>{"plank"});
}

// A robot works at its own table: a target of another work cell is infeasible for it,
// by name, and not for the robots of that cell.
TEST(ObstacleSelectionTest, ATargetOfAnotherWorkCellIsInfeasible) {
  ClutterOptions o;
  o.cells = 2;
  o.objects = 6;
  o.num_targets = 1;
  Scene scene = GenerateClutterScene(o);
  const std::string target = scene.targets.back();  // in cell2
  ASSERT_EQ(scene.TableUnder(scene.FindObject(target)->X_WO.translation().head<2>())->id, "cell2");
  scene.targets = {target};
  const Selection s = SelectFor(scene, "r1");
  EXPECT_FALSE(s.feasible);
  EXPECT_EQ(s.reason, "on table 'cell2', not this robot's work cell 'cell1'");
  // Its own cell's robots select for it as usual: at least one reaches it.
  bool reached = false;
  for (const char* robot : {"r3", "r4"}) {
    const Selection own = SelectFor(scene, robot);
    EXPECT_EQ(own.reason.find("work cell"), std::string::npos) << robot;
    reached = reached || own.feasible;
  }
  EXPECT_TRUE(reached);
}

TEST(ObstacleSelectionTest, TargetOutOfReachIsInfeasible) {
  const Selection s = SelectFor(WithObjects({Can("t", 0.42, 0.45)}));
  EXPECT_FALSE(s.feasible);
  EXPECT_FALSE(s.reason.empty());
  EXPECT_TRUE(s.obstacles.empty());
  Scene unknown_target = WithObjects({Can("t", 0.0, 0.0)});
  unknown_target.targets = {"nope"};
  const Selection unknown = SelectFor(unknown_target);
  EXPECT_FALSE(unknown.feasible);
  EXPECT_NE(unknown.reason.find("no object 'nope'"), std::string::npos);
}

}  // namespace
}  // namespace mrtmp::agents
