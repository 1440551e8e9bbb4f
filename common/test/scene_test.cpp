#include "mrtmp/common/scene.h"

#include <cmath>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/scene_generator.h"
#include "mrtmp/common/yaml_field.h"

namespace mrtmp {
namespace {

// A small valid scene; tests replace one piece at a time with `Mutate`.
const std::string kValid = R"(mrtmp_scene: 1
name: unit
table:
  pose: {position: [0, 0, 0.75], yaw: 0}
  size: [0.9, 1.0]
  thickness: 0.05
robots:
  - id: r1
    description: mrtmp://robots/panda.urdf
    base: {position: [-0.55, 0, 0.75], yaw: 0}
    initial_joints: [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.04]
safe_regions:
  - id: safe
    pose: {position: [-0.7, -0.45, 0.75], yaw: 0}
    size: [0.3, 0.3]
targets: [a]
objects:
  - {id: a, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0, 0, 0.81], yaw: 0}}
  - {id: b, shape: box, size: [0.05, 0.05, 0.12], pose: {position: [0.2, 0, 0.81], yaw: 0.5}}
)";

std::string Mutate(const std::string& from, const std::string& to) {
  const auto at = kValid.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  std::string text = kValid;
  return text.replace(at, from.size(), to);
}

Scene Parse(const std::string& text) { return ParseScene(text, "test.yaml", ""); }

// The problems ParseScene + ValidateScene report for a scene text (empty when valid).
std::vector<ConfigError> Problems(const std::string& text) {
  try {
    return ValidateScene(Parse(text));
  } catch (const ConfigError& e) {
    return {e};
  }
}

void ExpectProblem(const std::string& text, const std::string& field, const std::string& value,
                   const std::string& problem_part) {
  const auto problems = Problems(text);
  ASSERT_FALSE(problems.empty()) << "expected a problem with " << field;
  bool found = false;
  for (const auto& p : problems) {
    if (p.field() == field && p.value() == value &&
        p.problem().find(problem_part) != std::string::npos) {
      found = true;
      EXPECT_EQ(p.source(), "test.yaml");
    }
  }
  std::string all;
  for (const auto& p : problems) all += std::string(p.what()) + "\n";
  EXPECT_TRUE(found) << "wanted " << field << " = " << value << ": ..." << problem_part
                     << "\ngot:\n"
                     << all;
}

