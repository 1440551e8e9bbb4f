#include "mrtmp/motion/trajectory.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "mrtmp/common/joint_spline.h"

namespace mrtmp::motion {

namespace {

// The path parameter s in [0, 1] of a segment moves with speed <= V and acceleration <=
// A: the limits of the joint that binds most.
struct Profile {
  double V = 0, A = 0, T = 0, t_ramp = 0;
  double s(double t) const {
    if (t <= 0) return 0;
    if (t >= T) return 1;
    const double v_peak = A * t_ramp;
    if (t < t_ramp) return 0.5 * A * t * t;
    const double s_ramp = 0.5 * A * t_ramp * t_ramp;
    if (t < T - t_ramp) return s_ramp + v_peak * (t - t_ramp);
    const double r = T - t;
    return 1 - 0.5 * A * r * r;
  }
  double sd(double t) const {
    if (t <= 0 || t >= T) return 0;
    if (t < t_ramp) return A * t;
    if (t < T - t_ramp) return A * t_ramp;
    return A * (T - t);
  }
  double sdd(double t) const {
    if (t <= 0 || t >= T) return 0;
    if (t < t_ramp) return A;
    if (t < T - t_ramp) return 0;
    return -A;
  }
};

Profile MakeProfile(const Eigen::VectorXd& delta, const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax) {
  Profile p;
  p.V = std::numeric_limits<double>::infinity();
  p.A = std::numeric_limits<double>::infinity();
  for (int j = 0; j < delta.size(); ++j) {
    const double d = std::abs(delta[j]);
    if (d < 1e-12) continue;
    p.V = std::min(p.V, vmax[j] / d);
    p.A = std::min(p.A, amax[j] / d);
  }
  if (!std::isfinite(p.V)) return p;  // no motion
  if (p.V * p.V / p.A < 1) {
    p.t_ramp = p.V / p.A;            // trapezoid: accelerate, cruise at V, decelerate
    p.T = 1 / p.V + p.t_ramp;
  } else {
    p.t_ramp = std::sqrt(1 / p.A);   // triangle: never reaches V
    p.T = 2 * p.t_ramp;
  }
  return p;
}

}  // namespace

double SegmentDuration(const Eigen::VectorXd& delta, const Eigen::VectorXd& max_velocity,
                       const Eigen::VectorXd& max_acceleration) {
  return MakeProfile(delta, max_velocity, max_acceleration).T;
}

namespace {

// The timed motion before sampling: position, velocity and acceleration at any time in
// [0, duration], exact.
using Motion = std::function<void(double t, Eigen::VectorXd& q, Eigen::VectorXd& v, Eigen::VectorXd& a)>;

// The share of each joint's jerk limit the smoothing window aims at: the quintic through
// the window's samples may exceed the smoothed motion's jerk, and every segment is then
// checked against the full limit.
constexpr double kJerkShare = 0.5;

// Samples a motion every dt (at most). `kinks` (increasing) are the times where the
// motion's acceleration may jump; between them it is smooth. Without jerk limits: positions and velocities as
// they are and the cubic Hermite's accelerations (FillAccelerations), with a knot at rest
// at every one of `breaks` (times where the motion stops, 0 and `total` among them). With
// them: the motion
// averaged over a sliding window of T = max_j 2 amax_j / (kJerkShare jmax_j), which keeps
// every joint within its velocity and acceleration limits (an average of values within
// them) and bounds its jerk by 2 amax / T. The spline's segments that still exceed a limit
// by more than 1 % are halved, up to 4 times (finer knots would make the commands
// heavier than the motions need); whatever any limit is still exceeded by
// (the interpolation's own overshoot), the whole trajectory is slowed by.
Trajectory Sample(const Motion& motion, const std::vector<double>& kinks,
                  const std::vector<double>& breaks, const std::vector<Eigen::VectorXd>& path,
                  double dt, const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                  const Eigen::VectorXd& jmax) {
  const Eigen::VectorXd& q_start = path.front();
  const Eigen::VectorXd& q_end = path.back();
  const int n = static_cast<int>(q_start.size());
  // Every state of the motion lies within the path's per-joint range, and so does every
  // average of them: rounding must not push one past it (a joint resting at its limit).
  Eigen::VectorXd lo = q_start, hi = q_start;
  for (const auto& p : path) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double total = breaks.back();
  Trajectory traj;
  Eigen::VectorXd q(n), v(n), a(n);
  const auto at = [&](double t) {
    if (t <= 0 || t >= total) {
      q = t <= 0 ? q_start : q_end;
      v.setZero();
      a.setZero();
      return;
    }
    motion(t, q, v, a);
  };
  if (total <= 0) {
    traj.t = {0.0};
    traj.q = {q_start};
    traj.qd = traj.qdd = {Eigen::VectorXd::Zero(n)};
    return traj;
  }
  if (jmax.size() == 0) {
    // Each piece between breaks on its own, at rest at both its ends: knots on one straight
    // segment keep the spline on it.
    traj.t = {0.0};
    traj.q = {q_start};
    traj.qd = traj.qdd = {Eigen::VectorXd::Zero(n)};
    for (std::size_t b = 0; b + 1 < breaks.size(); ++b) {
      const double t0 = breaks[b], len = breaks[b + 1] - t0;
      const std::size_t first = traj.t.size() - 1;
      const int steps = std::max(1, static_cast<int>(std::ceil(len / dt)));
      for (int k = 1; k <= steps; ++k) {
        const double t = t0 + len * k / steps;
        at(t);
        traj.t.push_back(t);
        traj.q.push_back(t >= total ? q_end : q);
        traj.qd.push_back(v);
        traj.qdd.push_back(Eigen::VectorXd::Zero(n));
      }
      for (int j = 0; j < n; ++j) {
        std::vector<SplineKnot> k;
        for (std::size_t i = first; i < traj.t.size(); ++i)
          k.push_back({traj.t[i], traj.q[i][j], traj.qd[i][j], 0.0});
        FillAccelerations(k);
        for (std::size_t i = 0; i < k.size(); ++i) traj.qdd[first + i][j] = k[i].a;
      }
    }
    return traj;
  }
  double window = 0;
  for (int j = 0; j < n; ++j) window = std::max(window, 2 * amax[j] / (kJerkShare * jmax[j]));
  // The averaged motion at time t: q the mean of q over [t - window, t], v and a the
  // differences of q and v across the window. The mean is a composite rule exact for
  // cubics, on pieces split at the kinks: the spline's knots must agree to rounding, for
  // a position error e shows as a jerk of 60 e / h^3 on a segment of h.
  constexpr int kParts = 4;  // per stretch between kinks
  std::vector<double> points;
  const auto averaged = [&](double t, Eigen::VectorXd& qf, Eigen::VectorXd& vf, Eigen::VectorXd& af) {
    points.assign(1, t - window);
    auto it = std::upper_bound(kinks.begin(), kinks.end(), t - window);
    for (; it != kinks.end() && *it < t; ++it) points.push_back(*it);
    points.push_back(t);
    qf.setZero(n);
    Eigen::VectorXd q0(n), v0(n);
    at(t - window);
    vf = -q;
    af = -v;
    for (std::size_t p = 0; p + 1 < points.size(); ++p) {
      const double h = (points[p + 1] - points[p]) / kParts;
      for (int i = 1; i <= kParts; ++i) {
        q0 = q;
        v0 = v;
        at(i == kParts ? points[p + 1] : points[p] + i * h);
        qf += 0.5 * h * (q0 + q) + h * h / 12 * (v0 - v);
      }
    }
    vf = (vf + q) / window;
    af = (af + v) / window;
    qf = (qf / window).cwiseMax(lo).cwiseMin(hi);
  };
  const double end = total + window;
  const int steps = std::max(1, static_cast<int>(std::ceil(end / dt)));
  // Split every segment that exceeds a limit (the spline's exact ranges), depth first.
  Eigen::VectorXd qf(n), vf(n), af(n);
  const auto push = [&](double t) {
    averaged(t, qf, vf, af);
    traj.t.push_back(t);
    traj.q.push_back(qf);
    traj.qd.push_back(vf);
    traj.qdd.push_back(af);
  };
  // The most a segment's spline asks of any joint, as the time scale that would bring it
  // within every limit: velocity scales as 1/k, acceleration 1/k^2, jerk 1/k^3.
  const auto load = [&](std::size_t i) {
    double k = 1;
    for (int j = 0; j < n; ++j) {
      const SplineKnot k0{traj.t[i], traj.q[i][j], traj.qd[i][j], traj.qdd[i][j]};
      const SplineKnot k1{traj.t[i + 1], traj.q[i + 1][j], traj.qd[i + 1][j], traj.qdd[i + 1][j]};
      if (k0.q == k1.q && k0.v == 0 && k1.v == 0 && k0.a == 0 && k1.a == 0) continue;  // at rest
      for (int d = 1; d <= 3; ++d) {
        const double limit = d == 1 ? vmax[j] : d == 2 ? amax[j] : jmax[j];
        const auto [lo, hi] = QuinticRange(k0, k1, d);
        k = std::max(k, std::pow(std::max(-lo, hi) / limit, 1.0 / d));
      }
    }
    return k;
  };
  // What the accepted segments still ask (the interpolation's own overshoot, about 1 %
  // at most where the splitting did not run out): the whole trajectory is slowed by it.
  double slow = 1;
  std::function<void(double, double, int)> segment = [&](double t0, double t1, int depth) {
    push(t1);
    const double asked = load(traj.t.size() - 2);
    if (depth >= 4 || asked <= 1 + 1e-2) {
      slow = std::max(slow, asked);
      return;
    }
    traj.t.pop_back();
    traj.q.pop_back();
    traj.qd.pop_back();
    traj.qdd.pop_back();
    const double mid = 0.5 * (t0 + t1);
    segment(t0, mid, depth + 1);
    segment(mid, t1, depth + 1);
  };
  push(0.0);
  for (int k = 1; k <= steps; ++k) segment(end * (k - 1) / steps, end * k / steps, 0);
  // The end exactly (the window's mean of a resting q_end, without its rounding), and the
  // last segment judged again with it.
  traj.q.back() = q_end;
  slow = std::max(slow, load(traj.t.size() - 2));
  if (slow > 1) {
    slow *= 1 + 1e-9;
    for (std::size_t i = 0; i < traj.t.size(); ++i) {
      traj.t[i] *= slow;
      traj.qd[i] /= slow;
      traj.qdd[i] /= slow * slow;
    }
  }
  return traj;
}

}  // namespace

Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double dt,
                            const Eigen::VectorXd& max_jerk) {
  if (path.empty()) return {};
  struct Segment {
    double t0;
    Profile p;
    std::size_t from;
  };
  std::vector<Segment> segments;
  double total = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Profile p = MakeProfile(path[i + 1] - path[i], max_velocity, max_acceleration);
    if (p.T <= 0) continue;
    segments.push_back({total, p, i});
    total += p.T;
  }
  std::vector<double> breaks = {0.0}, kinks = {0.0};
  for (const Segment& seg : segments) {
    breaks.push_back(seg.t0 + seg.p.T);
    for (double k : {seg.p.t_ramp, seg.p.T - seg.p.t_ramp, seg.p.T}) kinks.push_back(seg.t0 + k);
  }
  std::sort(kinks.begin(), kinks.end());
  const Motion motion = [&](double t, Eigen::VectorXd& q, Eigen::VectorXd& v, Eigen::VectorXd& a) {
    const auto it = std::upper_bound(segments.begin(), segments.end(), t,
                                     [](double x, const Segment& s) { return x < s.t0; });
    const Segment& s = *(it - 1);
    const Eigen::VectorXd delta = path[s.from + 1] - path[s.from];
    const double tau = t - s.t0;
    q = path[s.from] + s.p.s(tau) * delta;
    v = s.p.sd(tau) * delta;
    a = s.p.sdd(tau) * delta;
  };
  if (max_jerk.size() > 0) breaks = {0.0, total};
  return Sample(motion, kinks, breaks, path, dt, max_velocity, max_acceleration, max_jerk);
}

