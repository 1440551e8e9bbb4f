#include "mrtmp/motion/primitives.h"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include "mrtmp/common/scene_generator.h"

namespace mrtmp::motion {
namespace {

using Kind = Primitive::Kind;

std::shared_ptr<fcl::CollisionGeometryd> Fcl(const Primitive& p) {
  switch (p.kind) {
    case Kind::kSphere: return std::make_shared<fcl::Sphered>(p.radius);
    case Kind::kCapsule: return std::make_shared<fcl::Capsuled>(p.radius, 2 * p.half_length);
    case Kind::kBox: return std::make_shared<fcl::Boxd>(2 * p.half.x(), 2 * p.half.y(), 2 * p.half.z());
    case Kind::kCylinder: return std::make_shared<fcl::Cylinderd>(p.radius, 2 * p.half_length);
  }
  return nullptr;
}

double FclDistance(const Primitive& a, const Primitive& b) {
  fcl::CollisionObjectd oa(Fcl(a), a.X_WP), ob(Fcl(b), b.X_WP);
  fcl::DistanceRequestd request;
  fcl::DistanceResultd result;
  fcl::distance(&oa, &ob, request, result);
  return result.min_distance;
}

Primitive Random(SeededRandom& rng, Kind kind) {
  Primitive p;
  p.kind = kind;
  p.radius = rng.Uniform(0.01, 0.08);
  p.half_length = rng.Uniform(0.01, 0.15);
  p.half = {rng.Uniform(0.01, 0.1), rng.Uniform(0.01, 0.1), rng.Uniform(0.01, 0.1)};
  p.X_WP = MakePose({rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2), rng.Uniform(-0.2, 0.2)}, rng.Uniform(-3, 3),
                    rng.Uniform(-1.5, 1.5), rng.Uniform(-3, 3));
  return p;
}

// Our answers against FCL's distance on thousands of random pairs; pairs closer than a
// micrometre to touching are left out (either answer is right there).
TEST(PrimitivesTest, AgreesWithFcl) {
  SeededRandom rng(1);
  const Kind round[] = {Kind::kSphere, Kind::kCapsule};
  const Kind all[] = {Kind::kSphere, Kind::kCapsule, Kind::kBox, Kind::kCylinder};
  int checked = 0, hits = 0;
  for (Kind ka : round) {
    for (Kind kb : all) {
      for (int i = 0; i < 3000; ++i) {
        const Primitive a = Random(rng, ka), b = Random(rng, kb);
        const double d = FclDistance(a, b);
        if (std::abs(d) < 1e-5) continue;
        const auto mine = Intersects(a, b);
        ASSERT_TRUE(mine.has_value());
        EXPECT_EQ(*mine, d < 0 || d == 0) << int(ka) << " vs " << int(kb) << " fcl distance " << d;
        hits += *mine;
        ++checked;
        EXPECT_EQ(*Intersects(b, a), *mine) << "symmetric";
      }
    }
  }
  // Boxes against boxes: the separating-axis test.
  for (int i = 0; i < 5000; ++i) {
    const Primitive a = Random(rng, Kind::kBox), b = Random(rng, Kind::kBox);
    const double d = FclDistance(a, b);
    if (std::abs(d) < 1e-5) continue;
    EXPECT_EQ(*Intersects(a, b), d <= 0) << "box-box fcl distance " << d;
    ++checked;
  }
  EXPECT_GT(checked, 25000);
  EXPECT_GT(hits, 1000) << "both outcomes are exercised";
  EXPECT_FALSE(Intersects(Random(rng, Kind::kBox), Random(rng, Kind::kCylinder)).has_value());
}

TEST(PrimitivesTest, PointAndSegmentDistances) {
  Primitive box;
  box.kind = Kind::kBox;
  box.half = {0.1, 0.2, 0.3};
  EXPECT_DOUBLE_EQ(PointDistance(box, {0.0, 0.0, 0.0}), 0.0);
  EXPECT_NEAR(PointDistance(box, {0.4, 0.0, 0.0}), 0.3, 1e-12);
  EXPECT_NEAR(PointDistance(box, {0.4, 0.6, 0.0}), 0.5, 1e-12);
  Primitive cyl;
  cyl.kind = Kind::kCylinder;
  cyl.radius = 0.1;
  cyl.half_length = 0.2;
  EXPECT_NEAR(PointDistance(cyl, {0.4, 0.0, 0.0}), 0.3, 1e-12);
  EXPECT_NEAR(PointDistance(cyl, {0.0, 0.0, 0.5}), 0.3, 1e-12);
  EXPECT_NEAR(SegmentSegmentDistance({0, 0, 0}, {1, 0, 0}, {0.5, 1, -1}, {0.5, 1, 1}), 1.0, 1e-12);
  EXPECT_NEAR(SegmentSegmentDistance({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}), 1.0, 1e-12);
}

}  // namespace
}  // namespace mrtmp::motion