TEST(SceneTest, ParsesTheValidScene) {
  const Scene scene = Parse(kValid);
  EXPECT_EQ(scene.name, "unit");
  ASSERT_EQ(scene.objects.size(), 2u);
  EXPECT_EQ(scene.objects[0].shape.kind, Shape::Kind::kCylinder);
  EXPECT_DOUBLE_EQ(scene.objects[0].shape.radius, 0.03);
  EXPECT_DOUBLE_EQ(scene.objects[0].shape.length, 0.12);
  EXPECT_EQ(scene.objects[1].shape.kind, Shape::Kind::kBox);
  EXPECT_NEAR(Yaw(scene.objects[1].X_WO), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(scene.objects[1].mass, 0.2);  // default
  ASSERT_EQ(scene.robots.size(), 1u);
  EXPECT_EQ(scene.robots[0].initial_joints.size(), 8u);
  EXPECT_EQ(scene.targets, std::vector<std::string>{"a"});
  EXPECT_TRUE(ValidateScene(scene).empty());
  EXPECT_TRUE(ValidateSceneForRun(scene).empty());
}

TEST(SceneTest, WriteThenReadKeepsTheContent) {
  const Scene scene = Parse(kValid);
  const Scene again = Parse(SceneToYaml(scene));
  EXPECT_EQ(SceneDigest(scene), SceneDigest(again));
  EXPECT_TRUE(ValidateScene(again).empty());
}

TEST(SceneTest, DigestChangesWithContent) {
  EXPECT_NE(SceneDigest(Parse(kValid)),
            SceneDigest(Parse(Mutate("position: [0.2, 0, 0.81]", "position: [0.25, 0, 0.81]"))));
}

// The fixed digest leaves out where objects are, and only that.
TEST(SceneTest, FixedDigestIgnoresObjectPosesOnly) {
  const Scene scene = Parse(kValid);
  Scene moved = scene;
  moved.objects[0].X_WO.translation().x() += 0.05;
  EXPECT_NE(SceneDigest(moved), SceneDigest(scene));
  EXPECT_EQ(FixedSceneDigest(moved), FixedSceneDigest(scene));
  EXPECT_NE(FixedSceneDigest(scene), SceneDigest(scene));
  Scene heavier = scene;
  heavier.objects[0].mass += 0.1;
  EXPECT_NE(FixedSceneDigest(heavier), FixedSceneDigest(scene));
  Scene other_robot = scene;
  other_robot.robots[0].X_WB.translation().y() += 0.01;
  EXPECT_NE(FixedSceneDigest(other_robot), FixedSceneDigest(scene));
}

TEST(SceneTest, OverlappingObjects) {
  ExpectProblem(Mutate("position: [0.2, 0, 0.81]", "position: [0.05, 0, 0.81]"), "objects[0] ('a')",
                "", "overlaps object 'b'");
}

TEST(SceneTest, TouchingObjectsAreFine) {
  // Cylinder radius 0.03 and box half side 0.025: 0.055 apart they touch.
  EXPECT_TRUE(
      Problems(Mutate("position: [0.2, 0, 0.81], yaw: 0.5", "position: [0.0555, 0, 0.81], yaw: 0"))
          .empty());
}

// kValid with a second table (work cell) beside the first, 2 m along y, and object b on it.
std::string TwoCells(const std::string& second_pose = "{position: [0, 2, 0.75], yaw: 0}") {
  std::string text = Mutate(R"(table:
  pose: {position: [0, 0, 0.75], yaw: 0}
  size: [0.9, 1.0]
  thickness: 0.05
)",
                            "tables:\n  - id: west\n    pose: {position: [0, 0, 0.75], yaw: 0}\n"
                            "    size: [0.9, 1.0]\n  - id: east\n    pose: " +
                                second_pose + "\n    size: [0.9, 1.0]\n");
  const std::string b = "position: [0.2, 0, 0.81]";
  return text.replace(text.find(b), b.size(), "position: [0.2, 2, 0.81]");
}

TEST(SceneTest, WorkCellsAreTablesWithIds) {
  const Scene scene = Parse(TwoCells());
  ASSERT_EQ(scene.tables.size(), 2u);
  EXPECT_EQ(scene.tables[0].id, "west");
  EXPECT_EQ(scene.tables[1].id, "east");
  EXPECT_EQ(scene.tables[1].origin.field, "tables[1]");
  EXPECT_TRUE(ValidateScene(scene).empty()) << ValidateScene(scene).front().what();
  // b stands on the second table; the robot's cell is the table nearest its base.
  ASSERT_NE(scene.TableUnder({0.2, 2}), nullptr);
  EXPECT_EQ(scene.TableUnder({0.2, 2})->id, "east");
  EXPECT_EQ(scene.TableUnder({0.2, 1}), nullptr);
  EXPECT_EQ(scene.CellOf(scene.robots[0]), "west");
  EXPECT_EQ(scene.NearestTable({0.3, 1.6}).id, "east");
  // Written and read again: the same tables.
  const Scene again = Parse(SceneToYaml(scene));
  EXPECT_EQ(SceneDigest(scene), SceneDigest(again));
  ASSERT_EQ(again.tables.size(), 2u);
  EXPECT_EQ(again.tables[1].id, "east");
  EXPECT_NE(SceneDigest(scene), SceneDigest(Parse(TwoCells("{position: [0, 2.1, 0.75], yaw: 0}"))));
  // One table keeps its old form and digest.
  EXPECT_NE(SceneToYaml(Parse(kValid)).find("table:"), std::string::npos);
  EXPECT_EQ(SceneToYaml(Parse(kValid)).find("tables:"), std::string::npos);
}

