#pragma once

/// @file
/// The geometric side of the TMP interface (paper sec. 3.4-3.5): what the actions of a
/// hyper-arc mean for one arm. `pick` (approach the object at a side-grasp angle, or from
/// above, close, lift), `place` (carry the held object to a free slot of a safe region, set it down,
/// open, back off) and `home` become motion-planning queries against the world as the
/// agent last sensed it: every object on the table, the table and fixtures, and the other
/// arms where they are. The same queries find what blocks a grasp: the objects the arm
/// would touch at the grasp and on its approach. Nothing here knows about DDS.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mrtmp/common/robot_model.h"
#include "mrtmp/common/scene.h"
#include "mrtmp/motion/grasp.h"
#include "mrtmp/motion/ik.h"
#include "mrtmp/motion/planner.h"

namespace mrtmp::agents {

/// The world as an agent sensed it at one moment.
struct WorldSnapshot {
  /// The static scene and every object the world reported, whatever its status.
  Scene scene;
  std::map<std::string, ObjectStatus> status;
  /// Joints of every arm (its RobotModel's q order), by robot id.
  std::map<std::string, Eigen::VectorXd> arms;
  std::string held;  ///< what this agent's hand holds ("" for nothing)
  std::uint64_t world_version = 0;
  double sim_time = 0;

