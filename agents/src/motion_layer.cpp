#include "mrtmp/agents/motion_layer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/clock.h"
#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/sphere_checker.h"
#include "mrtmp/motion/trajectory.h"

namespace mrtmp::agents {

namespace {

using motion::FclChecker;
using motion::WorldChecker;
using motion::MotionPlanner;
using motion::PlanRequest;
using motion::PlanResult;
using motion::PlanStatus;

// A held object slightly shorter than it is (by the padding and 3 mm at each end): it
// stands on the table when grasped and on the safe region when released, contacts the
// world does not count.
Shape Shrunk(const Shape& s, double padding) {
  Shape out = s;
  const double cut = 2 * (padding + 0.003);
  if (out.kind == Shape::Kind::kCylinder) {
    out.length = std::max(0.01, out.length - cut);
  } else {
    out.box_size.z() = std::max(0.01, out.box_size.z() - cut);
  }
  return out;
}

// The same for an object that may lie: its vertical extent shrinks, whichever of its
// dimensions that is (a lying cylinder's radius, the box side that is up).
// `sink`: m it stands in the support as sensed (the world's contact model rests a lying
// cylinder on its rims), taken off too.
Shape ShrunkVertically(const Shape& s, const Pose& X_WO, double padding, double sink) {
  const Eigen::Matrix3d& R = X_WO.rotation();
  const double cut = 2 * (padding + 0.003 + std::max(0.0, sink));
  Shape out = s;
  if (s.kind == Shape::Kind::kCylinder) {
    if (std::abs(R(2, 2)) >= std::cos(0.2)) return Shrunk(s, padding + std::max(0.0, sink));
    // Lying, perhaps with one rim lower than the other: both ways.
    out.radius = std::max(0.005, out.radius - cut / 2);
    out.length = std::max(0.01, out.length - cut);
    return out;
  }
  int up = 0;
  R.row(2).cwiseAbs().maxCoeff(&up);
  out.box_size[up] = std::max(0.01, out.box_size[up] - cut);
  return out;
}

double ShapeRadius(const Shape& s) {
  return s.kind == Shape::Kind::kBox ? s.box_size.norm() / 2 : std::hypot(s.radius, s.length / 2);
}

// Sets a padding for a scope and puts the one before back when it ends (an exception
// included).
class PaddingOverride {
 public:
  PaddingOverride(double& padding, double value) : padding_(padding), before_(padding) {
    padding_ = value;
  }
  ~PaddingOverride() { padding_ = before_; }
  PaddingOverride(const PaddingOverride&) = delete;
  PaddingOverride& operator=(const PaddingOverride&) = delete;

 private:
  double& padding_;
  double before_;
};

// m of a planned approach that go straight in at its end.
constexpr double kFinalApproach = 0.06;

// Turns of the approach from the radial tried when setting an object down (rad).
constexpr double kPlaceTurns[] = {0.0, 0.6, -0.6, 1.1, -1.1};

// Radius of a standing object's footprint about its axis.
double FootprintRadius(const Shape& s) {
  return s.kind == Shape::Kind::kBox ? std::hypot(s.box_size.x(), s.box_size.y()) / 2 : s.radius;
}

// Where `object` may be set aside on the table when no safe-region slot is left: in the
// reach band of the arm at `base`, with room for the fingers between it and every other
// object, and off every arm's way to every target still on the table: the disc about the
// target where the hand closes, and the corridor from there to that arm's base that the
// forearm sweeps. Farthest from every way first. (The wedges of obstacle selection, paper sec.
// 3.1, up to 120 degrees wide, leave no room at all on a cluttered table.)
std::vector<Eigen::Vector3d> TableSpots(const WorldSnapshot& world, const std::string& object,
                                        const Eigen::Vector3d& base) {
  constexpr double kStep = 0.04, kEdge = 0.06, kHand = 0.12, kFingers = 0.08, kHandDisc = 0.2;
  constexpr double kNear = 0.35, kFar = 0.68;  // m from the base a side grasp reaches well
  const SceneObject* moved = world.scene.FindObject(object);
  if (!moved) return {};
  const double own = FootprintRadius(moved->shape);
  const std::vector<const SceneObject*> on_table = world.OnTable();
  struct Way {
    Eigen::Vector2d apex, to_robot;
    double length;
  };
  std::vector<Way> ways;
  // Every robot's way to every target, not only this one's: another arm may pick it.
  const Table& here = world.scene.NearestTable(base.head<2>());
  for (const auto& t : world.scene.targets) {
    const SceneObject* o = world.scene.FindObject(t);
    if (!o || t == object || std::find(on_table.begin(), on_table.end(), o) == on_table.end())
      continue;
    const Eigen::Vector2d apex = o->X_WO.translation().head<2>();
    for (const auto& r : world.scene.robots) {
      const Eigen::Vector2d d = r.X_WB.translation().head<2>() - apex;
      if (&world.scene.NearestTable(r.X_WB.translation().head<2>()) != &here || d.norm() > kFar + 0.2)
        continue;  // another work cell's robot, or one the target is out of reach of
      ways.push_back({apex, d.normalized(), d.norm()});
    }
  }
  // How far p is off way `w`: the disc about the target where the hand closes and the
  // corridor along which the forearm reaches it.
  const auto off_way = [&](const Eigen::Vector2d& p, const Way& w) {
    const Eigen::Vector2d v = p - w.apex;
    const double along = std::clamp(v.dot(w.to_robot), 0.0, w.length);
    const double corridor = (v - along * w.to_robot).norm();
    return std::min(corridor, std::max(0.0, v.norm() - kHandDisc + kHand));
  };
  // The robot's own table (its work cell).
  const Table& table = world.scene.NearestTable(base.head<2>());
  const Pose& X_WT = table.X_WT;
  const double hx = table.size_x / 2 - kEdge, hy = table.size_y / 2 - kEdge;
  std::vector<std::pair<double, Eigen::Vector3d>> spots;
  for (double u = -hx; u <= hx; u += kStep) {
    for (double v = -hy; v <= hy; v += kStep) {
      const Eigen::Vector3d p = X_WT * Eigen::Vector3d(u, v, 0);
      const double reach = (p - base).head<2>().norm();
      if (reach < kNear || reach > kFar) continue;
      bool free = true;
      for (const SceneObject* other : on_table) {
        if (other->id == object) continue;
        const double gap =
            (other->X_WO.translation() - p).head<2>().norm() - FootprintRadius(other->shape) - own;
        free = free && gap >= kFingers;
      }
      double clearance = std::numeric_limits<double>::infinity();
      for (const Way& w : ways) clearance = std::min(clearance, off_way(p.head<2>(), w));
      if (free && clearance >= kHand) spots.push_back({clearance, p});
    }
  }
  std::sort(spots.begin(), spots.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Eigen::Vector3d> out;
  for (const auto& [c, p] : spots) out.push_back(p);
  return out;
}

// The entries `joints` of `arm`, the others (the gripper) of `rest`: a seed from the home
// pose that keeps the hand as it is.
Eigen::VectorXd WithJointsOf(const Eigen::VectorXd& arm, const Eigen::VectorXd& rest,
                             const std::vector<int>& joints) {
  Eigen::VectorXd q = rest;
  for (int j : joints) {
    if (j < arm.size() && j < rest.size()) q[j] = arm[j];
  }
  return q;
}

}  // namespace

std::vector<motion::Grasp> MotionLayer::Grasps(const SceneObject& o,
                                               std::string* why_none) const {
  std::vector<motion::Grasp> out;
  // Side grasps (the paper's), angles nearest straight-on first: they keep the arm in
  // front of the robot.
  std::vector<double> angles = motion::GraspAngles(options_.angles);
  std::stable_sort(angles.begin(), angles.end(),
                   [](double a, double b) { return std::abs(a) < std::abs(b); });
  for (double angle : angles) {
    for (bool flipped : {false, true}) {
      const auto g = motion::MakeSideGrasp(o, self_.X_WB, angle, flipped, options_.grasp);
      if (!g) {
        if (why_none) *why_none = g.error();
        break;
      }
      out.push_back(*g);
    }
  }
  if (options_.grasps == motion::GraspSet::kSide) return out;
  // From above: an upright object's top, or one lying on its side.
  for (double angle : motion::TopGraspAngles(o, self_.X_WB, options_.top_angles, options_.grasp)) {
    const auto g = motion::MakeTopGrasp(o, self_.X_WB, angle, options_.grasp);
    if (!g) {
      if (why_none && out.empty()) *why_none = g.error();
      continue;
    }
    out.push_back(*g);
  }
  return out;
}

std::vector<const SceneObject*> WorldSnapshot::OnTable() const {
  std::vector<const SceneObject*> out;
  for (const auto& o : scene.objects) {
    auto it = status.find(o.id);
    if (it == status.end() || it->second == ObjectStatus::kOnTable) out.push_back(&o);
  }
  return out;
}

const char* QueryStatusName(QueryStatus status) {
  switch (status) {
    case QueryStatus::kPlanned:
      return "planned";
    case QueryStatus::kBlocked:
      return "blocked";
    case QueryStatus::kInfeasible:
      return "infeasible";
  }
  return "unknown";
}

struct MotionLayer::Impl {
  std::vector<int> arm;   // entries of q that are arm joints
  std::vector<int> grip;  // prismatic entries (the gripper)
  double width_per_q = 0;
  Eigen::VectorXd vmax, amax, jmax;  // jmax empty: jerk not bounded
  Eigen::VectorXd lower, upper;  // joint limits
  std::vector<std::string> touching;  // links that may touch a held object
  int tool = -1;

