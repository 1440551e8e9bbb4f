#include "mrtmp/common/joint_spline.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace mrtmp {
namespace {

TEST(JointSplineTest, MatchesItsKnotsToTheSecondDerivative) {
  const SplineKnot a{0.3, 0.5, -1.0, 4.0}, b{0.35, 0.45, 2.0, -3.0};
  EXPECT_NEAR(EvaluateQuintic(a, b, a.t, 0), a.q, 1e-12);
  EXPECT_NEAR(EvaluateQuintic(a, b, b.t, 0), b.q, 1e-12);
  EXPECT_NEAR(EvaluateQuintic(a, b, a.t, 1), a.v, 1e-9);
  EXPECT_NEAR(EvaluateQuintic(a, b, b.t, 1), b.v, 1e-9);
  EXPECT_NEAR(EvaluateQuintic(a, b, a.t, 2), a.a, 1e-6);
  EXPECT_NEAR(EvaluateQuintic(a, b, b.t, 2), b.a, 1e-6);
}

TEST(JointSplineTest, EachDerivativeIsTheSlopeOfTheOneBefore) {
  const SplineKnot a{0.0, 0.1, 0.7, -2.0}, b{0.02, 0.12, 0.9, 5.0};
  const double e = 1e-7;
  for (double t : {0.003, 0.01, 0.017}) {
    for (int d = 0; d < 3; ++d) {
      const double slope = (EvaluateQuintic(a, b, t + e, d) - EvaluateQuintic(a, b, t - e, d)) / (2 * e);
      EXPECT_NEAR(slope, EvaluateQuintic(a, b, t, d + 1), 1e-4 * (1 + std::abs(slope))) << d;
    }
  }
}

// The exact range against a dense sampling, on random segments: never narrower, and no
// wider than the sampling's own error.
TEST(JointSplineTest, TheRangeOfEveryDerivativeIsExact) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 300; ++trial) {
    const double h = 0.001 + 0.02 * (u(rng) + 1);
    const SplineKnot a{0, u(rng), 3 * u(rng), 50 * u(rng)};
    const SplineKnot b{h, u(rng), 3 * u(rng), 50 * u(rng)};
    for (int d = 0; d <= 3; ++d) {
      const auto [lo, hi] = QuinticRange(a, b, d);
      double s_lo = 1e300, s_hi = -1e300;
      for (int k = 0; k <= 4000; ++k) {
        const double x = EvaluateQuintic(a, b, h * k / 4000, d);
        s_lo = std::min(s_lo, x);
        s_hi = std::max(s_hi, x);
      }
      const double tol = 1e-9 * (1 + std::abs(s_hi) + std::abs(s_lo));
      EXPECT_LE(lo, s_lo + tol) << trial << " " << d;
      EXPECT_GE(hi, s_hi - tol) << trial << " " << d;
      const double slack = 1e-5 * (s_hi - s_lo) + tol;
      EXPECT_GE(lo, s_lo - slack) << trial << " " << d;
      EXPECT_LE(hi, s_hi + slack) << trial << " " << d;
    }
  }
}

TEST(JointSplineTest, RestsBeforeTheFirstKnotAndAfterTheLast) {
  const JointSpline s({{1.0, 0.2, 0, 0}, {2.0, 0.8, 0, 0}});
  EXPECT_EQ(s.Evaluate(0.5, 0), 0.2);
  EXPECT_EQ(s.Evaluate(2.5, 0), 0.8);
  EXPECT_EQ(s.Evaluate(2.5, 1), 0.0);
  EXPECT_NEAR(s.Evaluate(1.5, 0), 0.5, 1e-12);  // symmetric: half way at half time
  EXPECT_THROW(JointSpline({{1.0, 0, 0, 0}, {1.0, 1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(JointSpline(std::vector<SplineKnot>{}), std::invalid_argument);
}

// Knots without accelerations get the cubic's: a cubic through them is reproduced.
TEST(JointSplineTest, FilledAccelerationsReproduceACubic) {
  const auto f = [](double t, int d) {
    return d == 0 ? 0.3 + t - 2 * t * t + t * t * t : d == 1 ? 1 - 4 * t + 3 * t * t : -4 + 6 * t;
  };
  std::vector<SplineKnot> k;
  for (double t : {0.0, 0.1, 0.25, 0.4}) k.push_back({t, f(t, 0), f(t, 1), 0});
  FillAccelerations(k);
  EXPECT_EQ(k.front().a, 0.0);
  EXPECT_EQ(k.back().a, 0.0);
  for (std::size_t i = 1; i + 1 < k.size(); ++i) EXPECT_NEAR(k[i].a, f(k[i].t, 2), 1e-9);
  const JointSpline s(k);
  EXPECT_NEAR(s.Evaluate(0.175, 0), f(0.175, 0), 1e-12);
}

}  // namespace
}  // namespace mrtmp
