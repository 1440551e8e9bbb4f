#pragma once

/// @file
/// The fast collision checker: the robot's spheres (sphere_model.h) against the scene's
/// boxes and cylinders, held objects' spheres, other arms' spheres and the robot's own
/// spheres (minus the allowed pairs), with forward kinematics of 8 (AVX2) or 16
/// (AVX-512) states at once in SIMD lanes of float, as VAMP does; a portable path where
/// the CPU has neither, chosen at run time. A motion is checked as a "rake": the lanes
/// hold states spread over the whole segment, so a collision anywhere on it shows early.
///
/// Conservative: what it reports free is free for the exact geometry (FclChecker without
/// padding), and it reports contact only within the spheres' overshoot (worst_overshoot())
/// of the geometry, plus `padding`; with `exact_near_contact` (the default) not even
/// there: FclChecker decides the states within the overshoot of contact. Float rounding
/// is covered by 10 um added to every robot sphere (and taken off the shrunk ones).
///
/// Thread safety: as every CollisionChecker (one thread per checker; Clone() for more).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/sphere_model.h"

namespace mrtmp::motion {

/// The instruction sets the kernels are built for.
enum class SimdIsa { kPortable, kAvx2, kAvx512 };
const char* SimdIsaName(SimdIsa isa);
/// The widest this CPU runs (and this build has), or the one MRTMP_SIMD names
/// (portable, avx2, avx512) when it is set and runs here.
SimdIsa DefaultSimdIsa();
/// Whether this CPU and build run `isa`.
bool SimdIsaAvailable(SimdIsa isa);
/// States per batch for `isa`.
int SimdLanes(SimdIsa isa);

struct SphereCheckerOptions {
  /// m added to every robot and held sphere (as FclCheckerOptions::padding).
  double padding = 0.0;
  bool self_collision = true;
  /// m the spheres may reach beyond the geometry they cover (robot and held objects).
  double max_overshoot = 0.005;
  /// Defaults to DefaultSimdIsa().
  std::optional<SimdIsa> isa;
  /// Where the spheres touch something but the spheres shrunk by their overshoot do not
  /// (the band within the overshoot of contact), FclChecker decides, at the same padding
  /// and allowed pairs. The answers are then FclChecker's; the spheres only make the
  /// free and the deep states fast. Off: contact within the overshoot is reported.
  bool exact_near_contact = true;
  /// m: a motion is first checked at states k times farther apart than asked, with every
  /// robot and held sphere grown by this much, k as large as keeps each state of the
  /// walk asked for within this distance of the nearest of them (no point moves farther:
  /// the motion radii). Where that one is free, so is the state; only the states nearest
  /// a screened state that touches are walked as asked. The answers are the walk's, at
  /// about a k-th of the checks where the motion is free. It pays on fine walks (a few
  /// mm: the planner's re-check; of 2 to 16 mm, 4 to 6 mm were the quickest on 280
  /// MotionBenchMaker problems); 0: off. With the limits unchecked, a prismatic joint
  /// beyond its limits' travel widens the motion bound (RobotModel::MotionRadii).
  double screen = 0.004;
};

class SphereChecker : public WorldChecker {
 public:
  /// As FclChecker's: the robot based at X_WB among `obstacles`; `allowed` defaults to
  /// AllowedCollisions::Default(*model, padding). The sphere model is made here, or
  /// shared when given (it must be `model`'s at options.max_overshoot).
  SphereChecker(std::shared_ptr<const RobotModel> model, const Pose& X_WB,
                std::vector<Obstacle> obstacles, SphereCheckerOptions options = {},
                const AllowedCollisions* allowed = nullptr,
                std::shared_ptr<const SphereModel> spheres = nullptr);
  ~SphereChecker() override;
  SphereChecker(const SphereChecker& other);
  SphereChecker& operator=(const SphereChecker&) = delete;

  int num_q() const override;
  bool IsStateValid(const Eigen::VectorXd& q) const override;
  /// The rake: states at most max_step apart, a batch of lanes spread over the segment,
  /// screened first (SphereCheckerOptions::screen).
  bool IsMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                     double max_step) const override;
  /// The pairs whose spheres touch (robot link or held object, and obstacle or link); with
  /// `exact_near_contact`, FclChecker's pairs wherever the spheres touch anything.
  std::vector<CollisionPair> Collisions(const Eigen::VectorXd& q) const override;
  Eigen::VectorXd MotionRadii() const override;
  std::unique_ptr<CollisionChecker> Clone() const override;

  /// Validity of many states, a batch of lanes at a time: valid[i] for states[i].
  void AreStatesValid(const std::vector<Eigen::VectorXd>& states, std::vector<char>& valid) const;

  /// As FclChecker's.
  void Attach(const std::string& id, const Shape& shape, const std::string& link,
              const Pose& X_LO, const std::vector<std::string>& touching) override;
  void Detach(const std::string& id) override;
  /// Another arm frozen at q, as its spheres (at this checker's overshoot; this robot's
  /// own sphere model when `model` is this checker's), named "<name>/<link>".
  void AddRobotObstacle(const std::string& name, const RobotModel& model, const Pose& X_WB,
                        const Eigen::VectorXd& q) override;
  void SetObstacles(std::vector<Obstacle> obstacles) override;
  void set_check_limits(bool check) override;
  std::unique_ptr<WorldChecker> CloneWorld() const override {
    return std::make_unique<SphereChecker>(*this);
  }

  const SphereModel& spheres() const { return *spheres_; }
  /// The largest overshoot of any robot or held sphere (m), float margin included.
  double worst_overshoot() const;
  SimdIsa isa() const { return isa_; }
  const AllowedCollisions& allowed() const { return allowed_; }

 private:
  std::vector<CollisionPair> SpherePairs(const Eigen::VectorXd& q) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::shared_ptr<const RobotModel> model_;
  std::shared_ptr<const SphereModel> spheres_;
  AllowedCollisions allowed_;
  SimdIsa isa_;
  bool check_limits_ = true;
};

}  // namespace mrtmp::motion