  // A checker for the world: every object but `exclude` and what this hand holds, the
  // table, the fixtures, and the other arms where they are.
  // `padding` < 0: the layer's padding now.
  std::shared_ptr<const motion::SphereModel> spheres;  // with checker "spheres"

  std::unique_ptr<WorldChecker> Checker(const MotionLayer& m, const WorldSnapshot& w,
                                        const std::set<std::string>& exclude, bool objects = true,
                                        double padding = -1) const {
    Scene s = w.scene;
    // What another hand holds is an obstacle where it is: that arm rests (were it moving,
    // its reservation would keep this one out).
    std::erase_if(s.objects, [&](const SceneObject& o) {
      return !objects || exclude.count(o.id) || o.id == w.held;
    });
    const double pad = padding >= 0 ? padding : m.options_.padding;
    std::unique_ptr<WorldChecker> c;
    if (spheres) {
      motion::SphereCheckerOptions o;
      o.padding = std::max(0.0, pad - spheres->max_overshoot());
      o.max_overshoot = spheres->max_overshoot();
      c = std::make_unique<motion::SphereChecker>(m.model_, m.self_.X_WB, motion::SceneObstacles(s),
                                                  o, nullptr, spheres);
    } else {
      motion::FclCheckerOptions o;
      o.padding = pad;
      c = std::make_unique<FclChecker>(m.model_, m.self_.X_WB, motion::SceneObstacles(s), o);
    }
    for (const auto& r : w.scene.robots) {
      if (r.id == m.self_.id) continue;
      auto it = w.arms.find(r.id);
      if (it != w.arms.end() && it->second.size() == m.model_->num_q()) {
        c->AddRobotObstacle(r.id, *m.model_, r.X_WB, it->second);
      }
    }
    return c;
  }

  Eigen::VectorXd WithOpening(Eigen::VectorXd q, double width) const {
    for (int j : grip) q[j] = width_per_q > 0 ? width / width_per_q : 0.0;
    return q;
  }

  // Whether a timed trajectory may be sent in place of its path: every chord between its
  // samples free under `checker` (the one the path was planned with) at the re-check
  // resolution, and no moving joint within a milliradian of its limit (where the
  // spline between samples could pass it).
  bool Accepts(const motion::Trajectory& traj, const motion::CollisionChecker& checker,
               const MotionLayerOptions& o) const {
    constexpr double kLimitMargin = 1e-3;
    for (std::size_t k = 0; k + 1 < traj.q.size(); ++k) {
      for (int j : arm) {
        if (std::abs(traj.qd[k][j]) > 1e-9 && (traj.q[k][j] < lower[j] + kLimitMargin ||
                                               traj.q[k][j] > upper[j] - kLimitMargin)) {
          return false;
        }
      }
      if (!checker.IsMotionValidWithin(traj.q[k], traj.q[k + 1], o.planner.check_resolution))
        return false;
    }
    return true;
  }

  // Appends a planned path to a motion, timed, starting at the motion's end. In order of
  // preference, each if `checker` accepts it (Accepts): through its waypoints, corners
  // rounded; stopping at every waypoint, jerk-limited; stopping at every waypoint
  // unsmoothed, which follows the path exactly. Without a checker: stopping, jerk-limited,
  // unchecked. That one stays on each straight segment and, within the smoothing window
  // T of a waypoint, within the convex hull of the path's states at most a T^2 / 2 from it
  // (0.15 mrad at the agents' scaled limits): far inside the padding every path is
  // planned with.
  void Append(ArmMotion& motion, const std::vector<Eigen::VectorXd>& path, double dt,
              const MotionLayerOptions& o, const motion::CollisionChecker* checker = nullptr) const {
    if (path.empty()) return;
    motion::Trajectory traj;
    if (checker && o.corner_deviation > 0 && path.size() > 2) {
      traj = motion::TimeParameterizeAlongPath(path, vmax, amax, o.corner_deviation, dt, 1e-3, jmax);
      if (!Accepts(traj, *checker, o)) traj = {};
    }
    if (traj.t.empty() && jmax.size() > 0) {
      traj = motion::TimeParameterize(path, vmax, amax, dt, jmax);
      if (checker && !Accepts(traj, *checker, o)) traj = {};
    }
    if (traj.t.empty()) traj = motion::TimeParameterize(path, vmax, amax, dt);
    const double t0 = motion.duration();
    for (std::size_t k = 0; k < traj.t.size(); ++k) {
      if (!motion.t.empty() && k == 0) continue;  // the same state as the previous end
      Eigen::VectorXd q(arm.size()), qd(arm.size()), qdd(arm.size());
      for (std::size_t j = 0; j < arm.size(); ++j) {
        q[j] = traj.q[k][arm[j]];
        qd[j] = traj.qd[k][arm[j]];
        qdd[j] = traj.qdd[k][arm[j]];
      }
      motion.t.push_back(t0 + traj.t[k]);
      motion.q.push_back(q);
      motion.qd.push_back(qd);
      motion.qdd.push_back(qdd);
    }
    for (std::size_t k = motion.path.empty() ? 0 : 1; k < path.size(); ++k)
      motion.path.push_back(path[k]);
  }

