#include "mrtmp/common/geometry.h"

#include <cmath>

#include <gtest/gtest.h>

namespace mrtmp {
namespace {

TEST(GeometryTest, RollPitchYawRoundTrips) {
  for (double r : {-1.0, 0.0, 0.4}) {
    for (double p : {-1.2, 0.0, 0.7}) {
      for (double y : {-3.0, 0.0, 2.5}) {
        const Pose X = MakePose({1, 2, 3}, r, p, y);
        const Eigen::Vector3d rpy = RollPitchYaw(X.rotation());
        EXPECT_TRUE(MakePose({1, 2, 3}, rpy(0), rpy(1), rpy(2)).isApprox(X, 1e-12));
      }
    }
  }
}

TEST(GeometryTest, YawAndTilt) {
  EXPECT_NEAR(Yaw(MakePose({0, 0, 0}, 0, 0, 0.3)), 0.3, 1e-12);
  EXPECT_NEAR(TiltOf(MakePose({0, 0, 0}, 0, 0, 1.0).rotation()), 0.0, 1e-12);
  EXPECT_NEAR(TiltOf(MakePose({0, 0, 0}, M_PI / 2, 0, 0).rotation()), M_PI / 2, 1e-12);
}

TEST(GeometryTest, ConvexHullDropsInteriorPoints) {
  const Polygon2 hull = ConvexHull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}});
  EXPECT_EQ(hull.size(), 4u);
  EXPECT_NEAR(PolygonArea(hull), 1.0, 1e-12);
  EXPECT_TRUE(PointInConvexPolygon(hull, {0.2, 0.9}));
  EXPECT_FALSE(PointInConvexPolygon(hull, {1.2, 0.5}));
}

TEST(GeometryTest, PolygonOverlapUsesTolerance) {
  const Polygon2 a = RectangleFootprint(MakePose({0, 0, 0}, 0, 0, 0), 0.5, 0.5);
  const Polygon2 touching = RectangleFootprint(MakePose({1.0, 0, 0}, 0, 0, 0), 0.5, 0.5);
  const Polygon2 deep = RectangleFootprint(MakePose({0.9, 0, 0}, 0, 0, 0), 0.5, 0.5);
  const Polygon2 rotated = RectangleFootprint(MakePose({1.15, 1.15, 0}, 0, 0, M_PI / 4), 0.5, 0.5);
  EXPECT_FALSE(ConvexPolygonsOverlap(a, touching, 1e-3));
  EXPECT_TRUE(ConvexPolygonsOverlap(a, deep, 1e-3));
  EXPECT_FALSE(ConvexPolygonsOverlap(a, deep, 0.2));
  // Corner-to-corner: axis-aligned boxes would overlap, the rotated square does not.
  EXPECT_FALSE(ConvexPolygonsOverlap(a, rotated));
}

TEST(GeometryTest, CircleFootprintContainsCircle) {
  const Polygon2 c = CircleFootprint({0, 0}, 1.0, 8);
  for (int i = 0; i < 100; ++i) {
    const double t = 2 * M_PI * i / 100;
    EXPECT_TRUE(PointInConvexPolygon(c, {0.999 * std::cos(t), 0.999 * std::sin(t)}));
  }
  EXPECT_GT(PolygonArea(c), M_PI);
}

}  // namespace
}  // namespace mrtmp