TEST(SceneTest, WorkCellTablesAreChecked) {
  // The world simulates one support plane.
  ExpectProblem(TwoCells("{position: [0, 2, 0.8], yaw: 0}"), "tables[1].pose.position", "0.8",
                "at the height of table 'west'");
  ExpectProblem(TwoCells("{position: [0, 0.5, 0.75], yaw: 0}"), "tables[1].pose.position", "",
                "overlaps table 'west'");
  {
    std::string text = TwoCells();
    text.replace(text.find("id: east"), 8, "id: west");
    ExpectProblem(text, "tables[1].id", "west", "duplicate");
  }
  {
    std::string text = TwoCells();
    const std::string id = "  - id: east\n    pose";
    text.replace(text.find(id), id.size(), "  - pose");
    ExpectProblem(text, "tables[1].id", "", "missing");
  }
  // An object between the tables stands on neither.
  {
    std::string text = TwoCells();
    text.replace(text.find("position: [0.2, 2, 0.81]"), 24, "position: [0.2, 1, 0.81]");
    ExpectProblem(text, "objects[1] ('b').pose.position", "[0.2, 1, 0.81]", "off the table");
  }
  ExpectProblem(Mutate("table:\n", "tables: []\ntable:\n"), "tables", "[]", "not both");
}

TEST(SceneTest, ObjectOffTheTable) {
  ExpectProblem(Mutate("position: [0.2, 0, 0.81]", "position: [0.44, 0, 0.81]"),
                "objects[1] ('b').pose.position", "[0.44, 0, 0.81]", "off the table");
}

TEST(SceneTest, FloatingObject) {
  ExpectProblem(Mutate("position: [0.2, 0, 0.81]", "position: [0.2, 0, 0.85]"),
                "objects[1] ('b').pose.position", "[0.2, 0, 0.85]",
                "floats 0.0400 m above the table");
}

TEST(SceneTest, SinkingObject) {
  ExpectProblem(Mutate("position: [0.2, 0, 0.81]", "position: [0.2, 0, 0.8]"),
                "objects[1] ('b').pose.position", "[0.2, 0, 0.8]", "sinks 0.0100 m into the table");
}

TEST(SceneTest, ObjectInASafeRegionIsSupported) {
  EXPECT_TRUE(
      Problems(Mutate("position: [0.2, 0, 0.81]", "position: [-0.7, -0.45, 0.81]")).empty());
}

TEST(SceneTest, LyingCylinderRestsOnItsSide) {
  EXPECT_TRUE(Problems(Mutate("position: [0, 0, 0.81], yaw: 0}",
                              "position: [0, 0.2, 0.78], rpy: [1.5707963267948966, 0, 0]}"))
                  .empty());
}

TEST(SceneTest, UnknownTarget) {
  ExpectProblem(Mutate("targets: [a]", "targets: [a, zz]"), "targets[1]", "zz",
                "unknown target id");
}

TEST(SceneTest, DuplicateTarget) {
  ExpectProblem(Mutate("targets: [a]", "targets: [a, a]"), "targets[1]", "a", "duplicate target");
}

TEST(SceneTest, DuplicateObjectIds) {
  ExpectProblem(Mutate("{id: b,", "{id: a,"), "objects[1].id", "a", "duplicate object/fixture id");
}

TEST(SceneTest, DuplicateRobotIds) {
  const std::string robot =
      "  - id: r1\n    description: mrtmp://robots/panda.urdf\n"
      "    base: {position: [0.55, 0, 0.75], yaw: 3.14}\n"
      "    initial_joints: [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.04]\n";
  ExpectProblem(Mutate("safe_regions:", robot + "safe_regions:"), "robots[1].id", "r1",
                "duplicate robot id");
}

