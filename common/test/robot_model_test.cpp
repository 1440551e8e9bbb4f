#include "mrtmp/common/robot_model.h"

#include <gtest/gtest.h>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp {
namespace {

RobotModel Panda() {
  return RobotModel(LoadRobotDescription(ResolveDataUri("mrtmp://robots/panda.urdf", {}).string()));
}

Eigen::VectorXd Q(std::initializer_list<double> values) {
  Eigen::VectorXd q(values.size());
  int i = 0;
  for (double v : values) q[i++] = v;
  return q;
}

TEST(RobotModelTest, PandaTree) {
  const RobotModel panda = Panda();
  EXPECT_EQ(panda.num_q(), 8);
  EXPECT_EQ(panda.links().size(), 13u);
  EXPECT_EQ(panda.links()[0].name, "panda_link0");
  const int tcp = panda.LinkIndex("panda_hand_tcp");
  ASSERT_GE(tcp, 0);
  EXPECT_EQ(panda.links()[panda.links()[tcp].parent].name, "panda_hand");
  // Capsules are a cylinder and two spheres; fingers are boxes.
  EXPECT_EQ(panda.links()[panda.LinkIndex("panda_link1")].collisions.size(), 3u);
  EXPECT_EQ(panda.links()[panda.LinkIndex("panda_leftfinger")].collisions[0].kind,
            LinkGeometry::Kind::kBox);
  EXPECT_EQ(panda.LinkIndex("nope"), -1);
  // Parents come before children.
  for (std::size_t i = 1; i < panda.links().size(); ++i)
    EXPECT_LT(panda.links()[i].parent, static_cast<int>(i));
}

// Check values of panda-facts.md (Franka's published kinematics).
TEST(RobotModelTest, ForwardKinematicsMatchesThePublishedValues) {
  const RobotModel panda = Panda();
  const int flange = panda.LinkIndex("panda_link8");
  const int tcp = panda.LinkIndex("panda_hand_tcp");
  const Pose zero = panda.LinkPose(Q({0, 0, 0, 0, 0, 0, 0, 0}), flange);
  EXPECT_TRUE(zero.translation().isApprox(Eigen::Vector3d(0.088, 0, 0.926), 1e-9))
      << zero.translation().transpose();

  const Eigen::VectorXd ready = Q({0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4, 0.04});
  const Pose X_flange = panda.LinkPose(ready, flange);
  const Pose X_tcp = panda.LinkPose(ready, tcp);
  EXPECT_NEAR((X_flange.translation() - Eigen::Vector3d(0.3069, 0, 0.5903)).norm(), 0, 1e-4);
  EXPECT_NEAR((X_tcp.translation() - Eigen::Vector3d(0.3069, 0, 0.4869)).norm(), 0, 1e-4);
  EXPECT_NEAR(X_tcp.rotation().col(2).dot(Eigen::Vector3d(0, 0, -1)), 1.0, 1e-9)
      << "TCP points down";

  // All links at once agree with one at a time.
  std::vector<Pose> all;
  panda.ForwardKinematics(ready, all);
  EXPECT_TRUE(all[tcp].isApprox(X_tcp, 1e-12));
  // The mimic finger moves opposite to the first.
  const Eigen::Vector3d left = all[panda.LinkIndex("panda_leftfinger")].translation();
  const Eigen::Vector3d right = all[panda.LinkIndex("panda_rightfinger")].translation();
  EXPECT_NEAR((left - right).norm(), 0.08, 1e-9);
}

// The UR5e of deploy/robots against Universal Robots' published DH table (ur5e-facts.md):
// its flange, at the end of joint 6, where the DH chain puts it, for random joint angles.
// The URDF's base is the DH base turned by pi about z (the ROS description's convention).
TEST(RobotModelTest, TheUr5eFollowsItsDhTable) {
  const RobotModel ur5e(
      LoadRobotDescription(ResolveDataUri("mrtmp://robots/ur5e.urdf", {}).string()));
  ASSERT_EQ(ur5e.num_q(), 7);  // six arm joints and the gripper (its second finger mimics)
  const double d[6] = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
  const double a[6] = {0, -0.425, -0.3922, 0, 0, 0};
  const double alpha[6] = {M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0};
  const int tool0 = ur5e.LinkIndex("tool0");
  ASSERT_GE(tool0, 0);
  SeededRandom rng(9);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = rng.Uniform(ur5e.lower()[i], ur5e.upper()[i]);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 6; ++i) {
      T = T * Eigen::AngleAxisd(q[i], Eigen::Vector3d::UnitZ()) *
          Eigen::Translation3d(a[i], 0, d[i]) *
          Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
    }
    const Pose X_B_dh(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
    const Pose X_flange = X_B_dh * T;
    const Pose urdf = ur5e.LinkPose(q, tool0);
    EXPECT_LT((urdf.translation() - X_flange.translation()).norm(), 1e-9) << q.transpose();
    // The tool's z (out of the flange) is the DH frame 6's z.
    EXPECT_NEAR(urdf.rotation().col(2).dot(X_flange.rotation().col(2)), 1.0, 1e-9) << q.transpose();
  }
  // The fingers open symmetrically to the published 85 mm stroke.
  Eigen::VectorXd open = Eigen::VectorXd::Zero(7);
  open[6] = 0.0425;
  std::vector<Pose> all;
  ur5e.ForwardKinematics(open, all);
  EXPECT_NEAR((all[ur5e.LinkIndex("left_finger")].translation() -
               all[ur5e.LinkIndex("right_finger")].translation())
                  .norm(),
              0.085, 1e-9);
}

