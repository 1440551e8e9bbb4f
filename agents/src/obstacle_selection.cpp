#include "mrtmp/agents/obstacle_selection.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/ik.h"

namespace mrtmp::agents {

namespace {

constexpr double kMaxWedge = 2 * M_PI / 3;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double PointSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

double SegmentSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                      const Eigen::Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return 0;
  return std::min(
      {PointSegment(a, c, d), PointSegment(b, c, d), PointSegment(c, a, b), PointSegment(d, a, b)});
}

bool InTriangle(const Eigen::Vector2d& p, const std::array<Eigen::Vector2d, 3>& t) {
  const double a = Cross(t[1] - t[0], p - t[0]), b = Cross(t[2] - t[1], p - t[1]),
               c = Cross(t[0] - t[2], p - t[2]);
  const bool has_neg = a < 0 || b < 0 || c<0, has_pos = a> 0 || b > 0 || c > 0;
  return !(has_neg && has_pos) && std::abs(Cross(t[1] - t[0], t[2] - t[0])) > 1e-12;
}

// Distance between a convex polygon and a (possibly degenerate) triangle.
double Distance(const Polygon2& poly, const std::array<Eigen::Vector2d, 3>& tri) {
  for (const auto& p : poly) {
    if (InTriangle(p, tri)) return 0;
  }
  for (const auto& p : tri) {
    if (poly.size() >= 3 && PointInConvexPolygon(poly, p)) return 0;
  }
  double d = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    for (int k = 0; k < 3; ++k) d = std::min(d, SegmentSegment(a, b, tri[k], tri[(k + 1) % 3]));
  }
  return d;
}

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double angle) {
  return {std::cos(angle) * v.x() - std::sin(angle) * v.y(),
          std::sin(angle) * v.x() + std::cos(angle) * v.y()};
}

// The part of a convex polygon where side(p) >= 0 (Sutherland-Hodgman, one edge).
template <class Side>
Polygon2 ClipHalfPlane(const Polygon2& poly, const Side& side) {
  Polygon2 out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    const double sa = side(a), sb = side(b);
    if (sa >= 0) out.push_back(a);
    if ((sa >= 0) != (sb >= 0)) out.push_back(a + (b - a) * (sa / (sa - sb)));
  }
  return out;
}

}  // namespace