  /// The objects standing on the table.
  std::vector<const SceneObject*> OnTable() const;
};

/// A timed motion of one arm for the world to execute: arm joints (without the gripper)
/// and gripper steps, both timed from the start; `path` is every state planned, full q.
struct ArmMotion {
  std::vector<std::string> joint_names;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qd, qdd;  ///< knots of the shared spline (joint_spline.h)
  struct Grip {
    double t = 0;
    bool close = false;
    double width = 0;
    std::string object;
  };
  std::vector<Grip> gripper;
  std::vector<Eigen::VectorXd> path;
  std::string held;              ///< what the hand holds during (part of) the motion, if anything
  Pose X_TH = Pose::Identity();  ///< the held object in the tool frame
  double held_radius = 0;        ///< its bounding radius about its centre
  std::string held_after;        ///< what it holds at the end
  double padding = 0;            ///< m around the robot it was checked with (0: unknown)
  double duration() const { return t.empty() ? 0.0 : t.back(); }
};

struct MotionLayerOptions {
  motion::PlannerOptions planner;
  motion::GraspOptions grasp;
  int angles = 19;              ///< side-grasp angles tried in [-pi/2, pi/2]
  /// kAll: side grasps first (the paper's), then from above (top, lying); kSide: the
  /// paper's side grasps only.
  motion::GraspSet grasps = motion::GraspSet::kAll;
  int top_angles = 8;  ///< closing-axis angles tried from above an upright cylinder
  double plan_budget = 2.0;     ///< s per transit plan
  /// s per planned short move (a lift whose straight line is blocked)
  double short_plan_budget = 0.5;
  int max_transits = 3;   ///< transits planned per pick query, at most
  int ik_branches = 3;    ///< IK solutions per grasp pose, on distinct branches of the arm
  int ik_seeds = 12;      ///< seeds spread over the branches to find them (IkSolver::Solutions)
  /// IK of grasps, pre-grasps and places: in closed form where the arm has one.
  motion::IkOptions ik;
  double padding = 0.005;       ///< m around the robot in every check
  /// m around the robot for a query (pick, place, home) that finds nothing at `padding`:
  /// the fingers between neighbours a few millimetres apart; GraspBlockers judges at it.
  /// At least half the planner's check resolution, so that motions stay collision-free
  /// between the checked states. 0: no second try.
  double fine_padding = 0.003;
  /// Which checker answers every geometric query (IK acceptance, grasp blockers,
  /// straight lines, plans): "fcl", the exact primitives, or "spheres", the SIMD sphere
  /// checker (motion/sphere_checker.h). The spheres reach up to `sphere_overshoot` beyond
  /// the primitives, so they are padded by that much less: the clearance they demand lies
  /// between padding - overshoot and padding, which keeps motions continuous as long as
  /// fine_padding - sphere_overshoot is at least half the planner's check resolution.
  std::string checker = "fcl";
  double sphere_overshoot = 0.002;  ///< m
  /// rad each corner of a planned path may be rounded by, so that the arm passes through
  /// its waypoints instead of stopping at each (motion::TimeParameterizeAlongPath); the
  /// rounded motion is re-checked, and where it is not free the arm stops at the
  /// waypoints. 0: always stop.
  double corner_deviation = 0.05;
  double velocity_scale = 0.5;  ///< share of the joint velocity limits executed
  double acceleration_scale = 0.3;
  double settle = 0.3;  ///< s the arm rests after each gripper step
  double dt = 0.02;     ///< s between trajectory samples
  /// The tool frame and the palm link; empty: the robot YAML's (RobotConfig).
  std::string tool_link;
  std::string hand_link;
};

/// The limits of an arm's joints that URDF cannot carry, per entry of q (the robot YAML,
/// RobotConfig::limits).
struct ArmDynamics {
  Eigen::VectorXd max_acceleration;
  /// Empty: jerk is not bounded; an infinite entry: that joint's is not. Scaled with the
  /// accelerations (MotionLayerOptions::acceleration_scale).
  Eigen::VectorXd max_jerk;
};

/// Why a geometric query has no motion.
enum class QueryStatus {
  kPlanned,
  kBlocked,     ///< objects are in the way of every grasp (see `blockers`)
  kInfeasible,  ///< no motion, for another reason (see `detail`)
};
const char* QueryStatusName(QueryStatus status);

struct QueryResult {
  QueryStatus status = QueryStatus::kInfeasible;
  ArmMotion motion;
  std::vector<std::string> blockers;  ///< kBlocked: the objects in the way, nearest the robot first
  std::string detail;
  double angle = 0;              ///< the grasp angle used (pick)
  motion::GraspFamily family = motion::GraspFamily::kSide;  ///< the grasp used (pick)
  std::string slot;              ///< the slot used (place)
  Pose X_TO = Pose::Identity();  ///< pick: the object in the tool frame once grasped
  int plans = 0;                 ///< motion-planning queries made (transits and straight lines)
  double planning_s = 0;
  /// Answered from the query cache: the same query against the same world was planned
  /// before (plans and planning_s are then 0).
  bool cached = false;
  /// A plan of it ran out of its time budget: a failure then is not cached.
  bool timed_out = false;
};

/// What stands in the way of grasping an object (MotionLayer::GraspBlockers).
struct GraspObstruction {
  /// Objects on the table whose removal frees a grasp, those of the smallest sets
  /// first, then nearest the robot. Empty when some grasp is free, or none is reachable.
  std::vector<std::string> movable;
  /// Objects that may not be moved (in a safe region, held, fallen) touched on a
  /// branch the arm reaches, each as "id (status)", sorted.
  std::vector<std::string> unmovable;
};

/// One arm's geometric queries. Not thread-safe (planners are not).
///
/// A query that finds nothing at `padding` is asked again at `fine_padding`.
///
/// Queries are deterministic (seeded IK and planners, made anew per query) up to the
/// planners' time budgets. So an identical query against an unchanged world (object
/// poses rounded to 0.1 mm and 1e-4, statuses, every arm's joints rounded to 1e-5 rad,
/// what the hand holds) is answered from a cache instead of being planned again, except
/// a failure in which a plan ran out of time: a task planner that asks again in a new
/// graph gets the same answer at no cost.
class MotionLayer {
 public:
  /// The arm `self` of the scene; the other arms of a snapshot are avoided as `model`s
  /// too.
  MotionLayer(std::shared_ptr<const RobotModel> model, const SceneRobot& self,
              const ArmDynamics& limits, MotionLayerOptions options = {});
  ~MotionLayer();

  /// Approach, close on and lift `object` from the arm's current state.
  QueryResult PlanPick(const WorldSnapshot& world, const std::string& object);
  /// Carry the held `object` (grasped as X_TO) to a free slot of this robot's safe region
  /// (the nearest region, then the others), set it down, open, back off. Starts from the
  /// arm's current state, or from `start` when given. When the slots this arm reaches are
  /// taken, or only as many are left as targets this robot may deliver (those within its
  /// reach sphere, RobotModel::Reach) still wait on the table (plus one), an
  /// object that is no target is set aside on a free table spot off this arm's way to
  /// every target instead, if `may_set_aside`.
  QueryResult PlanPlace(const WorldSnapshot& world, const std::string& object, const Pose& X_TO,
                        const std::optional<Eigen::VectorXd>& start = std::nullopt,
                        bool may_set_aside = true);
  /// Back to the initial joints.
  QueryResult PlanHome(const WorldSnapshot& world,
                       const std::optional<Eigen::VectorXd>& start = std::nullopt);