TEST(RobotModelTest, JacobianMatchesFiniteDifferences) {
  const RobotModel panda = Panda();
  const int tcp = panda.LinkIndex("panda_hand_tcp");
  const int finger = panda.LinkIndex("panda_rightfinger");
  SeededRandom rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(8);
    for (int i = 0; i < 8; ++i) q[i] = rng.Uniform(panda.lower()[i], panda.upper()[i]);
    for (int link : {tcp, finger}) {
      const Eigen::Vector3d p_L(0.01, -0.02, 0.03);
      Pose X_BL;
      const auto J = panda.Jacobian(q, link, p_L, &X_BL);
      EXPECT_TRUE(X_BL.isApprox(panda.LinkPose(q, link), 1e-12)) << "the pose it walks to";
      const double h = 1e-7;
      for (int i = 0; i < 8; ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const Pose Xp = panda.LinkPose(qp, link), Xm = panda.LinkPose(qm, link);
        const Eigen::Vector3d v = (Xp * p_L - Xm * p_L) / (2 * h);
        const Eigen::Matrix3d dR = (Xp.rotation() - Xm.rotation()) / (2 * h);
        const Eigen::Matrix3d W = dR * panda.LinkPose(q, link).rotation().transpose();
        const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
        EXPECT_NEAR((J.block<3, 1>(3, i) - v).norm(), 0, 1e-6) << "linear, joint " << i;
        EXPECT_NEAR((J.block<3, 1>(0, i) - w).norm(), 0, 1e-6) << "angular, joint " << i;
      }
    }
  }
}