// A robot id names its agent's DDS partition and certificate: no glob or path characters.
TEST(SceneTest, RobotIdsArePlainNames) {
  ExpectProblem(Mutate("  - id: r1\n", "  - id: r*\n"), "robots[0].id", "r*",
                "robot ids take only letters");
  ExpectProblem(Mutate("  - id: r1\n", "  - id: a/b\n"), "robots[0].id", "a/b",
                "robot ids take only letters");
}

// The id of one of several tables names its work cell's DDS partition of the world's states.
TEST(SceneTest, WorkCellIdsArePlainNames) {
  std::string text = TwoCells();
  text.replace(text.find("id: east"), 8, "id: \"e*st\"");
  ExpectProblem(text, "tables[1].id", "e*st", "the ids of several tables take only letters");
}

TEST(SceneTest, NanAndInfAreRejected) {
  ExpectProblem(Mutate("position: [0.2, 0, 0.81]", "position: [.nan, 0, 0.81]"),
                "objects[1].pose.position[0]", ".nan", "must be a finite number");
  ExpectProblem(Mutate("radius: 0.03", "radius: .inf"), "objects[0].radius", ".inf",
                "must be a finite number");
  ExpectProblem(Mutate("0.785, 0.04]", "0.785, -.inf]"), "robots[0].initial_joints[7]", "-.inf",
                "must be a finite number");
}

TEST(SceneTest, NonPositiveSizes) {
  ExpectProblem(Mutate("radius: 0.03", "radius: -0.03"), "objects[0].radius", "-0.03",
                "must be positive");
  ExpectProblem(Mutate("size: [0.05, 0.05, 0.12]", "size: [0.05, 0, 0.12]"), "objects[1].size[1]",
                "0", "box sides must be positive");
  ExpectProblem(Mutate("mass: 0.2", "mass: 0"), "objects[0].mass", "0", "must be positive");
  ExpectProblem(Mutate("size: [0.9, 1.0]", "size: [0.9, -1.0]"), "table.size", "[0.9, -1.0]",
                "table sides must be positive");
  ExpectProblem(Mutate("thickness: 0.05", "thickness: 0"), "table.thickness", "0",
                "must be positive");
  ExpectProblem(Mutate("size: [0.3, 0.3]", "size: [0.3, 0]"), "safe_regions[0] ('safe').size",
                "[0.3, 0]", "must be positive");
}

TEST(SceneTest, MissingRobotDescription) {
  ExpectProblem(Mutate("mrtmp://robots/panda.urdf", "/nonexistent/arm.urdf"),
                "robots[0] ('r1').description", "/nonexistent/arm.urdf",
                "robot description file not found");
  ExpectProblem(Mutate("    description: mrtmp://robots/panda.urdf\n", ""), "robots[0].description",
                "", "missing required field");
}

TEST(SceneTest, InitialJointsMustMatchTheDescription) {
  ExpectProblem(Mutate("0.785, 0.04]", "0.785]"), "robots[0] ('r1').initial_joints", "7 values",
                "has 8 actuated joints");
  ExpectProblem(Mutate("0, -2.356, 0,", "0, 0.5, 0,"), "robots[0] ('r1').initial_joints[3]", "0.5",
                "outside the limits [-3.0718, -0.0698] of joint 'panda_joint4'");
}

TEST(SceneTest, TyposAndBadSyntaxAreNamed) {
  ExpectProblem(Mutate("mass: 0.2,", "mas: 0.2,"), "objects[0].mas", "", "unknown field");
  ExpectProblem(Mutate("shape: cylinder", "shape: sphere"), "objects[0].shape", "sphere",
                "unknown shape");
  ExpectProblem(Mutate("targets: [a]", "targets: [a"), "line 17", "", "not valid YAML");
  ExpectProblem("hello: world\n", "", "", "not a scene");
  ExpectProblem(Mutate("mrtmp_scene: 1", "mrtmp_scene: 7"), "mrtmp_scene", "7",
                "unsupported scene format version");
  ExpectProblem(Mutate("position: [0.2, 0, 0.81], yaw: 0.5",
                       "position: [0.2, 0, 0.81], quaternion_xyzw: [0, 0, 1, 1]"),
                "objects[1].pose.quaternion_xyzw", "[0, 0, 1, 1]", "unit quaternion");
}

