#include "mrtmp/common/joint_spline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mrtmp {

namespace {

// A polynomial in s in [0, 1], lowest power first.
using Poly = std::vector<double>;

double At(const Poly& c, double s) {
  double r = 0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) r = r * s + *it;
  return r;
}

Poly Derivative(const Poly& c) {
  Poly d;
  for (std::size_t k = 1; k < c.size(); ++k) d.push_back(static_cast<double>(k) * c[k]);
  return d;
}

// The quintic from a to b in s = (t - a.t) / h, the knots' velocities and accelerations
// scaled by h and h^2.
Poly Quintic(const SplineKnot& a, const SplineKnot& b) {
  const double h = b.t - a.t;
  const double dq = b.q - a.q;
  const double v0 = a.v * h, v1 = b.v * h, a0 = a.a * h * h, a1 = b.a * h * h;
  return {a.q,
          v0,
          a0 / 2,
          10 * dq - 6 * v0 - 4 * v1 - (3 * a0 - a1) / 2,
          -15 * dq + 8 * v0 + 7 * v1 + (3 * a0 - 2 * a1) / 2,
          6 * dq - 3 * v0 - 3 * v1 - (a0 - a1) / 2};
}

// The roots of c in (0, 1): the roots of its derivative split [0, 1] into pieces on which
// c is monotone, and each piece whose ends differ in sign holds one root, found by
// bisection. Coefficients below 1e-14 of the largest count as zero.
std::vector<double> Roots(Poly c) {
  double scale = 0;
  for (double x : c) scale = std::max(scale, std::abs(x));
  while (!c.empty() && std::abs(c.back()) <= 1e-14 * scale) c.pop_back();
  std::vector<double> roots;
  if (c.size() <= 1) return roots;
  if (c.size() == 2) {
    const double s = -c[0] / c[1];
    if (s > 0 && s < 1) roots.push_back(s);
    return roots;
  }
  std::vector<double> cuts = {0.0};
  for (double s : Roots(Derivative(c))) cuts.push_back(s);
  cuts.push_back(1.0);
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    double lo = cuts[i], hi = cuts[i + 1];
    double f_lo = At(c, lo);
    const double f_hi = At(c, hi);
    if (f_lo == 0) {
      if (lo > 0) roots.push_back(lo);
      continue;
    }
    if ((f_lo > 0) == (f_hi > 0) || f_hi == 0) continue;
    for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double f = At(c, mid);
      if ((f > 0) == (f_lo > 0)) {
        lo = mid;
        f_lo = f;
      } else {
        hi = mid;
      }
    }
    roots.push_back(0.5 * (lo + hi));
  }
  return roots;
}

}  // namespace

double EvaluateQuintic(const SplineKnot& a, const SplineKnot& b, double t, int derivative) {
  const double h = b.t - a.t;
  Poly c = Quintic(a, b);
  for (int d = 0; d < derivative; ++d) c = Derivative(c);
  return At(c, (t - a.t) / h) / std::pow(h, derivative);
}

std::pair<double, double> QuinticRange(const SplineKnot& a, const SplineKnot& b, int derivative) {
  const double h = b.t - a.t;
  Poly c = Quintic(a, b);
  for (int d = 0; d < derivative; ++d) c = Derivative(c);
  double lo = std::min(At(c, 0), At(c, 1)), hi = std::max(At(c, 0), At(c, 1));
  for (double s : Roots(Derivative(c))) {
    lo = std::min(lo, At(c, s));
    hi = std::max(hi, At(c, s));
  }
  const double scale = std::pow(h, derivative);
  return {lo / scale, hi / scale};
}

JointSpline::JointSpline(std::vector<SplineKnot> knots) : knots_(std::move(knots)) {
  if (knots_.empty()) throw std::invalid_argument("JointSpline: no knots");
  for (std::size_t k = 1; k < knots_.size(); ++k) {
    if (!(knots_[k].t > knots_[k - 1].t))
      throw std::invalid_argument("JointSpline: knot times must increase");
  }
}

double JointSpline::Evaluate(double t, int derivative) const {
  if (t <= knots_.front().t) return derivative == 0 ? knots_.front().q : 0.0;
  if (t >= knots_.back().t) return derivative == 0 ? knots_.back().q : 0.0;
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t,
                                   [](double x, const SplineKnot& k) { return x < k.t; });
  return EvaluateQuintic(*(it - 1), *it, t, derivative);
}

void FillAccelerations(std::vector<SplineKnot>& k) {
  // The cubic Hermite from a to b (dq = b.q - a.q, h = b.t - a.t) starts with acceleration
  // (6 dq - 2 h (2 a.v + b.v)) / h^2 and ends with (-6 dq + 2 h (a.v + 2 b.v)) / h^2.
  for (std::size_t i = 0; i < k.size(); ++i) {
    if (i == 0 || i + 1 == k.size()) {
      k[i].a = 0;
      continue;
    }
    const SplineKnot& p = k[i - 1];
    const SplineKnot& n = k[i + 1];
    const double h0 = k[i].t - p.t, h1 = n.t - k[i].t;
    const double end_of_left = (-6 * (k[i].q - p.q) + 2 * h0 * (p.v + 2 * k[i].v)) / (h0 * h0);
    const double start_of_right = (6 * (n.q - k[i].q) - 2 * h1 * (2 * k[i].v + n.v)) / (h1 * h1);
    k[i].a = 0.5 * (end_of_left + start_of_right);
  }
}

}  // namespace mrtmp