  // A rest of `seconds` at the motion's end, with a gripper step at its start.
  void Grip(ArmMotion& motion, bool close, double width, const std::string& object,
            double seconds) const {
    motion.gripper.push_back({motion.duration(), close, width, object});
    motion.t.push_back(motion.duration() + seconds);
    motion.q.push_back(motion.q.back());
    motion.qd.push_back(Eigen::VectorXd::Zero(motion.q.back().size()));
    motion.qdd.push_back(Eigen::VectorXd::Zero(motion.q.back().size()));
  }
};

MotionLayer::MotionLayer(std::shared_ptr<const RobotModel> model, const SceneRobot& self,
                         const ArmDynamics& limits, MotionLayerOptions options)
    : impl_(std::make_unique<Impl>()), model_(std::move(model)), self_(self), options_(options) {
  Impl& m = *impl_;
  const auto& joints = model_->description().joints;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].type == ActuatedJoint::Type::kPrismatic) {
      m.grip.push_back(static_cast<int>(j));
      m.width_per_q += 1;
      for (double mult : joints[j].mimic_multipliers) m.width_per_q += std::abs(mult);
    } else {
      m.arm.push_back(static_cast<int>(j));
    }
  }
  if (m.grip.size() > 1) m.width_per_q /= static_cast<double>(m.grip.size());
  m.vmax = model_->velocity() * options_.velocity_scale;
  m.amax = limits.max_acceleration * options_.acceleration_scale;
  m.jmax = limits.max_jerk * options_.acceleration_scale;
  m.lower = model_->lower();
  m.upper = model_->upper();
  if (options_.checker == "spheres") {
    m.spheres = std::make_shared<const motion::SphereModel>(*model_, options_.sphere_overshoot);
  } else if (options_.checker != "fcl") {
    throw ConfigError("motion layer options", "checker", options_.checker,
                      "expected fcl or spheres");
  }
  m.tool = model_->LinkIndex(options_.tool_link);
  if (m.tool < 0) {
    throw ConfigError(model_->description().source, "tool link", options_.tool_link,
                      "no such link in the robot description");
  }
  // The hand and the links below it (the fingers) may touch what they hold.
  const int hand = model_->LinkIndex(options_.hand_link);
  for (std::size_t l = 0; l < model_->links().size(); ++l) {
    const auto chain = model_->Chain(static_cast<int>(l));
    if (hand >= 0 && std::find(chain.begin(), chain.end(), hand) != chain.end())
      m.touching.push_back(model_->links()[l].name);
  }
  if (!std::isfinite(options_.grasp.palm_distance))
    options_.grasp.palm_distance =
        motion::PalmDistance(*model_, options_.hand_link, options_.tool_link);
  home_ = Eigen::VectorXd::Zero(model_->num_q());
  for (int j = 0; j < model_->num_q() && j < static_cast<int>(self_.initial_joints.size()); ++j)
    home_[j] = self_.initial_joints[j];
}

MotionLayer::~MotionLayer() = default;

namespace {

// Entries kept per cache; past that the cache starts again (a task's queries repeat within
// a few graphs, not across the run).
constexpr std::size_t kCacheEntries = 512;

void Quantised(std::string& out, double v, double unit) {
  fmt::format_to(std::back_inserter(out), "{},", std::llround(v / unit));
}

void Quantised(std::string& out, const Eigen::VectorXd& q, double unit) {
  for (Eigen::Index k = 0; k < q.size(); ++k) Quantised(out, q[k], unit);
  out += ';';
}

void Quantised(std::string& out, const Pose& X) {
  for (int k = 0; k < 3; ++k) Quantised(out, X.translation()[k], 1e-4);
  Eigen::Quaterniond quat(X.rotation());
  if (quat.w() < 0) quat.coeffs() *= -1;  // one sign for the same rotation
  for (int k = 0; k < 4; ++k) Quantised(out, quat.coeffs()[k], 1e-4);
  out += ';';
}

// What a query's answer depends on besides its arguments: every object's status and pose,
// every arm's joints, what this hand holds. The statics (tables, fixtures, safe regions,
// robots) do not change under an agent.
std::string Fingerprint(const WorldSnapshot& w) {
  std::string out;
  out.reserve(64 * w.scene.objects.size());
  for (const auto& o : w.scene.objects) {
    out += o.id;
    const auto it = w.status.find(o.id);
    fmt::format_to(std::back_inserter(out), ":{}:",
                   it == w.status.end() ? -1 : static_cast<int>(it->second));
    Quantised(out, o.X_WO);
  }
  for (const auto& [id, q] : w.arms) {
    out += id + "=";
    Quantised(out, q, 1e-5);
  }
  out += "held=" + w.held + ";targets=";
  for (const auto& t : w.scene.targets) out += t + ",";
  return out;
}

}  // namespace

QueryResult MotionLayer::Cached(const std::string& key, const std::function<QueryResult()>& plan) {
  if (auto it = cache_.find(key); it != cache_.end()) {
    ++cache_hits_;
    QueryResult r = it->second;
    r.cached = true;
    r.plans = 0;
    r.planning_s = 0;
    return r;
  }
  QueryResult r = plan();
  // A failure a planning time limit may have caused (a busy machine) is not the world's
  // answer: asked again, it is planned again.
  if (r.status != QueryStatus::kPlanned && r.timed_out) return r;
  if (cache_.size() >= kCacheEntries) cache_.clear();
  cache_.emplace(key, r);
  return r;
}

std::vector<std::string> MotionLayer::GraspBlockers(const WorldSnapshot& world,
                                                    const std::string& object) {
  // At the fine padding a pick may fall back to: what must move, not what might be close.
  const PaddingOverride at_fine(options_.padding, options_.fine_padding > 0
                                                   ? std::min(options_.padding, options_.fine_padding)
                                                   : options_.padding);
  const std::string key = fmt::format("{}|{}|", options_.padding, object) + Fingerprint(world);
  if (auto it = blockers_cache_.find(key); it != blockers_cache_.end()) {
    ++cache_hits_;
    return it->second;
  }
  auto out = GraspBlockersUncached(world, object);
  if (blockers_cache_.size() >= kCacheEntries) blockers_cache_.clear();
  blockers_cache_.emplace(key, out);
  return out;
}