TEST(SceneTest, FieldsOfTheOtherShapeAndDuplicateFieldsAreRejected) {
  ExpectProblem(Mutate("size: [0.05, 0.05, 0.12]", "size: [0.05, 0.05, 0.12], radius: 0.1"),
                "objects[1].radius", "0.1", "not a field of a box");
  ExpectProblem(Mutate("radius: 0.03, height: 0.12", "radius: 0.03, height: 0.12, size: [1, 1, 1]"),
                "objects[0].size", "[1, 1, 1]", "not a field of a cylinder");
  ExpectProblem(Mutate("thickness: 0.05", "thickness: 0.05\n  thickness: 0.07"), "table.thickness",
                "", "duplicate field");
}

TEST(SceneTest, SafeRegionsMustBeLevel) {
  ExpectProblem(Mutate("pose: {position: [-0.7, -0.45, 0.75], yaw: 0}",
                       "pose: {position: [-0.7, -0.45, 0.75], rpy: [0.2, 0, 0]}"),
                "safe_regions[0] ('safe').pose", "", "must be level");
}

TEST(SceneTest, NamesBeyondTheWireBoundsAreRejected) {
  ExpectProblem(Mutate("name: unit", "name: " + std::string(130, 'n')), "name",
                std::string(130, 'n'), "longer than 127 characters");
}

TEST(SceneTest, LongIdsAreRejected) {
  const std::string long_id(70, 'x');
  ExpectProblem(Mutate("{id: b,", "{id: " + long_id + ","), "objects[1].id", long_id,
                "longer than 63 characters");
}

TEST(SceneTest, RunNeedsTargetsAndSafeRegions) {
  const Scene scene = Parse(Mutate("targets: [a]", "targets: []"));
  const auto problems = ValidateSceneForRun(scene);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].field(), "targets");
}

TEST(SceneTest, SetTargetsChecksIds) {
  Scene scene = Parse(kValid);
  SetTargets(scene, {"b", "a"}, "--targets");
  EXPECT_EQ(scene.targets, (std::vector<std::string>{"b", "a"}));
  try {
    SetTargets(scene, {"a", "q"}, "--targets");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.source(), "--targets");
    EXPECT_EQ(e.field(), "targets[1]");
    EXPECT_EQ(e.value(), "q");
  }
}

TEST(SceneTest, LoadSceneReportsEveryProblem) {
  const std::string path =
      ::testing::TempDir() + "/bad_scene_" + std::to_string(::getpid()) + ".yaml";
  {
    std::string text = Mutate("targets: [a]", "targets: [zz]");
    text.replace(text.find("position: [0.2, 0, 0.81]"), 24, "position: [0.2, 0, 0.9]");
    std::ofstream(path) << text;
  }
  try {
    LoadScene(path);
    FAIL() << "expected SceneError";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.problems().size(), 2u);
    EXPECT_EQ(e.source(), path);
    EXPECT_NE(std::string(e.what()).find("zz"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("floats"), std::string::npos);
  }
  EXPECT_THROW(LoadScene("/nonexistent/scene.yaml"), ConfigError);
}

TEST(SceneTest, ExampleScenesLoad) {
  for (const char* name : {"two_pandas_example.yaml"}) {
    const Scene scene = LoadScene(DataDir() / "scenes" / name);
    EXPECT_TRUE(ValidateSceneForRun(scene).empty()) << name;
  }
}

TEST(SceneTest, DocsShowTheExampleSceneVerbatim) {
  const std::string doc = ReadFile(DataDir().parent_path() / "docs" / "scenes.md");
  const std::string example = ReadFile(DataDir() / "scenes" / "two_pandas_example.yaml");
  EXPECT_NE(doc.find("```yaml\n" + example + "```"), std::string::npos)
      << "docs/scenes.md must show deploy/scenes/two_pandas_example.yaml verbatim";
}