std::vector<std::string> ObjectsInInflatedTriangle(const Scene& scene,
                                                   const std::array<Eigen::Vector2d, 3>& tri,
                                                   double inflation, const std::string& except) {
  std::vector<std::string> out;
  for (const auto& o : scene.objects) {
    if (o.id == except) continue;
    if (Distance(Footprint(o.shape, o.X_WO), tri) <= inflation) out.push_back(o.id);
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct ObstacleSelector::Impl {
  std::shared_ptr<const RobotModel> model;
  SceneRobot robot;
  ObstacleSelectionOptions options;
  std::unique_ptr<motion::IkSolver> ik;
  std::unique_ptr<motion::FclChecker> checker;  // the robot, the table and the fixtures only
};

ObstacleSelector::ObstacleSelector(std::shared_ptr<const RobotModel> model, const SceneRobot& robot,
                                   const Scene& scene, ObstacleSelectionOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.model = model;
  m.robot = robot;
  if (options.tool_link.empty()) options.tool_link = model->description().Config().tool_frame;
  options.grasp.max_opening =
      std::min(options.grasp.max_opening, model->description().Config().open_width);
  m.options = options;
  m.ik = std::make_unique<motion::IkSolver>(model, options.tool_link);
  std::set<std::string> objects;
  for (const auto& o : scene.objects) objects.insert(o.id);
  std::vector<motion::Obstacle> statics;
  for (auto& o : motion::SceneObstacles(scene)) {
    if (!objects.count(o.id)) statics.push_back(std::move(o));
  }
  m.checker = std::make_unique<motion::FclChecker>(model, robot.X_WB, std::move(statics));
  radius_ = options.end_effector_radius;
  if (radius_ < 0) {
    // The hand (the robot YAML's) and everything below it, fingers open, about the tool
    // frame.
    Eigen::VectorXd q = model->upper();
    for (int j = 0; j < q.size(); ++j) q[j] = std::isfinite(q[j]) ? q[j] : 0.0;
    std::vector<Pose> X_BL;
    model->ForwardKinematics(q, X_BL);
    const int tool = model->LinkIndex(options.tool_link);
    int hand = model->LinkIndex(model->description().Config().hand_link);
    if (hand < 0) hand = tool;
    const Eigen::Vector3d p_tool = X_BL[tool].translation();
    radius_ = 0;
    for (std::size_t l = 0; l < model->links().size(); ++l) {
      const auto chain = model->Chain(static_cast<int>(l));
      if (std::find(chain.begin(), chain.end(), hand) == chain.end()) continue;
      for (const auto& g : model->links()[l].collisions) {
        radius_ = std::max(radius_,
                           ((X_BL[l] * g.X_LG).translation() - p_tool).norm() + BoundingRadius(g));
      }
    }
  }
}

ObstacleSelector::~ObstacleSelector() = default;

Selection ObstacleSelector::Select(const Scene& scene, const std::string& target) const {
  const Impl& m = *impl_;
  Selection s;
  s.target = target;
  s.inflation = radius_;
  s.triangle = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const SceneObject* t = scene.FindObject(target);
  if (!t) {
    s.reason = "no object '" + target + "' in the scene";
    return s;
  }
  const Eigen::Vector2d c = t->X_WO.translation().head<2>();
  s.triangle = {c, c, c};
  // A robot works at its own table: other cells are out of its reach by construction,
  // and saying so costs no inverse kinematics.
  if (scene.tables.size() > 1) {
    const Table* on = scene.TableUnder(c);
    const std::string& cell = scene.CellOf(m.robot);
    if (on && on->id != cell) {
      s.reason = "on table '" + on->id + "', not this robot's work cell '" + cell + "'";
      return s;
    }
  }
  Eigen::VectorXd seed = Eigen::Map<const Eigen::VectorXd>(
      m.robot.initial_joints.data(), static_cast<Eigen::Index>(m.robot.initial_joints.size()));
  const Pose X_BW = m.robot.X_WB.inverse();
  const auto accept = [&](const Eigen::VectorXd& q) { return m.checker->IsStateValid(q); };
  std::string last_reason = "no grasp angle is reachable";
  for (double angle : motion::GraspAngles(m.options.angles)) {
    bool reachable = false;
    for (bool flipped : {false, true}) {
      const auto grasp = motion::MakeSideGrasp(*t, m.robot.X_WB, angle, flipped, m.options.grasp);
      if (!grasp) {
        last_reason = grasp.error();
        break;
      }
      const auto at = m.ik->Solve(X_BW * grasp->X_WG, seed, m.options.ik, accept);
      if (at.status != motion::IkStatus::kSolved) continue;
      const auto pre = m.ik->Solve(X_BW * grasp->X_WPre, at.q, m.options.ik, accept);
      if (pre.status != motion::IkStatus::kSolved) continue;
      reachable = true;
      break;
    }
    if (reachable) s.feasible_angles.push_back(angle);
  }
  if (s.feasible_angles.empty()) {
    s.reason = last_reason;
    return s;
  }
  s.feasible = true;
  s.alpha = *std::max_element(s.feasible_angles.begin(), s.feasible_angles.end());
  s.beta = *std::min_element(s.feasible_angles.begin(), s.feasible_angles.end());

  // The rays: angle 0 points from the target to the robot's base.
  const Eigen::Vector2d to_base = m.robot.X_WB.translation().head<2>() - c;
  const double D = to_base.norm();
  const Eigen::Vector2d d0 = to_base / std::max(D, 1e-9);
  // A triangle cannot hold a wedge of nearly pi (its rays would be collinear): it spans at
  // most kMaxWedge about the middle angle, where the grasps that clear the fewest
  // objects approach from; the objects beside the target block none of those.
  const double mid = (s.alpha + s.beta) / 2;
  const double half = std::min((s.alpha - s.beta) / 2, kMaxWedge / 2);
  const double hi = mid + half, lo = mid - half;
  // Long enough for the triangle to hold every part of a footprint that lies in the wedge
  // no farther than the base (along the middle direction): each footprint is clipped to
  // that region, and a point at depth h along the middle needs rays of h / cos(half). A
  // single feasible angle makes the wedge a ray: the footprints it crosses count.
  const Eigen::Vector2d u_mid = Rotate(d0, mid), u_lo = Rotate(d0, lo), u_hi = Rotate(d0, hi);
  const double slack = half < 1e-6 ? 1e-9 : 0.0;
  double L = 0;
  for (const auto& o : scene.objects) {
    if (o.id == target) continue;
    Polygon2 poly = Footprint(o.shape, o.X_WO);
    // Left of the lo ray, right of the hi ray, not beyond the base.
    poly =
        ClipHalfPlane(poly, [&](const Eigen::Vector2d& p) { return Cross(u_lo, p - c) + slack; });
    poly =
        ClipHalfPlane(poly, [&](const Eigen::Vector2d& p) { return -Cross(u_hi, p - c) + slack; });
    poly = ClipHalfPlane(poly, [&](const Eigen::Vector2d& p) { return D - u_mid.dot(p - c); });
    for (const auto& p : poly) L = std::max(L, u_mid.dot(p - c) / std::cos(half));
  }
  if (half < 1e-6) {
    // The ray itself: its far crossing of each footprint.
    for (const auto& o : scene.objects) {
      if (o.id == target) continue;
      const Polygon2 poly = Footprint(o.shape, o.X_WO);
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d a = poly[i] - c, b = poly[(i + 1) % poly.size()] - c;
        const double da = Cross(u_mid, a), db = Cross(u_mid, b);
        if ((da > 0) == (db > 0)) continue;
        const Eigen::Vector2d x = a + (b - a) * (da / (da - db));
        const double t = u_mid.dot(x);
        if (t > 0 && t <= D) L = std::max(L, t);
      }
    }
  }
  s.triangle = {c, c + L * Rotate(d0, hi), c + L * Rotate(d0, lo)};
  s.obstacles = ObjectsInInflatedTriangle(scene, s.triangle, radius_, target);
  return s;
}

ObstacleBid BidOf(const Selection& s, std::uint64_t round, const std::string& robot,
                  std::uint64_t epoch) {
  return {round,     robot,      epoch,        s.target,
          s.feasible, s.alpha,   s.beta,       s.obstacles,
          {s.triangle.begin(), s.triangle.end()}, s.inflation, s.reason};
}

nlohmann::json SelectionRecord(const Selection& s, std::uint64_t round) {
  nlohmann::json triangle = nlohmann::json::array();
  for (const auto& p : s.triangle) triangle.push_back({p.x(), p.y()});
  return {{"round", round},
          {"target", s.target},
          {"feasible", s.feasible},
          {"alpha", s.alpha},
          {"beta", s.beta},
          {"feasible_angles", s.feasible_angles},
          {"triangle", std::move(triangle)},
          {"inflation", s.inflation},
          {"obstacles", s.obstacles},
          {"reason", s.reason}};
}

}  // namespace mrtmp::agents