QueryResult MotionLayer::NormalThenFine(const std::string& kind, const std::string& key,
                                        const std::function<QueryResult()>& plan) {
  QueryResult r = Cached(fmt::format("{}|{}|", kind, options_.padding) + key, plan);
  if (r.status == QueryStatus::kPlanned || options_.fine_padding <= 0 ||
      options_.fine_padding >= options_.padding)
    return r;
  // Closer to the neighbours: fingers between objects a few millimetres apart, or an arm
  // that a motion planned so left within the normal padding of something. The dense
  // re-check stays continuous with any padding of at least half its resolution.
  QueryResult fine;
  {
    const PaddingOverride at_fine(options_.padding, options_.fine_padding);
    fine = Cached(fmt::format("{}|{}|", kind, options_.padding) + key, plan);
  }
  if (fine.status != QueryStatus::kPlanned) {
    // The reasons at the normal padding; the cost of both.
    r.plans += fine.plans;
    r.planning_s += fine.planning_s;
    r.cached = r.cached && fine.cached;
    r.timed_out = r.timed_out || fine.timed_out;
    return r;
  }
  fine.plans += r.plans;
  fine.planning_s += r.planning_s;
  return fine;
}

QueryResult MotionLayer::PlanPick(const WorldSnapshot& world, const std::string& object) {
  return NormalThenFine("pick", object + "|" + Fingerprint(world),
                        [&] { return PlanPickUncached(world, object); });
}

QueryResult MotionLayer::PlanPlace(const WorldSnapshot& world, const std::string& object,
                                   const Pose& X_TO, const std::optional<Eigen::VectorXd>& start,
                                   bool may_set_aside) {
  std::string key = object + "|";
  Quantised(key, X_TO);
  if (start) Quantised(key, *start, 1e-5);
  key += may_set_aside ? "aside|" : "slots|";
  key += Fingerprint(world);
  return NormalThenFine(
      "place", key, [&] { return PlanPlaceUncached(world, object, X_TO, start, may_set_aside); });
}

std::vector<std::string> MotionLayer::GraspBlockersUncached(const WorldSnapshot& world,
                                                            const std::string& object) {
  const Impl& m = *impl_;
  const SceneObject* o = world.scene.FindObject(object);
  if (!o) return {};
  const auto here = world.arms.find(self_.id);
  const Eigen::VectorXd q0 = here != world.arms.end() ? here->second : home_;
  // IK against the table, fixtures and arms only; then the objects that state touches.
  auto statics = m.Checker(*this, world, {object}, false);
  auto all = m.Checker(*this, world, {object}, true);
  const motion::IkSolver ik(model_, options_.tool_link);
  const Pose X_BW = self_.X_WB.inverse();
  // Per reachable angle, the objects in the way. Each object ranks by the smallest set it
  // belongs to: removing the members of a small set frees that grasp soonest.
  std::map<std::string, std::size_t> rank;
  bool free = false;
  std::optional<MotionPlanner> line;  // straight approaches against the statics
  // One hand orientation per side angle is enough to know what is in the way there: the
  // turned-over hand is looked at only where the other one reaches nothing.
  std::set<double> side_reached;
  for (const motion::Grasp& grasp : Grasps(*o, nullptr)) {
    const motion::Grasp* g = &grasp;
    const bool side = g->family == motion::GraspFamily::kSide;
    if (side && g->flipped && side_reached.count(g->angle)) continue;
    const double angle = g->angle;
    const auto accept = [&](const Eigen::VectorXd& q) { return statics->IsStateValid(q); };
    // Only what stands on the table can be moved out of the way (an object in a safe
    // region or in another hand is an obstacle, not a blocker).
    const auto movable = [&](const std::string& id) {
      auto it = world.status.find(id);
      return world.scene.FindObject(id) &&
             (it == world.status.end() || it->second == ObjectStatus::kOnTable);
    };
    // On each branch of the arm that reaches the grasp, the objects its grasp, pre-grasp
    // and the states between them touch; the angle's set is the smallest.
    std::optional<std::set<std::string>> in_way_at_best;
    int branches = 0;
    ik.ForEachSolution(X_BW * g->X_WG, q0, options_.ik_seeds, accept, 0.3, {},
                       [&](const Eigen::VectorXd& at) {
      if (++branches > options_.ik_branches) return false;
      const auto pre = ik.Solve(X_BW * g->X_WPre, at, {}, accept);
      if (pre.status != motion::IkStatus::kSolved) return true;
      std::set<std::string> touched;
      const auto touches = [&](const Eigen::VectorXd& q) {
        for (const auto& c : all->Collisions(q)) {
          if (movable(c.b)) touched.insert(c.b);
          if (movable(c.a)) touched.insert(c.a);
        }
      };
      for (int k = 0; k <= 4; ++k) touches(pre.q + (at - pre.q) * (k / 4.0));
      if (touched.empty()) {
        // Free at those states: the approach as a pick makes it, a straight line, must be
        // free too. Blocked by the arm itself or the statics, this branch is of no use;
        // what it touches along the line is in the way.
        if (!line) line.emplace(model_, statics->Clone(), options_.tool_link, options_.planner);
        const PlanResult approach = line->PlanLinear(pre.q, X_BW * g->X_WG);
        if (approach.status != PlanStatus::kSolved) return true;
        for (const auto& q : approach.path) touches(q);
      }
      if (!in_way_at_best || touched.size() < in_way_at_best->size()) in_way_at_best = touched;
      return !touched.empty();  // a free branch: nothing is in this angle's way
    }, {WithJointsOf(home_, q0, m.arm)});
    if (!in_way_at_best) {
      spdlog::debug("blockers of {}, {} grasp at {:.2f} rad: no branch reaches it", object,
                    motion::GraspFamilyName(g->family), angle);
      continue;
    }
    if (side) side_reached.insert(g->angle);
    const std::set<std::string>& in_way = *in_way_at_best;
    spdlog::debug("blockers of {}, {} grasp at {:.2f} rad: [{}]", object,
                  motion::GraspFamilyName(g->family), angle, fmt::join(in_way, ", "));
    free = free || in_way.empty();
    for (const auto& id : in_way) {
      auto [it, fresh] = rank.emplace(id, in_way.size());
      if (!fresh) it->second = std::min(it->second, in_way.size());
    }
  }
  if (free) return {};
  std::vector<std::string> out;
  for (const auto& [id, r] : rank) out.push_back(id);
  // Smallest sets first, then nearest the robot (those it can reach).
  const Eigen::Vector2d base = self_.X_WB.translation().head<2>();
  const auto dist = [&](const std::string& id) {
    return (world.scene.FindObject(id)->X_WO.translation().head<2>() - base).norm();
  };
  std::sort(out.begin(), out.end(), [&](const std::string& a, const std::string& b) {
    if (rank[a] != rank[b]) return rank[a] < rank[b];
    return dist(a) != dist(b) ? dist(a) < dist(b) : a < b;
  });
  return out;
}