TEST(MoveItImportTest, MotionBenchMakerTablePick) {
  const std::string path = std::string(MRTMP_TEST_DATA_DIR) + "/mbm_table_pick_scene0001.yaml";
  const std::string text = ReadFile(path);
  EXPECT_EQ(DetectSceneFormat(text, path), SceneFormat::kMoveIt);
  std::vector<std::string> warnings;
  const Scene scene = ParseScene(text, path, "", {}, &warnings);
  // table_top is the table; its frame sits on the top surface.
  EXPECT_NEAR(scene.tables[0].X_WT.translation().z(), 0.1984669621486253 + 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(scene.tables[0].size_x, 1.2);
  EXPECT_DOUBLE_EQ(scene.tables[0].size_y, 2.0);
  EXPECT_EQ(scene.tables[0].origin.field, "world.collision_objects[11].primitives[0]");
  // Cube and Object3 interpenetrate (a collision world, not a physical one): both stay
  // where they are, as fixtures, beside the four legs.
  std::vector<std::string> ids, fixtures;
  for (const auto& o : scene.objects) ids.push_back(o.id);
  for (const auto& f : scene.fixtures) fixtures.push_back(f.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"Can1", "Object1", "Object2", "Object4", "Object5"}));
  ASSERT_EQ(fixtures.size(), 6u);
  EXPECT_EQ(fixtures[4], "Cube");
  EXPECT_EQ(fixtures[5], "Object3");
  // MoveIt cylinders are [height, radius].
  EXPECT_DOUBLE_EQ(scene.objects[0].shape.radius, 0.03);
  EXPECT_DOUBLE_EQ(scene.objects[0].shape.length, 0.12);
  // Every object now rests on the table top.
  for (const auto& o : scene.objects) {
    EXPECT_NEAR(LowestPoint(o.shape, o.X_WO), scene.tables[0].X_WT.translation().z(), 1e-9) << o.id;
  }
  ASSERT_EQ(scene.robots.size(), 1u);
  EXPECT_EQ(scene.robots[0].id, "panda");
  EXPECT_TRUE(scene.robots[0].X_WB.isApprox(Pose::Identity()));
  // The scene's placeholder joints (all 0, in self-collision) are MoveIt's unset state: the
  // robot starts in the ready pose instead, with a warning.
  EXPECT_EQ(scene.robots[0].initial_joints,
            LoadRobotDescription(scene.robots[0].description_path.string()).Config().ready);
  bool joints_warned = false, placed_warned = false, fixture_warned = false;
  for (const auto& w : warnings) {
    joints_warned |= w.find("robot_state: no joint is set") != std::string::npos;
    placed_warned |= w.find("'Can1'): placed onto the table") != std::string::npos;
    fixture_warned |= w.find("('Cube'): overlaps object 'Object3'; kept in place as a fixture") !=
                      std::string::npos;
  }
  EXPECT_TRUE(joints_warned);
  EXPECT_TRUE(placed_warned);
  EXPECT_TRUE(fixture_warned);
  EXPECT_TRUE(ValidateScene(scene).empty());
  // With set joints, the scene's values stand (clamped into the limits).
  SceneLoadOptions keep;
  keep.moveit_keep_unset_joints = true;
  const Scene kept = ParseScene(text, path, "", keep, nullptr);
  EXPECT_DOUBLE_EQ(kept.robots[0].initial_joints[3], -0.0698);

  // It has no safe region; one is added beside the robot, off the table, at the table
  // top's height, and the scene can run.
  Scene runnable = scene;
  runnable.targets = {"Can1"};
  EXPECT_EQ(ValidateSceneForRun(runnable).size(), 1u);
  const auto added = AddDefaultSafeRegions(runnable);
  ASSERT_EQ(added.size(), 1u);
  EXPECT_NE(added[0].find("added safe region 'safe_panda' beside robot 'panda''s right shoulder"),
            std::string::npos)
      << added[0];
  ASSERT_EQ(runnable.safe_regions.size(), 1u);
  const SafeRegion& region = runnable.safe_regions[0];
  EXPECT_NEAR(region.X_WS.translation().z(), runnable.tables[0].X_WT.translation().z(), 1e-12);
  EXPECT_FALSE(ConvexPolygonsOverlap(RectangleFootprint(region.X_WS, 0.18, 0.24),
                                     TableFootprint(runnable.tables[0])));
  EXPECT_TRUE(ValidateScene(runnable).empty());
  EXPECT_TRUE(ValidateSceneForRun(runnable).empty());
}