namespace {

// A piece of a blended path: a straight line, or a circular arc q(t) = c + r (x cos t +
// y sin t) for t in [0, angle], parameterised by arc length.
struct Piece {
  bool arc = false;
  bool stop_at_end = false;  // the path turns back where this piece ends
  Eigen::VectorXd a, u;     // line: start, unit direction
  Eigen::VectorXd c, x, y;  // arc: centre, unit axes
  double r = 0, length = 0;
  void At(double s, Eigen::VectorXd& q, Eigen::VectorXd& d1, Eigen::VectorXd& d2) const {
    if (!arc) {
      q = a + s * u;
      d1 = u;
      d2 = Eigen::VectorXd::Zero(u.size());
      return;
    }
    const double t = s / r;
    q = c + r * (x * std::cos(t) + y * std::sin(t));
    d1 = -x * std::sin(t) + y * std::cos(t);
    d2 = -(x * std::cos(t) + y * std::sin(t)) / r;
  }
};

std::vector<Piece> BlendedPieces(const std::vector<Eigen::VectorXd>& in, double deviation) {
  std::vector<Eigen::VectorXd> p;
  for (const auto& q : in) {
    if (p.empty() || (q - p.back()).norm() > 1e-9) p.push_back(q);
  }
  std::vector<Piece> out;
  if (p.size() < 2) return out;
  // Where each segment starts and ends once its corners are rounded.
  std::vector<Eigen::VectorXd> from(p.begin(), p.end() - 1), to(p.begin() + 1, p.end());
  std::vector<Piece> arcs(p.size());
  std::vector<bool> has_arc(p.size(), false), turns_back(p.size(), false);
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const Eigen::VectorXd in_d = p[i] - p[i - 1], out_d = p[i + 1] - p[i];
    const double l_in = in_d.norm(), l_out = out_d.norm();
    const Eigen::VectorXd u_in = in_d / l_in, u_out = out_d / l_out;
    const double cosine = std::clamp(u_in.dot(u_out), -1.0, 1.0);
    const double angle = std::acos(cosine);  // how far the direction turns
    if (angle > M_PI - 1e-6) turns_back[i] = true;         // straight back: stop there
    if (angle < 1e-6 || angle > M_PI - 1e-6) continue;  // straight on, or straight back
    const double half = angle / 2;
    // The largest radius whose arc stays within `deviation` of the corner and uses at
    // most half of either segment.
    double r = deviation * std::cos(half) / (1 - std::cos(half));
    r = std::min(r, 0.5 * std::min(l_in, l_out) / std::tan(half));
    const double l = r * std::tan(half);
    Piece a;
    a.arc = true;
    a.r = r;
    a.length = r * angle;
    const Eigen::VectorXd start = p[i] - l * u_in;
    const Eigen::VectorXd bisector = (u_out - u_in).normalized();
    a.c = p[i] + bisector * (r / std::cos(half));
    a.x = (start - a.c) / r;
    a.y = u_in;
    arcs[i] = a;
    has_arc[i] = true;
    to[i - 1] = start;
    from[i] = p[i] + l * u_out;
  }
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    Piece line;
    line.a = from[k];
    const Eigen::VectorXd d = to[k] - from[k];
    line.length = d.norm();
    line.u = line.length > 1e-12 ? Eigen::VectorXd(d / line.length) : Eigen::VectorXd(p[k + 1] - p[k]).normalized();
    line.stop_at_end = turns_back[k + 1];
    if (line.length > 1e-12) out.push_back(line);
    else if (line.stop_at_end && !out.empty()) out.back().stop_at_end = true;
    if (has_arc[k + 1]) out.push_back(arcs[k + 1]);
  }
  return out;
}

