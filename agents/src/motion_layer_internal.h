#pragma once

// Private to the motion layer: its Impl and the helpers its queries share
// (motion_layer.cpp; the pick query in motion_layer_pick.cpp, the place query in
// motion_layer_place.cpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "mrtmp/agents/motion_layer.h"
#include "mrtmp/common/clock.h"
#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/sphere_checker.h"
#include "mrtmp/motion/trajectory.h"

namespace mrtmp::agents {
namespace internal {

using motion::FclChecker;
using motion::WorldChecker;
using motion::MotionPlanner;
using motion::PlanRequest;
using motion::PlanResult;
using motion::PlanStatus;

// m of a planned approach that go straight in at its end.
inline constexpr double kFinalApproach = 0.06;

// Turns of the approach from the radial tried when setting an object down (rad).
inline constexpr double kPlaceTurns[] = {0.0, 0.6, -0.6, 1.1, -1.1};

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

// A held object slightly shorter than it is (by the padding and 3 mm at each end): it
// stands on the table when grasped and on the safe region when released, contacts the
// world does not count.
Shape Shrunk(const Shape& s, double padding);

// The same for an object that may lie: its vertical extent shrinks, whichever of its
// dimensions that is (a lying cylinder's radius, the box side that is up).
// `sink`: m it stands in the support as sensed (the world's contact model rests a lying
// cylinder on its rims), taken off too.
Shape ShrunkVertically(const Shape& s, const Pose& X_WO, double padding, double sink);

// The same rise of the bottom with the top kept: what a held object's motion other than
// straight up must keep clear of (a shelf above it). X_OS: the shape's pose in the object
// frame.
Shape TrimmedBelow(const Shape& s, const Pose& X_WO, double padding, double sink, Pose* X_OS);

double ShapeRadius(const Shape& s);

// Radius of a standing object's footprint about its axis.
double FootprintRadius(const Shape& s);

// Where `object` may be set aside on the table when no safe-region slot is left: in the
// reach band of the arm at `base`, with room for the fingers between it and every other
// object, and off every arm's way to every target still on the table: the disc about the
// target where the hand closes, and the corridor from there to that arm's base that the
// forearm sweeps. Farthest from every way first. (The wedges of obstacle selection, paper sec.
// 3.1, up to 120 degrees wide, leave no room at all on a cluttered table.)
std::vector<Eigen::Vector3d> TableSpots(const WorldSnapshot& world, const std::string& object,
                                        const Eigen::Vector3d& base);

// The entries `joints` of `arm`, the others (the gripper) of `rest`: a seed from the home
// pose that keeps the hand as it is.
Eigen::VectorXd WithJointsOf(const Eigen::VectorXd& arm, const Eigen::VectorXd& rest,
                             const std::vector<int>& joints);

}  // namespace internal

using namespace internal;  // NOLINT: a private header of three files

struct MotionLayer::Impl {
  std::vector<int> arm;   // entries of q that are arm joints
  std::vector<int> grip;  // prismatic entries (the gripper)
  double width_per_q = 0;
  Eigen::VectorXd vmax, amax, jmax;  // jmax empty: jerk not bounded
  Eigen::VectorXd lower, upper;  // joint limits
  std::vector<std::string> touching;  // links that may touch a held object
  int tool = -1;
  std::vector<motion::GraspFamily> families;  // the hand's (its robot YAML)
  std::map<std::string, std::shared_ptr<const RobotModel>> arm_models;  // by robot id

  // Another robot's model: this robot's own when the scene gives it the same description
  // (the checkers then share what they derive from it, such as the sphere model), else
  // the one set; null when neither.
  const RobotModel* ArmModel(const MotionLayer& m, const SceneRobot& r) const {
    if (r.description == m.self_.description) return m.model_.get();
    if (auto it = arm_models.find(r.id); it != arm_models.end()) return it->second.get();
    return nullptr;
  }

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
      const RobotModel* model = ArmModel(m, r);
      if (!model)
        throw ConfigError(r.description, "robots", r.id,
                          "no model of this arm to keep clear of (MotionLayer::SetArmModels)");
      auto it = w.arms.find(r.id);
      if (it != w.arms.end() && it->second.size() == model->num_q()) {
        c->AddRobotObstacle(r.id, *model, r.X_WB, it->second);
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

}  // namespace mrtmp::agents