QueryResult MotionLayer::PlanPickUncached(const WorldSnapshot& world, const std::string& object) {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  QueryResult r;
  const SceneObject* o = world.scene.FindObject(object);
  if (!o) {
    r.detail = "no object '" + object + "'";
    return r;
  }
  if (auto it = world.status.find(object);
      it != world.status.end() && it->second != ObjectStatus::kOnTable) {
    r.detail = fmt::format("{} is {}, not on the table", object, ObjectStatusName(it->second));
    return r;
  }
  if (!world.held.empty()) {
    r.detail = "the hand already holds " + world.held;
    return r;
  }
  const auto here = world.arms.find(self_.id);
  if (here == world.arms.end()) {
    r.detail = "the arm's state is unknown";
    return r;
  }
  auto with = m.Checker(*this, world, {});
  auto without = m.Checker(*this, world, {object});
  const Pose X_BW = self_.X_WB.inverse();
  std::string last = "no grasp angle is reachable";
  std::string why_none;
  const std::vector<motion::Grasp> grasps = Grasps(*o, &why_none);
  if (grasps.empty() && !why_none.empty()) last = why_none;
  bool any_reachable = false;
  int tried_transits = 0;
  // The hand stays as open as it is until it closes on the object.
  const Eigen::VectorXd& start = here->second;
  MotionPlanner near(model_, without->Clone(), options_.tool_link, options_.planner);
  MotionPlanner far(model_, with->Clone(), options_.tool_link, options_.planner);
  bool transits_spent = false;
  for (const motion::Grasp& grasp : grasps) {
    if (transits_spent) break;
    const motion::Grasp* g = &grasp;
    const double angle = g->angle;
    const char* family = motion::GraspFamilyName(g->family);
    // The grasp among the other objects (the fingers go around this one), on each of
    // the arm's branches that reaches it: one blocked on its way leaves the others.
    const auto accept_at = [&](const Eigen::VectorXd& q) { return without->IsStateValid(q); };
    const auto accept_pre = [&](const Eigen::VectorXd& q) { return with->IsStateValid(q); };
    int branches = 0;
    bool planned = false;
    near.ik().ForEachSolution(X_BW * g->X_WG, start, options_.ik_seeds, accept_at, 0.3, {},
                              [&](const Eigen::VectorXd& at) {
      if (++branches > options_.ik_branches) return false;
      const auto pre = near.ik().Solve(X_BW * g->X_WPre, at, {}, accept_pre);
      if (pre.status != motion::IkStatus::kSolved) {
        last = fmt::format("{} pre-grasp at {:.2f} rad: {}", family, angle,
                           motion::IkStatusName(pre.status));
        spdlog::debug("pick {} branch {}: {}", object, branches, last);
        return true;
      }
      any_reachable = true;
      ++r.plans;
      PlanResult approach = near.PlanLinear(pre.q, X_BW * g->X_WG);
      // Partly planned among all objects: the planned part is timed under `far`'s
      // checker, the last stretch in under `near`'s.
      std::size_t planned_part = 0;  // states of approach.path planned under `far`
      if (approach.status != PlanStatus::kSolved && options_.short_plan_budget > 0) {
        // Planned, with the object an obstacle, to where the fingers are about to reach
        // it; the last stretch straight in (a planned one might sweep the fingers through
        // the object).
        const std::string straight = approach.detail;
        Pose X_WN = g->X_WG;
        X_WN.translation() -= kFinalApproach * g->X_WG.rotation().col(2);
        ++r.plans;
        const PlanResult to_near = far.Plan(
            PlanRequest{pre.q, std::nullopt, X_BW * X_WN, options_.short_plan_budget});
        r.timed_out = r.timed_out || to_near.status == PlanStatus::kTimedOut;
        PlanResult in;
        if (to_near.status == PlanStatus::kSolved) {
          ++r.plans;
          in = near.PlanLinear(to_near.path.back(), X_BW * g->X_WG);
        }
        if (to_near.status == PlanStatus::kSolved && in.status == PlanStatus::kSolved) {
          approach = to_near;
          planned_part = to_near.path.size();
          approach.path.insert(approach.path.end(), in.path.begin() + 1, in.path.end());
        } else {
          approach.detail =
              straight + "; planned: " +
              (to_near.status != PlanStatus::kSolved
                   ? std::string(motion::PlanStatusName(to_near.status)) + " " + to_near.detail
                   : "the last " + std::to_string(static_cast<int>(kFinalApproach * 100)) +
                         " cm: " + in.detail);
        }
      }
      if (approach.status != PlanStatus::kSolved) {
        last = fmt::format("{} approach at {:.2f} rad: {}", family, angle, approach.detail);
        spdlog::debug("pick {} branch {}: {}", object, branches, last);
        return true;
      }
      // Lift with the object in the hand: straight up where that line is free, else up
      // and back along the way the hand came (where an arm folded near its base has no
      // room to rise), else planned to those poses with the object attached.
      const auto held = without->CloneWorld();
      held->Attach(object,
                  ShrunkVertically(o->shape, o->X_WO, options_.padding,
                                   world.scene.TableTop() - LowestPoint(o->shape, o->X_WO)),
                  options_.tool_link, g->X_TO, m.touching);
      MotionPlanner lifting(model_, held->Clone(), options_.tool_link, options_.planner);
      // Up the full lift height; up and half or all of the way back along the approach;
      // up less (a third: clear of the table, the transit does the rest).
      const Eigen::Vector3d back = -g->X_WG.rotation().col(2) * options_.grasp.pregrasp_distance;
      const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ() * options_.grasp.lift_height;
      std::vector<Pose> lifts(4, g->X_WLift);
      lifts[1].translation() += 0.5 * back;
      lifts[2].translation() += back;
      lifts[3].translation() += (2.0 / 3.0) * down;
      PlanResult lift;
      std::vector<std::string> lift_failures;
      const int lift_rounds = options_.short_plan_budget > 0 ? 2 : 1;  // straight, planned
      for (int planned_lift = 0; planned_lift < lift_rounds && lift.status != PlanStatus::kSolved;
           ++planned_lift) {
        for (const Pose& X_WL : lifts) {
          ++r.plans;
          lift = planned_lift == 0
                     ? lifting.PlanLinear(approach.path.back(), X_BW * X_WL)
                     : lifting.Plan(PlanRequest{approach.path.back(), std::nullopt, X_BW * X_WL,
                                                options_.short_plan_budget});
          r.timed_out = r.timed_out || lift.status == PlanStatus::kTimedOut;
          if (lift.status == PlanStatus::kSolved) break;
          lift_failures.push_back(
              (planned_lift == 0 ? "" : std::string("planned: ") +
                                            motion::PlanStatusName(lift.status) + " ") +
              lift.detail);
        }
      }
      if (lift.status != PlanStatus::kSolved) {
        last = fmt::format("lift from the {} grasp at {:.2f} rad: {}", family, angle,
                           lift_failures.front());
        spdlog::debug("pick {} branch {}: lift at {:.2f} rad: {}", object, branches, angle,
                      fmt::join(lift_failures, "; "));
        return true;
      }
      // At most a few transits per query: each costs up to the planning budget.
      if (tried_transits >= options_.max_transits) {
        transits_spent = true;
        return false;
      }
      ++tried_transits;
      ++r.plans;
      const PlanResult transit =
          far.Plan(PlanRequest{start, pre.q, std::nullopt, options_.plan_budget});
      r.timed_out = r.timed_out || transit.status == PlanStatus::kTimedOut;
      if (transit.status != PlanStatus::kSolved) {
        last = fmt::format("transit to the {} pre-grasp at {:.2f} rad: {} {}", family, angle,
                           motion::PlanStatusName(transit.status), transit.detail);
        spdlog::debug("pick {} branch {}: {}", object, branches, last);
        return true;
      }
      ArmMotion& mo = r.motion;
      for (int j : m.arm) mo.joint_names.push_back(model_->description().joints[j].name);
      m.Append(mo, transit.path, options_.dt, options_, &far.checker());
      if (planned_part > 0) {
        const auto split = approach.path.begin() + static_cast<std::ptrdiff_t>(planned_part);
        m.Append(mo, {approach.path.begin(), split}, options_.dt, options_, &far.checker());
        m.Append(mo, {split - 1, approach.path.end()}, options_.dt, options_, &near.checker());
      } else {
        m.Append(mo, approach.path, options_.dt, options_, &near.checker());
      }
      m.Grip(mo, true, 0.0, object, options_.settle);
      m.Append(mo, lift.path, options_.dt, options_, &lifting.checker());
      mo.held = mo.held_after = object;
      mo.X_TH = g->X_TO;
      mo.held_radius = ShapeRadius(o->shape);
      mo.padding = options_.padding;
      r.status = QueryStatus::kPlanned;
      r.angle = angle;
      r.family = g->family;
      r.X_TO = g->X_TO;
      planned = true;
      return false;
    }, {WithJointsOf(home_, start, m.arm)});
    if (planned) {
      r.planning_s = SecondsSince(t0);
      return r;
    }
    if (branches == 0) {
      last = fmt::format("{} grasp at {:.2f} rad: no collision-free IK solution", family, angle);
      spdlog::debug("pick {}: {}", object, last);
    }
  }
  r.planning_s = SecondsSince(t0);
  // Is it out of reach, or is something in the way?
  r.blockers = GraspBlockers(world, object);
  if (!r.blockers.empty()) {
    r.status = QueryStatus::kBlocked;
    r.detail = fmt::format("every grasp of {} touches other objects ({})", object, last);
    r.planning_s = SecondsSince(t0);
    return r;
  }
  if (!any_reachable) last = (grasps.empty() ? "no grasp: " : "no grasp is reachable: ") + last;
  r.status = QueryStatus::kInfeasible;
  r.detail = last;
  return r;
}