// The s-acceleration range at speed sd where the path's tangent is d1 and its curvature
// vector d2: every joint's a = d1 sdd + d2 sd^2 within its limit. Empty when lo > hi.
void AccelerationRange(const Eigen::VectorXd& d1, const Eigen::VectorXd& d2, double sd,
                       const Eigen::VectorXd& amax, double& lo, double& hi) {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  for (int j = 0; j < d1.size(); ++j) {
    const double centripetal = d2[j] * sd * sd;
    if (std::abs(d1[j]) < 1e-12) {
      if (std::abs(centripetal) > amax[j]) {
        lo = 1;
        hi = -1;
        return;
      }
      continue;
    }
    double a = (-amax[j] - centripetal) / d1[j], b = (amax[j] - centripetal) / d1[j];
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
}

}  // namespace

Trajectory TimeParameterizeAlongPath(const std::vector<Eigen::VectorXd>& path,
                                     const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                                     double max_deviation, double dt, double step,
                                     const Eigen::VectorXd& max_jerk) {
  if (path.empty()) return {};
  const int n = static_cast<int>(path.front().size());
  const std::vector<Piece> pieces = BlendedPieces(path, max_deviation);
  if (pieces.empty()) return Sample({}, {}, {0.0}, path, dt, vmax, amax, max_jerk);
  // The grid: each piece in cells of at most `step`.
  struct Node {
    std::size_t piece;
    double s;       // along the piece
    double along;   // along the whole path
    double limit;       // the speed no constraint allows more than (the maximum velocity curve)
    double sd = 0;      // the speed chosen
    bool stop = false;  // the path turns straight back here
  };
  std::vector<Node> grid;
  double along = 0;
  Eigen::VectorXd q(n), d1(n), d2(n);
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const int cells = std::max(1, static_cast<int>(std::ceil(pieces[k].length / step)));
    for (int c = (k == 0 ? 0 : 1); c <= cells; ++c) {
      const double s = pieces[k].length * c / cells;
      grid.push_back({k, s, along + s, 0, 0, c == cells && pieces[k].stop_at_end});
    }
    along += pieces[k].length;
  }
  for (Node& g : grid) {
    pieces[g.piece].At(g.s, q, d1, d2);
    double v = std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (std::abs(d1[j]) > 1e-12) v = std::min(v, vmax[j] / std::abs(d1[j]));
      if (std::abs(d2[j]) > 1e-12) v = std::min(v, std::sqrt(amax[j] / std::abs(d2[j])));
    }
    // The largest speed at which some acceleration along the path is still allowed.
    double lo, hi, fast = v, slow = 0;
    AccelerationRange(d1, d2, fast, amax, lo, hi);
    if (lo > hi) {
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (fast + slow);
        AccelerationRange(d1, d2, mid, amax, lo, hi);
        (lo <= hi ? slow : fast) = mid;
      }
      v = slow;
    }
    g.limit = g.stop ? 0.0 : v;
  }
  // Forward: as fast as the acceleration allows; backward: so that it can still stop. A
  // cell's acceleration is bounded where the cell lies (its middle, on the piece of its
  // far end), not at a node shared with the piece before.
  const auto cell = [&](std::size_t i) {
    const double ds = grid[i + 1].along - grid[i].along;
    pieces[grid[i + 1].piece].At(std::max(0.0, grid[i + 1].s - ds / 2), q, d1, d2);
  };
  grid.front().sd = 0;
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    cell(i);
    double lo, hi;
    AccelerationRange(d1, d2, grid[i].sd, amax, lo, hi);
    const double ds = grid[i + 1].along - grid[i].along;
    const double next = grid[i].sd * grid[i].sd + 2 * std::max(0.0, hi) * ds;
    grid[i + 1].sd = std::min(grid[i + 1].limit, std::sqrt(std::max(0.0, next)));
  }
  grid.back().sd = 0;
  for (std::size_t i = grid.size() - 1; i > 0; --i) {
    cell(i - 1);
    double lo, hi;
    AccelerationRange(d1, d2, grid[i].sd, amax, lo, hi);
    const double ds = grid[i].along - grid[i - 1].along;
    const double prev = grid[i].sd * grid[i].sd + 2 * std::max(0.0, -lo) * ds;
    grid[i - 1].sd = std::min(grid[i - 1].sd, std::sqrt(std::max(0.0, prev)));
  }
  // Time at each node: constant acceleration along s within each cell.
  std::vector<double> t(grid.size(), 0.0);
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    const double ds = grid[i + 1].along - grid[i].along;
    const double v = grid[i].sd + grid[i + 1].sd;
    t[i + 1] = t[i] + (v > 1e-12 ? 2 * ds / v : 0.0);
  }
  const Motion motion = [&](double time, Eigen::VectorXd& qt, Eigen::VectorXd& vt, Eigen::VectorXd& at) {
    const std::size_t i = std::min<std::size_t>(
        grid.size() - 2, std::max<std::ptrdiff_t>(0, std::upper_bound(t.begin(), t.end(), time) - t.begin() - 1));
    const double ds = grid[i + 1].along - grid[i].along;
    const double acc = ds > 0 ? (grid[i + 1].sd * grid[i + 1].sd - grid[i].sd * grid[i].sd) / (2 * ds) : 0;
    const double tau = time - t[i];
    const double s = std::clamp(grid[i].along + grid[i].sd * tau + 0.5 * acc * tau * tau, grid[i].along,
                                grid[i + 1].along);
    const double sd = std::max(0.0, grid[i].sd + acc * tau);
    // The piece and the offset within it.
    const std::size_t piece = grid[i + 1].piece;
    const double offset = grid[i + 1].along - grid[i + 1].s;
    Eigen::VectorXd e1(n), e2(n);
    pieces[piece].At(std::clamp(s - offset, 0.0, pieces[piece].length), qt, e1, e2);
    vt = e1 * sd;
    at = e1 * acc + e2 * sd * sd;
  };
  return Sample(motion, t, {0.0, t.back()}, path, dt, vmax, amax, max_jerk);
}

}  // namespace mrtmp::motion
