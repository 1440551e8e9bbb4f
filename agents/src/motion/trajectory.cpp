#include "mrtmp/motion/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

Trajectory TimeParameterize(const std::vector<Eigen::VectorXd>& path, const Eigen::VectorXd& max_velocity,
                            const Eigen::VectorXd& max_acceleration, double dt) {
  Trajectory traj;
  if (path.empty()) return traj;
  traj.t.push_back(0);
  traj.q.push_back(path[0]);
  traj.qd.push_back(Eigen::VectorXd::Zero(path[0].size()));
  double t0 = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd delta = path[i + 1] - path[i];
    const Profile p = MakeProfile(delta, max_velocity, max_acceleration);
    if (p.T <= 0) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil(p.T / dt)));
    for (int k = 1; k <= steps; ++k) {
      const double t = p.T * k / steps;
      traj.t.push_back(t0 + t);
      traj.q.push_back(path[i] + p.s(t) * delta);
      traj.qd.push_back(p.sd(t) * delta);
    }
    t0 += p.T;
  }
  return traj;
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
                                     double max_deviation, double dt, double step) {
  Trajectory traj;
  if (path.empty()) return traj;
  const int n = static_cast<int>(path.front().size());
  const std::vector<Piece> pieces = BlendedPieces(path, max_deviation);
  traj.t.push_back(0);
  traj.q.push_back(path.front());
  traj.qd.push_back(Eigen::VectorXd::Zero(n));
  if (pieces.empty()) return traj;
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
  // Samples every dt (and the end).
  const double total = t.back();
  const int steps = std::max(1, static_cast<int>(std::ceil(total / dt)));
  std::size_t i = 0;
  for (int k = 1; k <= steps; ++k) {
    const double time = total * k / steps;
    while (i + 2 < grid.size() && t[i + 1] < time) ++i;
    const double ds = grid[i + 1].along - grid[i].along;
    const double a = ds > 0 ? (grid[i + 1].sd * grid[i + 1].sd - grid[i].sd * grid[i].sd) / (2 * ds) : 0;
    const double tau = time - t[i];
    double s = grid[i].along + grid[i].sd * tau + 0.5 * a * tau * tau;
    double sd = grid[i].sd + a * tau;
    s = std::clamp(s, grid[i].along, grid[i + 1].along);
    // The piece and the offset within it.
    const std::size_t piece = grid[i + 1].piece;
    const double offset = grid[i + 1].along - grid[i + 1].s;
    pieces[piece].At(std::clamp(s - offset, 0.0, pieces[piece].length), q, d1, d2);
    traj.t.push_back(time);
    traj.q.push_back(k == steps ? path.back() : q);
    traj.qd.push_back(k == steps ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd(d1 * std::max(0.0, sd)));
  }
  return traj;
}

}  // namespace mrtmp::motion