QueryResult MotionLayer::PlanPlaceUncached(const WorldSnapshot& world, const std::string& object,
                                           const Pose& X_TO,
                                           const std::optional<Eigen::VectorXd>& start,
                                           bool may_set_aside) {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  QueryResult r;
  const SceneObject* o = world.scene.FindObject(object);
  const auto here = world.arms.find(self_.id);
  if (!o || (!start && here == world.arms.end())) {
    r.detail = o ? "the arm's state is unknown" : "no object '" + object + "'";
    return r;
  }
  const Eigen::VectorXd q0 = start ? *start : here->second;
  std::vector<const SafeRegion*> regions;
  for (const auto& s : world.scene.safe_regions) regions.push_back(&s);
  const Eigen::Vector3d base = self_.X_WB.translation();
  // This robot's own regions (those no other robot stands nearer to) first, nearest first:
  // a neighbour's region is the neighbour's room.
  const auto own = [&](const SafeRegion* r) {
    const double d = (r->X_WS.translation() - base).norm();
    for (const auto& other : world.scene.robots) {
      if (other.id != self_.id && (r->X_WS.translation() - other.X_WB.translation()).norm() < d)
        return false;
    }
    return true;
  };
  std::sort(regions.begin(), regions.end(), [&](const SafeRegion* a, const SafeRegion* b) {
    if (own(a) != own(b)) return own(a);
    return (a->X_WS.translation() - base).norm() < (b->X_WS.translation() - base).norm();
  });
  auto checker = m.Checker(*this, world, {object});
  // Carried at full size; set down shortened (it touches the slot at the end).
  const auto held = checker->CloneWorld(), setting = checker->CloneWorld();
  held->Attach(object, o->shape, options_.tool_link, X_TO, m.touching);
  setting->Attach(object, Shrunk(o->shape, options_.padding), options_.tool_link, X_TO, m.touching);
  MotionPlanner carry(model_, held->Clone(), options_.tool_link, options_.planner);
  MotionPlanner lower(model_, setting->Clone(), options_.tool_link, options_.planner);
  const Pose X_BW = self_.X_WB.inverse();
  std::string last = "every safe-region slot is taken";
  int n_taken = 0, n_unreachable = 0;
  int tried = 0;
  // Plans setting the object down on `spot`: kPlanned fills r; false when the arm does
  // not reach it with any hand pose.
  // The hand poses that set the object down on `spot`, in the order they are tried.
  // Primitives look the same upside down: a hand that grasped turned over may set the
  // object down turned over. Spots near the base are reached with the approach turned
  // from the radial.
  const auto placements = [&](const Eigen::Vector3d& spot) {
    std::vector<motion::Placement> out;
    for (double turn : kPlaceTurns) {
      for (const Pose& X : {X_TO, Pose(X_TO * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))})
        out.push_back(motion::MakePlacement(*o, X, spot, self_.X_WB, options_.grasp, turn));
    }
    return out;
  };
  const auto accept = [&](const Eigen::VectorXd& q) { return held->IsStateValid(q); };
  const auto pre_grasp = [&](const motion::Placement& p) {
    return carry.ik().Solve(X_BW * p.X_WPre, q0, {}, accept);
  };
  enum class Try { kPlanned, kUnreachable, kFailed };
  const auto attempt = [&](const Eigen::Vector3d& spot, const std::string& name) {
    // Every hand pose the arm reaches is tried until one sets the object down and backs
    // off clear of the neighbours.
    std::optional<PlanResult> down_ok, up_ok;
    // What the retreat was checked with when it is one straight line (else it stops at
    // its waypoints, unchecked after timing: parts of it were planned around the object).
    std::unique_ptr<motion::CollisionChecker> up_checker;
    bool reached = false;
    for (const motion::Placement& p : placements(spot)) {
      if (down_ok || tried >= 30) break;
      const motion::IkResult pre = pre_grasp(p);
      if (pre.status != motion::IkStatus::kSolved) continue;
      reached = true;
      ++tried;
      ++r.plans;
      PlanResult down = lower.PlanLinear(pre.q, X_BW * p.X_WG);
      if (down.status != PlanStatus::kSolved) {
        last = fmt::format("setting down on {}: {}", name, down.detail);
        continue;
      }
      // Back off upwards without the object; it stands where it was set (not yet an
      // obstacle in `checker`), between the open fingers.
      MotionPlanner away(model_, checker->Clone(), options_.tool_link, options_.planner);
      const Eigen::VectorXd open = m.WithOpening(down.path.back(), options_.grasp.max_opening);
      ++r.plans;
      PlanResult up = away.PlanLinear(open, X_BW * p.X_WPre);
      bool straight_up = true;  // one straight line, checked by `away`
      if (up.status != PlanStatus::kSolved) {
        // Else straight back along the approach, out from around the object; else back
        // as far as the fingers clear it, then planned up, the object an obstacle now.
        const std::string straight = up.detail;
        const Eigen::Vector3d approach = p.X_WG.rotation().col(2);
        Pose X_WBack = p.X_WG;
        X_WBack.translation() -= options_.grasp.pregrasp_distance * approach;
        ++r.plans;
        up = away.PlanLinear(open, X_BW * X_WBack);
        if (up.status != PlanStatus::kSolved && options_.short_plan_budget > 0) {
          Pose X_WOut = p.X_WG;
          X_WOut.translation() -= kFinalApproach * approach;
          ++r.plans;
          PlanResult out = away.PlanLinear(open, X_BW * X_WOut);
          if (out.status == PlanStatus::kSolved) {
            WorldSnapshot placed = world;
            placed.held.clear();
            placed.status[object] = ObjectStatus::kInSafeRegion;
            for (auto& other : placed.scene.objects) {
              if (other.id == object) other.X_WO = p.X_WG * X_TO;
            }
            MotionPlanner around(model_, m.Checker(*this, placed, {}), options_.tool_link,
                                 options_.planner);
            ++r.plans;
            const PlanResult rest = around.Plan(PlanRequest{
                out.path.back(), std::nullopt, X_BW * p.X_WPre, options_.short_plan_budget});
            r.timed_out = r.timed_out || rest.status == PlanStatus::kTimedOut;
            if (rest.status == PlanStatus::kSolved) {
              up = out;
              up.path.insert(up.path.end(), rest.path.begin() + 1, rest.path.end());
              straight_up = false;
            }
          }
        }
        if (up.status != PlanStatus::kSolved) {
          last = fmt::format("backing off from {}: {}; straight back: {}", name, straight,
                             up.detail);
          continue;
        }
      }
      down_ok = std::move(down);
      up_checker = straight_up ? away.checker().Clone() : nullptr;
      up_ok = std::move(up);
    }
    if (!reached) {
      last = fmt::format("{} is out of reach", name);
      return Try::kUnreachable;
    }
    if (!down_ok) return Try::kFailed;
    const PlanResult& down = *down_ok;
    const PlanResult& up = *up_ok;
    ++r.plans;
    const PlanResult transit =
        carry.Plan(PlanRequest{q0, down.path.front(), std::nullopt, options_.plan_budget});
    r.timed_out = r.timed_out || transit.status == PlanStatus::kTimedOut;
    if (transit.status != PlanStatus::kSolved) {
      last = fmt::format("carrying to {}: {} {}", name, motion::PlanStatusName(transit.status),
                         transit.detail);
      return Try::kFailed;
    }
    ArmMotion& mo = r.motion;
    for (int j : m.arm) mo.joint_names.push_back(model_->description().joints[j].name);
    mo.held = object;
    mo.X_TH = X_TO;
    mo.held_radius = ShapeRadius(o->shape);
    m.Append(mo, transit.path, options_.dt, options_, &carry.checker());
    m.Append(mo, down.path, options_.dt, options_, &lower.checker());
    m.Grip(mo, false, options_.grasp.max_opening, "", options_.settle);
    std::vector<Eigen::VectorXd> up_path = up.path;
    m.Append(mo, up_path, options_.dt, options_, up_checker.get());
    mo.padding = options_.padding;
    r.status = QueryStatus::kPlanned;
    r.slot = name;
    r.planning_s = SecondsSince(t0);
    return Try::kPlanned;
  };
  const auto& targets = world.scene.targets;
  const bool is_target = std::find(targets.begin(), targets.end(), object) != targets.end();
  std::map<const SafeRegion*, std::set<int>> taken_in;
  for (const SafeRegion* region : regions) {
    std::set<int>& taken = taken_in[region];
    for (const auto& other : world.scene.objects) {
      if (other.id == object) continue;
      const int k = SafeSlotAt(*region, other.X_WO.translation());
      // Anything standing in a slot's cell takes the slot.
      if (k >= 0 && LowestPoint(other.shape, other.X_WO) < region->X_WS.translation().z() + 0.05)
        taken.insert(k);
    }
  }
  // The last free slots of this robot's own regions that it reaches are kept for the
  // targets still on the table (a target is never set aside on the table), one more than
  // there are targets (a slot the IK reaches may still have its neighbours in the way of
  // setting down); blockers go to the table then. Counted only as far as needed (IK per
  // slot).
  std::size_t waiting = 1;
  const Table& own_table = world.scene.NearestTable(self_.X_WB.translation().head<2>());
  for (const SceneObject* on : world.OnTable()) {
    // Targets of other work cells never come here.
    const Table* under = world.scene.TableUnder(on->X_WO.translation().head<2>());
    if (under && under != &own_table) continue;
    waiting += std::find(targets.begin(), targets.end(), on->id) != targets.end();
  }
  const auto reaches = [&](const Eigen::Vector3d& spot) {
    for (const motion::Placement& p : placements(spot))
      if (pre_grasp(p).status == motion::IkStatus::kSolved) return true;
    return false;
  };
  // Only what may be set aside on the table leaves the last slots to the targets.
  const bool may_keep = may_set_aside && !is_target;
  std::size_t free_own = 0;
  for (const SafeRegion* region : regions) {
    if (!may_keep || free_own > waiting || !own(region)) continue;
    const auto slots = SafeSlots(*region);
    for (std::size_t k = 0; k < slots.size() && free_own <= waiting; ++k) {
      if (!taken_in[region].count(static_cast<int>(k)) && reaches(slots[k])) ++free_own;
    }
  }
  const bool keep_slots = may_keep && free_own <= waiting;
  for (const SafeRegion* region : regions) {
    if (keep_slots) break;
    const auto slots = SafeSlots(*region);
    std::vector<std::size_t> order(slots.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    // Farthest from the robot first: the hand comes from the robot's side, where the
    // slots are still free.
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return (slots[a] - base).norm() > (slots[b] - base).norm();
    });
    const std::set<int>& taken = taken_in[region];
    for (std::size_t k : order) {
      if (taken.count(static_cast<int>(k))) {
        ++n_taken;
        continue;
      }
      if (tried >= 30) break;
      const Try t = attempt(slots[k], "slot " + SafeSlotId(*region, k));
      if (t == Try::kPlanned) {
        r.slot = SafeSlotId(*region, k);
        return r;
      }
      if (t == Try::kUnreachable) ++n_unreachable;
    }
  }
  const std::string slots_note =
      keep_slots
          ? fmt::format(
                "the {} free slots of this robot's regions are kept for the "
                "{} targets on the table",
                free_own, waiting)
          : fmt::format("{} ({} slots taken, {} out of reach)", last, n_taken, n_unreachable);
  if (is_target || !may_set_aside) {
    r.detail = slots_note;  // a target is picked into a safe region, never set aside
    r.planning_s = SecondsSince(t0);
    return r;
  }
  // Every slot this arm reaches is taken: the object is set aside on the table, off the
  // ways to the targets, so that it blocks none of them again.
  int spots_tried = 0;
  for (const Eigen::Vector3d& spot : TableSpots(world, object, self_.X_WB.translation())) {
    if (++spots_tried > 8) break;
    if (spots_tried == 1) tried = 0;  // the table spots have a budget of their own
    if (attempt(spot, fmt::format("table spot ({:.2f}, {:.2f})", spot.x(), spot.y())) ==
        Try::kPlanned)
      return r;
  }
  r.detail = spots_tried == 0 ? slots_note + "; no free table spot off the targets' ways"
                              : slots_note + "; on the table: " + last;
  r.planning_s = SecondsSince(t0);
  return r;
}

