// The Simbody arm built from the URDF is where the robot model's kinematics puts it.
#include "../src/physics.h"

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::world::internal {
namespace {

class FixedDrive : public ArmDrive {
 public:
  explicit FixedDrive(Eigen::VectorXd q) : q_(std::move(q)) {}
  double Joint(int index, double, int derivative) const override {
    return derivative ? 0.0 : q_[index];
  }

 private:
  Eigen::VectorXd q_;
};

// A system with the whole arm built and one free body far from it.
void BuildWithABodyFarAway(Physics& physics, const RobotModel& model) {
  static const BodyContactGeometry geometry{{{Eigen::Vector3d::Zero(), 0.03}}, false, {}};
  FreeBody body;
  body.mass = 0.2;
  body.geometry = &geometry;
  body.X_WO = MakePose({3, 3, 0.78}, 0, 0, 0);
  physics.Rebuild({body}, 0.0, {std::vector<bool>(model.links().size(), true)});
}

TEST(PhysicsTest, SimbodyArmMatchesTheRobotModel) {
  const RobotModel model(LoadRobotDescription((DataDir() / "robots" / "panda.urdf").string()));
  const auto spheres = LinkSpheres(model);
  const Pose X_WB = MakePose({0.55, 0.1, 0.75}, 0, 0, 2.5);
  SeededRandom rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(model.num_q());
    for (int j = 0; j < q.size(); ++j) q[j] = rng.Uniform(model.lower()[j], model.upper()[j]);
    const FixedDrive drive(q);
    Physics physics({}, 0.75, {{&model, X_WB, &drive, &spheres}});
    BuildWithABodyFarAway(physics, model);
    std::vector<Pose> X_BL;
    model.ForwardKinematics(q, X_BL);
    for (std::size_t l = 0; l < X_BL.size(); ++l) {
      const Pose expected = X_WB * X_BL[l];
      const Pose got = physics.LinkPose(0, static_cast<int>(l));
      EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-9) << model.links()[l].name;
      EXPECT_LT((got.linear() - expected.linear()).norm(), 1e-9) << model.links()[l].name;
    }
  }
}

TEST(PhysicsTest, ContactSpheresLieInsideTheirShapes) {
  const Eigen::Vector3d size(0.055, 0.055, 0.12);
  for (const auto& s : SpheresInBox(size, Pose::Identity())) {
    EXPECT_LE((s.p.cwiseAbs() + Eigen::Vector3d::Constant(s.radius) - size / 2).maxCoeff(), 1e-12);
  }
  for (const auto& s : SpheresInCylinder(0.03, 0.12, Pose::Identity(), false)) {
    EXPECT_LE(std::abs(s.p.z()) + s.radius, 0.06 + 1e-12);
    EXPECT_LE(s.radius, 0.03);
  }
  // A disc: rings of spheres out to its rim, still inside.
  const auto disc = SpheresInCylinder(0.05, 0.02, Pose::Identity(), false);
  double reach = 0;
  for (const auto& s : disc) {
    EXPECT_LE(s.p.head<2>().norm() + s.radius, 0.05 + 1e-12);
    EXPECT_LE(std::abs(s.p.z()) + s.radius, 0.01 + 1e-12);
    reach = std::max(reach, s.p.head<2>().norm() + s.radius);
  }
  EXPECT_GT(reach, 0.049) << "the spheres reach the rim";
  const auto capsule = SpheresInCylinder(0.06, 0.28, Pose::Identity(), true);
  EXPECT_NEAR(capsule.front().p.z(), -0.14, 1e-12) << "a capsule's spheres run to its ends";
  EXPECT_NEAR(capsule.back().p.z(), 0.14, 1e-12);
}

}  // namespace
}  // namespace mrtmp::world::internal

namespace mrtmp::world::internal {
namespace {

class SineDrive : public ArmDrive {
 public:
  double Joint(int index, double t, int derivative) const override {
    const double a = 0.5, w = 2.0 + index;
    if (index >= 7) return derivative ? 0.0 : 0.02;
    switch (derivative) {
      case 0:
        return a * std::sin(w * t);
      case 1:
        return a * w * std::cos(w * t);
      default:
        return -a * w * w * std::sin(w * t);
    }
  }
};

// A moving arm steps without trouble, and its links are where the kinematics say.
TEST(PhysicsTest, PrescribedArmMovesWithTheDrive) {
  const RobotModel model(LoadRobotDescription((DataDir() / "robots" / "panda.urdf").string()));
  const auto spheres = LinkSpheres(model);
  const Pose X_WB = MakePose({0, 0, 0.75}, 0, 0, 0.3);
  const SineDrive drive;
  Physics physics({}, 0.75, {{&model, X_WB, &drive, &spheres}});
  BuildWithABodyFarAway(physics, model);
  for (int k = 1; k <= 50; ++k) {
    ASSERT_NO_THROW(physics.StepTo(0.02 * k)) << "t = " << 0.02 * k;
  }
  Eigen::VectorXd q(model.num_q());
  for (int j = 0; j < q.size(); ++j) q[j] = drive.Joint(j, 1.0, 0);
  const int hand = model.LinkIndex("panda_hand");
  const Pose expected = X_WB * model.LinkPose(q, hand);
  EXPECT_LT((physics.LinkPose(0, hand).translation() - expected.translation()).norm(), 1e-9);
}

}  // namespace
}  // namespace mrtmp::world::internal
