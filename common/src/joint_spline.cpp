#include "mrtmp/common/joint_spline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace mrtmp {

namespace {

// A polynomial in s in [0, 1] of degree at most 5, lowest power first (no heap: the
// world and the agents evaluate ranges for every segment of every command).
struct Poly {
  std::array<double, 6> c{};
  int n = 0;  // coefficients in use
};

double At(const Poly& p, double s) {
  double r = 0;
  for (int k = p.n - 1; k >= 0; --k) r = r * s + p.c[k];
  return r;
}

Poly Derivative(const Poly& p) {
  Poly d;
  for (int k = 1; k < p.n; ++k) d.c[d.n++] = static_cast<double>(k) * p.c[k];
  return d;
}

// The quintic from a to b in s = (t - a.t) / h, the knots' velocities and accelerations
// scaled by h and h^2.
Poly Quintic(const SplineKnot& a, const SplineKnot& b) {
  const double h = b.t - a.t;
  const double dq = b.q - a.q;
  const double v0 = a.v * h, v1 = b.v * h, a0 = a.a * h * h, a1 = b.a * h * h;
  Poly p;
  p.c = {a.q,
         v0,
         a0 / 2,
         10 * dq - 6 * v0 - 4 * v1 - (3 * a0 - a1) / 2,
         -15 * dq + 8 * v0 + 7 * v1 + (3 * a0 - 2 * a1) / 2,
         6 * dq - 3 * v0 - 3 * v1 - (a0 - a1) / 2};
  p.n = 6;
  return p;
}

// Up to 5 roots in (0, 1).
struct RootList {
  std::array<double, 5> s{};
  int n = 0;
};

// The roots of p in (0, 1): the roots of its derivative split [0, 1] into pieces on which
// p is monotone, and each piece whose ends differ in sign holds one root, found by
// bisection. Coefficients below 1e-14 of the largest count as zero.
RootList Roots(Poly p) {
  double scale = 0;
  for (int k = 0; k < p.n; ++k) scale = std::max(scale, std::abs(p.c[k]));
  while (p.n > 0 && std::abs(p.c[p.n - 1]) <= 1e-14 * scale) --p.n;
  RootList roots;
  if (p.n <= 1) return roots;
  if (p.n == 2) {
    const double s = -p.c[0] / p.c[1];
    if (s > 0 && s < 1) roots.s[roots.n++] = s;
    return roots;
  }
  if (p.n == 3) {  // closed form, cancellation-free
    const double a = p.c[2], b = p.c[1], c = p.c[0];
    const double d = b * b - 4 * a * c;
    if (d < 0) return roots;
    const double q = -0.5 * (b + std::copysign(std::sqrt(d), b));
    for (double s : {q / a, q != 0 ? c / q : -1.0}) {
      if (s > 0 && s < 1) roots.s[roots.n++] = s;
    }
    if (roots.n == 2 && roots.s[0] > roots.s[1]) std::swap(roots.s[0], roots.s[1]);
    return roots;
  }
  std::array<double, 7> cuts{};
  int n_cuts = 0;
  cuts[n_cuts++] = 0.0;
  const RootList inner = Roots(Derivative(p));
  for (int k = 0; k < inner.n; ++k) cuts[n_cuts++] = inner.s[k];
  cuts[n_cuts++] = 1.0;
  for (int i = 0; i + 1 < n_cuts; ++i) {
    double lo = cuts[i], hi = cuts[i + 1];
    double f_lo = At(p, lo);
    const double f_hi = At(p, hi);
    if (f_lo == 0) {
      if (lo > 0) roots.s[roots.n++] = lo;
      continue;
    }
    if ((f_lo > 0) == (f_hi > 0) || f_hi == 0) continue;
    for (int it = 0; it < 50 && hi - lo > 1e-14; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double f = At(p, mid);
      if ((f > 0) == (f_lo > 0)) {
        lo = mid;
        f_lo = f;
      } else {
        hi = mid;
      }
    }
    roots.s[roots.n++] = 0.5 * (lo + hi);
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
  const RootList extremes = Roots(Derivative(c));
  for (int k = 0; k < extremes.n; ++k) {
    lo = std::min(lo, At(c, extremes.s[k]));
    hi = std::max(hi, At(c, extremes.s[k]));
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