QueryResult MotionLayer::PlanHome(const WorldSnapshot& world,
                                  const std::optional<Eigen::VectorXd>& start) {
  std::string key;
  if (start) Quantised(key, *start, 1e-5);
  key += Fingerprint(world);
  return NormalThenFine("home", key, [&] { return PlanHomeUncached(world, start); });
}

QueryResult MotionLayer::PlanHomeUncached(const WorldSnapshot& world,
                                          const std::optional<Eigen::VectorXd>& start) {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  QueryResult r;
  const auto here = world.arms.find(self_.id);
  if (!start && here == world.arms.end()) {
    r.detail = "the arm's state is unknown";
    return r;
  }
  const Eigen::VectorXd q0 = start ? *start : here->second;
  Eigen::VectorXd goal = home_;
  for (int j : m.grip) goal[j] = q0[j];
  MotionPlanner p(model_, m.Checker(*this, world, {}), options_.tool_link, options_.planner);
  ++r.plans;
  const PlanResult transit = p.Plan(PlanRequest{q0, goal, std::nullopt, options_.plan_budget});
  r.timed_out = transit.status == PlanStatus::kTimedOut;
  r.planning_s = SecondsSince(t0);
  if (transit.status != PlanStatus::kSolved) {
    r.detail = fmt::format("home: {} {}", motion::PlanStatusName(transit.status), transit.detail);
    return r;
  }
  for (int j : m.arm) r.motion.joint_names.push_back(model_->description().joints[j].name);
  m.Append(r.motion, transit.path, options_.dt, options_, &p.checker());
  r.motion.padding = options_.padding;
  r.status = QueryStatus::kPlanned;
  return r;
}