TEST(RobotModelTest, MotionRadiiBoundHowFarThePointsMove) {
  const RobotModel panda = Panda();
  const Eigen::VectorXd& r = panda.MotionRadii();
  ASSERT_EQ(r.size(), 8);
  // Joints near the base swing more of the arm: radii fall along the chain.
  EXPECT_GT(r[0], r[3]);
  EXPECT_GT(r[3], r[6]);
  EXPECT_GT(r[6], 0);
  EXPECT_DOUBLE_EQ(r[7], 2.0) << "both fingers move with the finger coordinate";
  // The bound holds: sampled points of the geometry move no farther than r . |dq|.
  SeededRandom rng(4);
  for (int t = 0; t < 200; ++t) {
    Eigen::VectorXd a(8), b(8);
    for (int i = 0; i < 8; ++i) {
      a[i] = rng.Uniform(panda.lower()[i], panda.upper()[i]);
      b[i] = std::clamp(a[i] + rng.Uniform(-0.05, 0.05), panda.lower()[i], panda.upper()[i]);
    }
    const double bound = r.dot((b - a).cwiseAbs());
    std::vector<Pose> Xa, Xb;
    panda.ForwardKinematics(a, Xa);
    panda.ForwardKinematics(b, Xb);
    for (std::size_t l = 0; l < panda.links().size(); ++l) {
      for (const auto& g : panda.links()[l].collisions) {
        const Eigen::Vector3d p =
            g.X_LG.translation() + g.X_LG.rotation() * Eigen::Vector3d(0.01, 0.02, -0.01);
        EXPECT_LE(((Xb[l] * p) - (Xa[l] * p)).norm(), bound + 1e-12) << panda.links()[l].name;
      }
    }
  }
}

// The reach sphere holds the collision geometry at sampled joint vectors, and it is
// centred on the shoulder (joint 1's origin, 0.333 m above the base), which no joint moves.
TEST(RobotModelTest, TheReachSphereHoldsTheGeometryEverywhere) {
  const RobotModel panda = Panda();
  const auto& reach = panda.Reach();
  EXPECT_LT((reach.p_B - Eigen::Vector3d(0, 0, 0.333)).norm(), 1e-9);
  EXPECT_GT(reach.radius, 1.0);
  EXPECT_LT(reach.radius, 1.3)
      << "a bound loose enough to merge generated cells 3 m apart is no use";
  SeededRandom rng(11);
  double farthest = 0;
  for (int t = 0; t < 2000; ++t) {
    Eigen::VectorXd q(8);
    for (int i = 0; i < 8; ++i) q[i] = rng.Uniform(panda.lower()[i], panda.upper()[i]);
    std::vector<Pose> X_BL;
    panda.ForwardKinematics(q, X_BL);
    for (std::size_t l = 0; l < panda.links().size(); ++l) {
      for (const auto& g : panda.links()[l].collisions) {
        // The element's origin plus its bounding radius in every direction of a few.
        for (int k = 0; k < 6; ++k) {
          const Eigen::Vector3d u = (k % 2 ? -1.0 : 1.0) * Eigen::Vector3d::Unit(k / 2);
          const Eigen::Vector3d p = X_BL[l] * (g.X_LG.translation() + BoundingRadius(g) * u);
          farthest = std::max(farthest, (p - reach.p_B).norm());
          EXPECT_LE((p - reach.p_B).norm(), reach.radius + 1e-9) << panda.links()[l].name;
        }
      }
    }
  }
  // Stretched out, the arm comes close to the bound: it is not a loose guess.
  EXPECT_GT(farthest, 0.8 * reach.radius);
}

TEST(RobotModelTest, LimitsComeFromTheDescription) {
  const RobotModel panda = Panda();
  EXPECT_DOUBLE_EQ(panda.upper()[3], -0.0698);
  EXPECT_DOUBLE_EQ(panda.velocity()[6], 2.61);
  EXPECT_TRUE(panda.WithinLimits(Q({0, 0, 0, -1, 0, 1, 0, 0.02})));
  EXPECT_FALSE(panda.WithinLimits(Q({0, 0, 0, 0, 0, 1, 0, 0.02})));
  EXPECT_FALSE(panda.WithinLimits(Q({0, 0, 0, -1, 0, 1, 0})));
  EXPECT_FALSE(panda.WithinLimits(Q({NAN, 0, 0, -1, 0, 1, 0, 0.02})));
}

}  // namespace
}  // namespace mrtmp
