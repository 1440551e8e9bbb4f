#pragma once

// Internal to mrtmp::world: the Simbody part of the simulation behind an interface that
// names no Simbody type. Simbody 3.7's headers do not compile as C++20, so physics.cpp is
// built as C++17 on its own and this header must stay valid C++17.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mrtmp/common/geometry.h"
#include "mrtmp/common/robot_model.h"

namespace mrtmp::world::internal {

/// The joints of one arm as functions of simulated time (prescribed motion). Simbody
/// calls it while it realizes a state, from the thread that steps the simulation.
class ArmDrive {
 public:
  virtual ~ArmDrive() = default;
  /// Entry `index` of the arm's joint vector at time t (derivative 0), its velocity (1)
  /// or its acceleration (2).
  virtual double Joint(int index, double t, int derivative) const = 0;
};

struct ContactSphere {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< centre in the body frame
  double radius = 0;
};

/// Contact geometry of one rigid body in its frame. Simbody 3.7 has no contact tracker
/// for box-box, box-sphere or anything with a cylinder (such pairs are silently ignored),
/// so every body touches other bodies through spheres that lie inside its exact shape,
/// and the table through a brick.
struct BodyContactGeometry {
  std::vector<ContactSphere> spheres;
  bool has_brick = false;
  Eigen::Vector3d brick_half = Eigen::Vector3d::Zero();
};

/// Spheres inside a box (full sides `size`), spaced so that their envelope stays within
/// a few percent of the smallest half side of the box surface.
std::vector<ContactSphere> SpheresInBox(const Eigen::Vector3d& size, const Pose& X_BG);
/// Spheres along a cylinder's axis (z of X_BG). With `capped`, the spheres run to the
/// cylinder's ends (the cylinder is the body of a capsule); otherwise they stay inside.
std::vector<ContactSphere> SpheresInCylinder(double radius, double length, const Pose& X_BG,
                                             bool capped);
/// The contact spheres of every link of a robot, in the link frames.
std::vector<std::vector<ContactSphere>> LinkSpheres(const RobotModel& model);

struct PhysicsArm {
  const RobotModel* model = nullptr;
  Pose X_WB = Pose::Identity();
  const ArmDrive* drive = nullptr;
  const std::vector<std::vector<ContactSphere>>* link_spheres = nullptr;
};

/// A body that moves under gravity and contact. Held bodies are welded to an arm's link.
struct FreeBody {
  double mass = 0;
  Eigen::Vector3d inertia = Eigen::Vector3d::Ones();  ///< central principal moments, body frame
  const BodyContactGeometry* geometry = nullptr;
  Pose X_WO = Pose::Identity();
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();  ///< angular velocity
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  ///< velocity of the body origin
  int held_arm = -1;                              ///< index into the arms, or -1
  int held_link = -1;
  Pose X_LO = Pose::Identity();  ///< the weld: the body in the link's frame
};

struct PhysicsOptions {
  double stiffness = 1e5;        ///< spheres (objects and arms): Hertz modulus (Pa)
  double table_stiffness = 1e4;  ///< bricks on the table: N/m per corner
  double dissipation = 0.9;
  double static_friction = 0.8;
  double dynamic_friction = 0.7;
  double viscous_friction = 0.5;
  double transition_velocity = 0.1;  ///< m/s; larger makes friction near rest less stiff
  double accuracy = 1e-4;            ///< Runge-Kutta-Merson relative accuracy
  double gravity = 9.81;
};

/// A Simbody multibody system: a half-space table at height `table_z`, the arms as chains
/// of prescribed mobilizers built from their RobotModel, and the free bodies. Not
/// thread-safe.
class Physics {
 public:
  Physics(const PhysicsOptions& options, double table_z, std::vector<PhysicsArm> arms);
  ~Physics();
  Physics(const Physics&) = delete;
  Physics& operator=(const Physics&) = delete;

  /// Builds a new system with these free bodies at time t (bodies that go to sleep or
  /// wake up change the system's topology). `link_contact[a][l]`: whether link l of arm a
  /// carries its contact spheres (far from every free body it needs none, and Simbody's
  /// broad phase costs grow with the number of surfaces close together).
  void Rebuild(const std::vector<FreeBody>& bodies, double t,
               const std::vector<std::vector<bool>>& link_contact);
  /// Integrates to time t > time(). Throws std::runtime_error when the integrator fails.
  void StepTo(double t);
  /// Tells the integrator that an arm's drive changed its future.
  void DriveChanged();
  double time() const;
  /// Poses and velocities of the free bodies, in the order given to Rebuild.
  void Read(std::vector<FreeBody>& bodies) const;
  /// The pose of link l of arm a as Simbody has it now (the arm must have been built).
  Pose LinkPose(int arm, int link) const;
  /// Integration steps taken, and realizations of a state, since construction.
  long steps() const;
  long realizations() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrtmp::world::internal
