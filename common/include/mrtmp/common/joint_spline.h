#pragma once

/// @file
/// The one interpolation of a timed joint trajectory, shared by the agents (which time and
/// re-check a motion) and the world (which executes and validates it): between two knots
/// (time, position, velocity, acceleration) a joint follows the quintic Hermite polynomial
/// that matches all three at both ends. The trajectory is C2, its jerk is a quadratic of
/// time on each segment, and every derivative's extremes on a segment are found exactly.

#include <utility>
#include <vector>

namespace mrtmp {

struct SplineKnot {
  double t = 0;  ///< s
  double q = 0;  ///< rad (m for a prismatic joint)
  double v = 0;  ///< velocity
  double a = 0;  ///< acceleration
};

/// Position (derivative 0), velocity (1), acceleration (2) or jerk (3) at time t of the
/// quintic from `a` to `b` (a.t < b.t; t in [a.t, b.t]).
double EvaluateQuintic(const SplineKnot& a, const SplineKnot& b, double t, int derivative);

/// The least and the greatest value of a derivative (0 to 3) over the segment from `a` to
/// `b`, exact to rounding: the ends and every root of the next derivative are evaluated.
std::pair<double, double> QuinticRange(const SplineKnot& a, const SplineKnot& b, int derivative);

/// One joint through its knots; before the first knot and after the last the joint rests
/// (at the first and the last position). Immutable once built: safe to read from many
/// threads.
class JointSpline {
 public:
  JointSpline() = default;
  /// Throws std::invalid_argument unless `knots` is non-empty with strictly increasing times.
  explicit JointSpline(std::vector<SplineKnot> knots);

  double Evaluate(double t, int derivative) const;
  const std::vector<SplineKnot>& knots() const { return knots_; }

 private:
  std::vector<SplineKnot> knots_;
};

/// Accelerations for knots that carry positions and velocities only: at each inner knot
/// the mean of the accelerations the cubic Hermite segments on either side end with, zero
/// at both ends (where a trajectory rests).
void FillAccelerations(std::vector<SplineKnot>& knots);

}  // namespace mrtmp