// Where the right shoulder's place is taken, the region goes to the left; with both taken,
// none is added and the caller is told.
TEST(MoveItImportTest, DefaultSafeRegionsAvoidWhatIsThere) {
  ClutterOptions c;
  c.objects = 6;
  Scene scene = GenerateClutterScene(c);
  scene.safe_regions.clear();
  const Pose X_WB = scene.robots[0].X_WB;
  Fixture post;
  post.id = "post";
  post.shape = Shape::Box(0.1, 0.1, 1.0);
  post.X_WF = X_WB * MakePose({-0.10, -0.51, 0}, 0, 0, 0);  // where r1's right one would go
  scene.fixtures.push_back(post);
  Scene left = scene;
  auto added = AddDefaultSafeRegions(left);
  ASSERT_EQ(left.safe_regions.size(), 2u);
  EXPECT_NE(added[0].find("beside robot 'r1''s left shoulder"), std::string::npos) << added[0];
  EXPECT_NE(added[1].find("beside robot 'r2''s right shoulder"), std::string::npos) << added[1];
  EXPECT_GT((X_WB.inverse() * left.safe_regions[0].X_WS.translation()).y(), 0);
  EXPECT_TRUE(ValidateScene(left).empty());
  post.X_WF = X_WB * MakePose({-0.10, 0.51, 0}, 0, 0, 0);
  scene.fixtures.push_back(post);
  added = AddDefaultSafeRegions(scene);
  ASSERT_EQ(scene.safe_regions.size(), 1u);
  EXPECT_EQ(scene.safe_regions[0].id, "safe_r2");
  EXPECT_NE(added[0].find("no free place for a safe region beside robot 'r1'"), std::string::npos)
      << added[0];
}

TEST(MoveItImportTest, MeshesAreReportedAndZeroQuaternionsRefused) {
  const std::string table = R"(world:
  collision_objects:
    - id: table
      primitives: [{type: box, dimensions: [1, 1, 0.1]}]
      primitive_poses: [{position: [0.5, 0, 0.2], orientation: [0, 0, 0, 1]}]
    - id: mug
      meshes: [{vertices: [], triangles: []}]
)";
  std::vector<std::string> warnings;
  const Scene scene = ParseScene(table, "m.yaml", "", {}, &warnings);
  EXPECT_TRUE(scene.objects.empty());
  bool mesh_warned = false;
  for (const auto& w : warnings) {
    mesh_warned |=
        w.find("world.collision_objects[1].meshes ('mug'): not imported") != std::string::npos;
  }
  EXPECT_TRUE(mesh_warned);
  const std::string zero_base = table + R"(robot_state:
  multi_dof_joint_state:
    transforms: [{translation: [0, 0, 0], rotation: [0, 0, 0, 0]}]
)";
  try {
    ParseScene(zero_base, "m.yaml", "");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "robot_state.multi_dof_joint_state.transforms[0].rotation");
  }
}

TEST(MoveItImportTest, SpheresAreRejectedByField) {
  const std::string text = R"(world:
  collision_objects:
    - id: ball
      primitives: [{type: sphere, dimensions: [0.1]}]
      primitive_poses: [{position: [0, 0, 0], orientation: [0, 0, 0, 1]}]
)";
  try {
    ParseScene(text, "m.yaml", "");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "world.collision_objects[0].primitives[0].type");
    EXPECT_EQ(e.value(), "sphere");
  }
}

}  // namespace
}  // namespace mrtmp