  /// What stands in the way of grasping `object`: for each grasp (every family the
  /// options allow) whose grasp and pre-grasp the arm reaches ignoring the objects, on up
  /// to `ik_branches` branches, the objects the arm touches there and between them (and,
  /// where that touches nothing, along the straight approach, which must be free of the
  /// arm itself and the statics); the smallest set over the branches. Judged at the fine
  /// padding. Every such object, those of the smallest sets first, then nearest the
  /// robot (`movable`): empty when some grasp is free, or none is reachable. A branch
  /// that touches an object no one may move (in a safe region, held, fallen) is of no
  /// use whatever moves; those objects go to `unmovable`, so that a grasp the arm reaches
  /// and only they block is named as such.
  GraspObstruction GraspBlockers(const WorldSnapshot& world, const std::string& object);

  /// Axis-aligned boxes (W) that together hold everything the arm (and what it holds)
  /// sweeps through during `motion`, grown by `margin`: one box per stretch of about
  /// `stretch` metres of the arm's travel. The reservation other arms keep out of.
  std::vector<Eigen::AlignedBox3d> SweptVolume(const ArmMotion& motion, double margin,
                                               double stretch = 0.1) const;

  /// True when `motion` is still free of collision with the other arms as `world` has
  /// them, and starts where this arm is now.
  bool StillValid(const WorldSnapshot& world, const ArmMotion& motion) const;

  /// Queries answered from the cache since the layer was made.
  int cache_hits() const { return cache_hits_; }

  /// The other robots' models, by robot id: their arms are obstacles of their own shape.
  /// A robot the scene gives this robot's description is of this robot's model; one of
  /// another description without a model makes a query throw ConfigError naming it.
  void SetArmModels(std::map<std::string, std::shared_ptr<const RobotModel>> models);

  const SceneRobot& self() const { return self_; }
  const RobotModel& model() const { return *model_; }
  const MotionLayerOptions& options() const { return options_; }
  /// Initial joints of the arm.
  const Eigen::VectorXd& home() const { return home_; }

  /// The grasps of `o` in the order they are tried: side angles, both hand orientations,
  /// then from above unless options say side only; of the families the hand supports
  /// (its robot YAML), within its opening. With why none, when none.
  struct GraspList {
    std::vector<motion::Grasp> grasps;
    std::string why_none;  ///< the last family's reason for giving no grasp
  };
  GraspList Grasps(const SceneObject& o) const;

 private:
  QueryResult PlanPickUncached(const WorldSnapshot& world, const std::string& object);
  QueryResult PlanPlaceUncached(const WorldSnapshot& world, const std::string& object,
                                const Pose& X_TO, const std::optional<Eigen::VectorXd>& start,
                                bool may_set_aside);
  QueryResult PlanHomeUncached(const WorldSnapshot& world,
                               const std::optional<Eigen::VectorXd>& start);
  GraspObstruction GraspBlockersUncached(const WorldSnapshot& world, const std::string& object);
  // `plan` at the normal padding, and where that finds nothing at the fine one; each
  // answer cached under `kind`, the padding and `key`.
  QueryResult NormalThenFine(const std::string& kind, const std::string& key,
                             const std::function<QueryResult()>& plan);
  // The cached answer of `key`, or plans it with `plan` and keeps it.
  QueryResult Cached(const std::string& key, const std::function<QueryResult()>& plan);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::map<std::string, QueryResult> cache_;
  std::map<std::string, GraspObstruction> blockers_cache_;
  int cache_hits_ = 0;
  std::shared_ptr<const RobotModel> model_;
  SceneRobot self_;
  Eigen::VectorXd home_;
  MotionLayerOptions options_;
};

}  // namespace mrtmp::agents