std::vector<Eigen::AlignedBox3d> MotionLayer::SweptVolume(const ArmMotion& motion, double margin,
                                                          double stretch) const {
  std::vector<Eigen::AlignedBox3d> out;
  if (motion.path.empty()) return out;
  const Eigen::VectorXd& radii = model_->MotionRadii();
  // States no farther apart than 2 cm of any point's travel; each sphere bound grows by
  // that much so that the boxes hold the arm between the states too.
  const double step = 0.02;
  std::vector<Pose> X_BL;
  Eigen::AlignedBox3d box;
  double travelled = 0;
  const auto add_state = [&](const Eigen::VectorXd& q) {
    model_->ForwardKinematics(q, X_BL);
    for (std::size_t l = 0; l < model_->links().size(); ++l) {
      for (const auto& g : model_->links()[l].collisions) {
        const Eigen::Vector3d c = self_.X_WB * (X_BL[l] * g.X_LG).translation();
        const double r = BoundingRadius(g) + margin + step;
        box.extend(c - Eigen::Vector3d::Constant(r));
        box.extend(c + Eigen::Vector3d::Constant(r));
      }
    }
    if (!motion.held.empty()) {
      const Eigen::Vector3d c = self_.X_WB * (X_BL[impl_->tool] * motion.X_TH).translation();
      const double r = motion.held_radius + margin + step;
      box.extend(c - Eigen::Vector3d::Constant(r));
      box.extend(c + Eigen::Vector3d::Constant(r));
    }
  };
  add_state(motion.path.front());
  for (std::size_t k = 1; k < motion.path.size(); ++k) {
    const Eigen::VectorXd& a = motion.path[k - 1];
    const Eigen::VectorXd& b = motion.path[k];
    const double length = radii.dot((b - a).cwiseAbs());
    const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int i = 1; i <= n; ++i) {
      add_state(a + (b - a) * (static_cast<double>(i) / n));
      travelled += length / n;
      if (travelled >= stretch) {
        out.push_back(box);
        box.setEmpty();
        travelled = 0;
        add_state(a + (b - a) * (static_cast<double>(i) / n));
      }
    }
  }
  if (!box.isEmpty()) out.push_back(box);
  return out;
}

bool MotionLayer::StillValid(const WorldSnapshot& world, const ArmMotion& motion) const {
  const Impl& m = *impl_;
  const auto here = world.arms.find(self_.id);
  if (here == world.arms.end() || motion.path.empty()) return false;
  for (int j : m.arm) {
    if (std::abs(here->second[j] - motion.path.front()[j]) > 1e-3) return false;
  }
  // Only the other arms (and what they hold) can have moved into the way: check against
  // them alone.
  WorldSnapshot arms_only = world;
  std::erase_if(arms_only.scene.objects, [&](const SceneObject& o) {
    auto it = world.status.find(o.id);
    return o.id == world.held || it == world.status.end() || it->second != ObjectStatus::kHeld;
  });
  // At the padding it was planned with: a pick planned at the fine padding passes the other
  // arms closer than the normal one would allow.
  const double padding = motion.padding > 0 ? motion.padding : options_.padding;
  auto c = m.Checker(*this, arms_only, {}, true, padding);
  // What the hand carries from the start (a place); a pick's object is in the hand only
  // for its short lift.
  if (!motion.held.empty() && motion.held_after.empty()) {
    if (const SceneObject* o = world.scene.FindObject(motion.held)) {
      c->Attach(motion.held, Shrunk(o->shape, padding), options_.tool_link, motion.X_TH,
                m.touching);
    }
  }
  for (std::size_t k = 1; k < motion.path.size(); ++k) {
    // States no farther apart than twice the padding: continuous against the other arms.
    if (!c->IsMotionValidWithin(motion.path[k - 1], motion.path[k], std::min(0.01, 2 * padding)))
      return false;
  }
  return true;
}

}  // namespace mrtmp::agents
