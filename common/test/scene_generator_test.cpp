#include "mrtmp/common/scene_generator.h"

#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

namespace mrtmp {
namespace {

std::string Describe(const std::vector<ConfigError>& problems) {
  std::string s;
  for (const auto& p : problems) s += std::string(p.what()) + "\n";
  return s;
}

TEST(SeededRandomTest, IsTheSameEverywhere) {
  // splitmix64 reference values for seed 0 (Vigna's reference implementation).
  SeededRandom rng(0);
  EXPECT_EQ(rng.NextU64(), 0xe220a8397b1dcdafull);
  EXPECT_EQ(rng.NextU64(), 0x6e789e6aa1b965f4ull);
  SeededRandom u(7);
  for (int i = 0; i < 1000; ++i) {
    const double x = u.Uniform();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
  }
}

TEST(SceneGeneratorTest, SameSeedSameScene) {
  ClutterOptions o;
  o.objects = 20;
  o.seed = 42;
  const Scene a = GenerateClutterScene(o);
  const Scene b = GenerateClutterScene(o);
  EXPECT_EQ(SceneDigest(a), SceneDigest(b));
  o.seed = 43;
  EXPECT_NE(SceneDigest(a), SceneDigest(GenerateClutterScene(o)));
}

TEST(SceneGeneratorTest, KnownSeedGivesKnownScene) {
  // Guards "same seed, same scene on any machine": this digest must never change unless
  // the generator is changed on purpose (then update it and say so in the commit).
  ClutterOptions o;
  o.objects = 16;
  o.seed = 1;
  EXPECT_EQ(SceneDigest(GenerateClutterScene(o)), "624a12cdda4102d3");
}

TEST(SceneGeneratorTest, PaperSetupsAreValid) {
  for (int n : {6, 8, 9, 12, 16, 20, 30, 49, 64}) {
    for (double clutter : {0.0, 0.5, 1.0}) {
      ClutterOptions o;
      o.objects = n;
      o.clutter = clutter;
      o.seed = static_cast<std::uint64_t>(n * 7 + clutter * 10);
      const Scene scene = GenerateClutterScene(o);
      SCOPED_TRACE(scene.name);
      EXPECT_EQ(scene.objects.size(), static_cast<std::size_t>(n));
      EXPECT_EQ(scene.targets.size(), 2u);
      const auto problems = ValidateScene(scene);
      EXPECT_TRUE(problems.empty()) << Describe(problems);
      EXPECT_TRUE(ValidateSceneForRun(scene).empty());
      // Every target is within reach of at least one robot.
      for (const auto& t : scene.targets) {
        const Eigen::Vector2d p = scene.FindObject(t)->X_WO.translation().head<2>();
        bool reachable = false;
        for (const auto& r : scene.robots) reachable |= WithinGeneratorReach(r, p, o);
        EXPECT_TRUE(reachable) << t;
      }
    }
  }
}

TEST(SceneGeneratorTest, TwoPandasFaceEachOther) {
  const Scene scene = GenerateClutterScene({});
  ASSERT_EQ(scene.robots.size(), 2u);
  const auto& r1 = scene.robots[0];
  const auto& r2 = scene.robots[1];
  EXPECT_LT(r1.X_WB.translation().x(), 0);
  EXPECT_GT(r2.X_WB.translation().x(), 0);
  // Each robot's x axis points at the other.
  const Eigen::Vector3d d = (r2.X_WB.translation() - r1.X_WB.translation()).normalized();
  EXPECT_NEAR(r1.X_WB.rotation().col(0).dot(d), 1.0, 1e-9);
  EXPECT_NEAR(r2.X_WB.rotation().col(0).dot(-d), 1.0, 1e-9);
  // A safe region beside each shoulder of each robot, off the table.
  ASSERT_EQ(scene.safe_regions.size(), 4u);
  for (const auto& r : scene.safe_regions) {
    const bool beyond_x =
        std::abs(r.X_WS.translation().x()) - r.size_x / 2 >= scene.tables[0].size_x / 2 - 1e-9;
    const bool beyond_y =
        std::abs(r.X_WS.translation().y()) - r.size_y / 2 >= scene.tables[0].size_y / 2 - 1e-9;
    EXPECT_TRUE(beyond_x || beyond_y) << r.id;
  }
}

TEST(SceneGeneratorTest, MoreRobotsSurroundALargerTable) {
  for (int robots : {3, 4, 8, 16, 32}) {
    ClutterOptions o;
    o.robots = robots;
    o.objects = 8 * robots;
    const Scene scene = GenerateClutterScene(o);
    SCOPED_TRACE(scene.name);
    EXPECT_EQ(scene.robots.size(), static_cast<std::size_t>(robots));
    EXPECT_GE(scene.tables[0].size_x, 1.0);
    const auto problems = ValidateScene(scene);
    EXPECT_TRUE(problems.empty()) << Describe(problems);
    std::set<std::string> ids;
    for (const auto& r : scene.robots) {
      ids.insert(r.id);
      // Outside the table, facing it square to its nearest edge.
      const Eigen::Vector2d p = r.X_WB.translation().head<2>();
      EXPECT_GT(std::max(std::abs(p.x()), std::abs(p.y())), scene.tables[0].size_x / 2);
      const Eigen::Vector2d inward = std::abs(p.x()) > std::abs(p.y())
                                         ? Eigen::Vector2d(-std::copysign(1.0, p.x()), 0)
                                         : Eigen::Vector2d(0, -std::copysign(1.0, p.y()));
      EXPECT_NEAR(r.X_WB.rotation().col(0).head<2>().dot(inward), 1.0, 1e-9);
    }
    EXPECT_EQ(ids.size(), static_cast<std::size_t>(robots));
  }
}

TEST(SceneGeneratorTest, WorkCellsAreTwoPandaTablesOutOfEachOthersReach) {
  ClutterOptions o;
  o.cells = 3;
  o.objects = 12;
  o.num_targets = 2;
  o.seed = 7;
  const Scene scene = GenerateClutterScene(o);
  EXPECT_EQ(scene.name, "clutter_k3_n12_c50_s7");
  const auto problems = ValidateScene(scene);
  ASSERT_TRUE(problems.empty()) << Describe(problems);
  EXPECT_TRUE(ValidateSceneForRun(scene).empty());
  ASSERT_EQ(scene.tables.size(), 3u);
  ASSERT_EQ(scene.robots.size(), 6u);
  EXPECT_EQ(scene.objects.size(), 36u);
  EXPECT_EQ(scene.targets.size(), 6u);
  EXPECT_EQ(scene.safe_regions.size(), 12u);
  for (int k = 0; k < 3; ++k) {
    const Table& t = scene.tables[k];
    EXPECT_EQ(t.id, "cell" + std::to_string(k + 1));
    EXPECT_NEAR(t.X_WT.translation().y(), (k - 1) * kCellPitch, 1e-12);
    // r1, r2 at cell1, r3, r4 at cell2, ...
    for (int i : {2 * k, 2 * k + 1}) {
      EXPECT_EQ(scene.CellOf(scene.robots[i]), t.id) << scene.robots[i].id;
      EXPECT_EQ(scene.robots[i].id, "r" + std::to_string(i + 1));
    }
  }
  // Each cell has its own objects and targets, on its own table; no arm reaches (Panda:
  // about 0.86 m) into another cell.
  std::map<std::string, int> targets_per_cell;
  for (const auto& t : scene.targets) {
    const Table* on = scene.TableUnder(scene.FindObject(t)->X_WO.translation().head<2>());
    ASSERT_NE(on, nullptr) << t;
    ++targets_per_cell[on->id];
  }
  EXPECT_EQ(targets_per_cell,
            (std::map<std::string, int>{{"cell1", 2}, {"cell2", 2}, {"cell3", 2}}));
  for (const auto& r : scene.robots) {
    const Eigen::Vector2d b = r.X_WB.translation().head<2>();
    for (const auto& obj : scene.objects) {
      const Table* on = scene.TableUnder(obj.X_WO.translation().head<2>());
      ASSERT_NE(on, nullptr) << obj.id;
      if (on->id != scene.CellOf(r)) {
        EXPECT_GT((obj.X_WO.translation().head<2>() - b).norm(), 1.2) << r.id << " " << obj.id;
      }
    }
    for (const auto& region : scene.safe_regions) {
      const bool own = (region.X_WS.translation().head<2>() - b).norm() < 0.9;
      EXPECT_EQ(own, region.id.rfind("safe_" + r.id, 0) == 0 &&
                         (region.id.size() == r.id.size() + 5 || region.id[r.id.size() + 5] == '_'))
          << r.id << " " << region.id;
    }
  }
  // Cell 1 is the one-table scene of the same seed, moved; cell 2 that of the next seed.
  for (int k : {0, 1}) {
    ClutterOptions one = o;
    one.cells = 0;
    one.seed = o.seed + k;
    const Scene alone = GenerateClutterScene(one);
    for (std::size_t i = 0; i < alone.objects.size(); ++i) {
      const SceneObject& moved = scene.objects[k * 12 + i];
      EXPECT_EQ(moved.id, "o" + std::to_string(k * 12 + i + 1));
      EXPECT_TRUE((moved.X_WO.translation() - alone.objects[i].X_WO.translation() -
                   Eigen::Vector3d(0, (k - 1) * kCellPitch, 0))
                      .isZero(1e-12));
    }
  }
  // Same options, same scene; written and read back, the same digest.
  EXPECT_EQ(SceneDigest(scene), SceneDigest(GenerateClutterScene(o)));
  EXPECT_EQ(SceneDigest(scene), SceneDigest(ParseScene(SceneToYaml(scene), "cells.yaml", "")));
  o.cells = 65;
  EXPECT_THROW(GenerateClutterScene(o), ConfigError);
}

TEST(SceneGeneratorTest, ClutterDegreePacksObjectsCloser) {
  auto mean_nearest = [](double clutter) {
    ClutterOptions o;
    o.objects = 30;
    o.clutter = clutter;
    o.seed = 5;
    const Scene s = GenerateClutterScene(o);
    double sum = 0;
    for (const auto& a : s.objects) {
      double best = 1e9;
      for (const auto& b : s.objects) {
        if (&a != &b) best = std::min(best, (a.X_WO.translation() - b.X_WO.translation()).norm());
      }
      sum += best;
    }
    return sum / s.objects.size();
  };
  const double loose = mean_nearest(0.0);
  const double dense = mean_nearest(1.0);
  EXPECT_LT(dense, 0.8 * loose) << "loose " << loose << " dense " << dense;
}

TEST(SceneGeneratorTest, ImpossibleRequestsAreConfigErrors) {
  ClutterOptions o;
  o.objects = 2000;
  EXPECT_THROW(GenerateClutterScene(o), ConfigError);
  o.objects = 0;
  EXPECT_THROW(GenerateClutterScene(o), ConfigError);
  o = {};
  o.num_targets = 99;
  EXPECT_THROW(GenerateClutterScene(o), ConfigError);
  o = {};
  o.clutter = 1.5;
  EXPECT_THROW(GenerateClutterScene(o), ConfigError);
}

}  // namespace
}  // namespace mrtmp
