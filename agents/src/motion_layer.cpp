#include "mrtmp/agents/motion_layer.h"

#include "motion_layer_internal.h"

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

namespace internal {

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

Shape TrimmedBelow(const Shape& s, const Pose& X_WO, double padding, double sink, Pose* X_OS) {
  // ShrunkVertically's cut halved and taken from below only: the bottom rises as much as
  // there, the top stays where it is.
  const Shape out = ShrunkVertically(s, X_WO, (padding - 0.003) / 2, std::max(0.0, sink) / 2);
  const double rise = HighestPoint(s, X_WO) - HighestPoint(out, X_WO);
  *X_OS = Pose::Identity();
  X_OS->translation() = X_WO.rotation().transpose() * Eigen::Vector3d(0, 0, rise);
  return out;
}

double ShapeRadius(const Shape& s) {
  return s.kind == Shape::Kind::kBox ? s.box_size.norm() / 2 : std::hypot(s.radius, s.length / 2);
}




double FootprintRadius(const Shape& s) {
  return s.kind == Shape::Kind::kBox ? std::hypot(s.box_size.x(), s.box_size.y()) / 2 : s.radius;
}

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

Eigen::VectorXd WithJointsOf(const Eigen::VectorXd& arm, const Eigen::VectorXd& rest,
                             const std::vector<int>& joints) {
  Eigen::VectorXd q = rest;
  for (int j : joints) {
    if (j < arm.size() && j < rest.size()) q[j] = arm[j];
  }
  return q;
}

}  // namespace internal

MotionLayer::GraspList MotionLayer::Grasps(const SceneObject& o) const {
  GraspList list;
  std::vector<motion::Grasp>& out = list.grasps;
  // Side grasps (the paper's), angles nearest straight-on first: they keep the arm in
  // front of the robot.
  std::vector<double> angles = motion::GraspAngles(options_.angles);
  std::stable_sort(angles.begin(), angles.end(),
                   [](double a, double b) { return std::abs(a) < std::abs(b); });
  for (double angle : angles) {
    for (bool flipped : {false, true}) {
      const auto g = motion::MakeSideGrasp(o, self_.X_WB, angle, flipped, options_.grasp);
      if (!g) {
        list.why_none = g.error();
        break;
      }
      out.push_back(*g);
    }
  }
  if (options_.grasps != motion::GraspSet::kSide) {
    // From above: an upright object's top, or one lying on its side.
    for (double angle :
         motion::TopGraspAngles(o, self_.X_WB, options_.top_angles, options_.grasp)) {
      const auto g = motion::MakeTopGrasp(o, self_.X_WB, angle, options_.grasp);
      if (!g) {
        if (out.empty()) list.why_none = g.error();
        continue;
      }
      out.push_back(*g);
    }
  }
  // Only the families the hand supports (its robot YAML).
  const auto& families = impl_->families;
  const std::size_t made = out.size();
  out.erase(std::remove_if(out.begin(), out.end(),
                           [&](const motion::Grasp& g) {
                             return std::find(families.begin(), families.end(), g.family) ==
                                    families.end();
                           }),
            out.end());
  if (out.empty() && made > 0) list.why_none = "no grasp of a family this hand supports";
  return list;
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
  // The tool frame, the palm, the opening and the grasp families: the robot YAML's, unless
  // the options name their own.
  const RobotConfig& config = model_->description().Config();
  if (options_.tool_link.empty()) options_.tool_link = config.tool_frame;
  if (options_.hand_link.empty()) options_.hand_link = config.hand_link;
  options_.grasp.max_opening = std::min(options_.grasp.max_opening, config.open_width);
  for (const auto& f : config.grasp_families) m.families.push_back(motion::ParseGraspFamily(f));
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

void MotionLayer::SetArmModels(std::map<std::string, std::shared_ptr<const RobotModel>> models) {
  impl_->arm_models = std::move(models);
}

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

GraspObstruction MotionLayer::GraspBlockers(const WorldSnapshot& world,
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

GraspObstruction MotionLayer::GraspBlockersUncached(const WorldSnapshot& world,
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
  std::set<std::string> unmovable;
  bool free = false;
  std::optional<MotionPlanner> line;  // straight approaches against the statics
  // One hand orientation per side angle is enough to know what is in the way there: the
  // turned-over hand is looked at only where the other one reaches nothing.
  std::set<double> side_reached;
  const GraspList grasps = Grasps(*o);
  for (const motion::Grasp& grasp : grasps.grasps) {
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
    ik.ForEachSolution(X_BW * g->X_WG, q0, options_.ik_seeds, accept, 0.3, options_.ik,
                       [&](const Eigen::VectorXd& at) {
      if (++branches > options_.ik_branches) return false;
      const auto pre = ik.Solve(X_BW * g->X_WPre, at, options_.ik, accept);
      if (pre.status != motion::IkStatus::kSolved) return true;
      std::set<std::string> touched;
      std::set<std::string> fixed;  // objects touched that no one may move
      const auto touches = [&](const Eigen::VectorXd& q) {
        for (const auto& c : all->Collisions(q)) {
          for (const std::string* id : {&c.a, &c.b}) {
            if (movable(*id)) {
              touched.insert(*id);
            } else if (world.scene.FindObject(*id)) {
              fixed.insert(*id);
            }
          }
        }
      };
      const auto blocked_for_good = [&] {
        for (const auto& id : fixed) {
          auto it = world.status.find(id);
          unmovable.insert(fmt::format(
              "{} ({})", id, it == world.status.end() ? "?" : ObjectStatusName(it->second)));
        }
        return !fixed.empty();
      };
      for (int k = 0; k <= 4; ++k) touches(pre.q + (at - pre.q) * (k / 4.0));
      if (blocked_for_good()) {
        spdlog::debug("blockers of {}, {} grasp at {:.2f} rad: a branch touches [{}], which "
                      "may not be moved", object, motion::GraspFamilyName(g->family), angle,
                      fmt::join(fixed, ", "));
        return true;
      }
      if (touched.empty()) {
        // Free at those states: the approach as a pick makes it, a straight line, must be
        // free too. Blocked by the arm itself or the statics, this branch is of no use;
        // what it touches along the line is in the way.
        if (!line) line.emplace(model_, statics->Clone(), options_.tool_link, options_.planner);
        const PlanResult approach = line->PlanLinear(pre.q, X_BW * g->X_WG);
        if (approach.status != PlanStatus::kSolved) return true;
        for (const auto& q : approach.path) touches(q);
        if (blocked_for_good()) return true;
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
  GraspObstruction result;
  result.unmovable.assign(unmovable.begin(), unmovable.end());
  if (free) return result;
  std::vector<std::string>& out = result.movable;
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
  return result;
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
