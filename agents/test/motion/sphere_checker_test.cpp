#include "mrtmp/motion/sphere_checker.h"

#include <random>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "panda.h"
#include "mrtmp/common/scene_generator.h"

namespace mrtmp::motion::test {
namespace {

// Distance from p to a primitive (negative inside), in the primitive's frame.
double DistanceTo(const LinkGeometry& g, const Eigen::Vector3d& p_L) {
  const Eigen::Vector3d p = g.X_LG.inverse() * p_L;
  switch (g.kind) {
    case LinkGeometry::Kind::kSphere:
      return p.norm() - g.radius;
    case LinkGeometry::Kind::kBox: {
      const Eigen::Vector3d d = p.cwiseAbs() - g.box_size / 2;
      return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
    }
    case LinkGeometry::Kind::kCylinder: {
      const double radial = p.head<2>().norm() - g.radius, axial = std::abs(p.z()) - g.length / 2;
      return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0)) +
             std::min(std::max(radial, axial), 0.0);
    }
  }
  return 0;
}

// A random point inside the primitive, in its parent frame.
Eigen::Vector3d Inside(const LinkGeometry& g, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Vector3d p;
  do {
    p = Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (g.kind == LinkGeometry::Kind::kBox) p = p.cwiseProduct(g.box_size / 2);
    if (g.kind == LinkGeometry::Kind::kCylinder)
      p = p.cwiseProduct(Eigen::Vector3d(g.radius, g.radius, g.length / 2));
    if (g.kind == LinkGeometry::Kind::kSphere) p *= g.radius;
  } while (DistanceTo(LinkGeometry{g.kind, g.box_size, g.radius, g.length, Pose::Identity()}, p) > 0);
  return g.X_LG * p;
}

// Every point of each primitive lies in a sphere; every sphere's points lie within its
// overshoot of the primitives (checked at points on its surface), which is within the limit.
void ExpectCovers(const std::vector<LinkGeometry>& gs, const std::vector<CoverSphere>& spheres,
                  double limit, const std::string& what) {
  std::mt19937 rng(7);
  for (const auto& g : gs) {
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d p = Inside(g, rng);
      bool covered = false;
      for (const auto& s : spheres) covered = covered || (p - s.p).norm() <= s.radius;
      ASSERT_TRUE(covered) << what << ": " << p.transpose() << " is in no sphere";
    }
  }
  std::normal_distribution<double> n(0, 1);
  for (const auto& s : spheres) {
    EXPECT_LE(s.overshoot, limit + 1e-12) << what;
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d p = s.p + s.radius * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      double d = 1e9;
      for (const auto& g : gs) d = std::min(d, DistanceTo(g, p));
      // 1 um: the URDF's rotations of a capsule's cylinder round its axis off its end spheres.
      ASSERT_LE(d, s.overshoot + 1e-6) << what << ": sphere at " << s.p.transpose();
    }
  }
}

TEST(SphereModelTest, CoversEveryPrimitiveWithinTheOvershoot) {
  for (double limit : {0.005, 0.002}) {
    LinkGeometry box;
    box.kind = LinkGeometry::Kind::kBox;
    box.box_size = {0.021, 0.026, 0.054};  // a Panda finger
    box.X_LG = MakePose({0.01, 0, 0.02}, 0.3, 0, 0.2);
    ExpectCovers({box}, CoverGeometry(box, limit), limit, "box");
    LinkGeometry can;
    can.kind = LinkGeometry::Kind::kCylinder;
    can.radius = 0.03;
    can.length = 0.12;
    ExpectCovers({can}, CoverGeometry(can, limit), limit, "cylinder");
    const auto capsule = CoverCapsule({0, 0, -0.1}, {0, 0, 0.1}, 0.06, limit);
    LinkGeometry body = can, end_a, end_b;
    body.radius = 0.06;
    body.length = 0.2;
    end_a.kind = end_b.kind = LinkGeometry::Kind::kSphere;
    end_a.radius = end_b.radius = 0.06;
    end_a.X_LG = MakePose({0, 0, -0.1}, 0, 0, 0);
    end_b.X_LG = MakePose({0, 0, 0.1}, 0, 0, 0);
    ExpectCovers({body, end_a, end_b}, capsule, limit, "capsule");
  }
}

TEST(SphereModelTest, ThePandaFromItsUrdf) {
  const auto model = PandaModel();
  const SphereModel spheres(*model, 0.005);
  EXPECT_LE(spheres.worst_overshoot(), 0.005);
  for (int l = 0; l < spheres.num_links(); ++l) {
    const auto& gs = model->links()[l].collisions;
    EXPECT_EQ(gs.empty(), spheres.link(l).empty()) << model->links()[l].name;
    if (!gs.empty()) ExpectCovers(gs, spheres.link(l), 0.005, model->links()[l].name);
  }
  // Capsules stay on their axis: link1's is 0.283 m long, radius 6 cm, so a few spheres.
  EXPECT_LE(spheres.link(model->LinkIndex("panda_link1")).size(), 12u);
  const std::string report = spheres.Report(*model);
  EXPECT_NE(report.find("panda_leftfinger"), std::string::npos) << report;
  EXPECT_THROW(SphereModel(*model, 0.0), ConfigError);
}

// Random states within the limits.
std::vector<Eigen::VectorXd> RandomStates(const RobotModel& model, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd q(model.num_q());
    for (int j = 0; j < q.size(); ++j)
      q[j] = std::uniform_real_distribution<double>(model.lower()[j], model.upper()[j])(rng);
    out.push_back(q);
  }
  return out;
}

struct Agreement {
  int states = 0, sphere_free = 0, false_free = 0, false_contact = 0;
  int differ = 0;  // answers other than the exact geometry's
};

// Spheres free => exact geometry free; exact geometry padded by the overshoot free =>
// spheres free. The same allowed pairs for all three. With exact_near_contact, the
// exact geometry's answer everywhere.
Agreement Compare(const SphereChecker& spheres, const FclChecker& exact, const FclChecker& padded,
                  const std::vector<Eigen::VectorXd>& states) {
  Agreement a;
  std::vector<char> valid;
  spheres.AreStatesValid(states, valid);
  for (std::size_t i = 0; i < states.size(); ++i) {
    ++a.states;
    EXPECT_EQ(valid[i] != 0, spheres.IsStateValid(states[i])) << "batch and single state disagree";
    a.differ += (valid[i] != 0) != exact.IsStateValid(states[i]);
    if (valid[i]) {
      ++a.sphere_free;
      if (!exact.IsStateValid(states[i])) ++a.false_free;
    } else if (padded.IsStateValid(states[i])) {
      ++a.false_contact;
    }
  }
  return a;
}

// f(options, name) for every instruction set this CPU runs, bare and with the exact
// checker near contact.
template <class F>
void ForEachIsaBareAndExact(F&& f) {
  for (SimdIsa isa : {SimdIsa::kPortable, SimdIsa::kAvx2, SimdIsa::kAvx512}) {
    if (!SimdIsaAvailable(isa)) continue;
    for (bool refine : {false, true}) {
      SphereCheckerOptions so;
      so.isa = isa;
      so.exact_near_contact = refine;
      f(so, fmt::format("{}{}", SimdIsaName(isa), refine ? ", the exact checker near contact" : ""));
    }
  }
}

// A generated table of 64 objects.
Scene ClutterOf64(std::uint64_t seed) {
  ClutterOptions o;
  o.objects = 64;
  o.seed = seed;
  return GenerateClutterScene(o);
}

TEST(SphereCheckerTest, AgreesWithTheExactGeometry) {
  const auto model = PandaModel();
  const Scene scene = ClutterOf64(5);
  const Pose X_WB = scene.robots[0].X_WB;
  const auto obstacles = SceneObstacles(scene);
  const std::vector<std::string> touching = {"panda_hand", "panda_leftfinger", "panda_rightfinger"};
  ForEachIsaBareAndExact([&](const SphereCheckerOptions& so, const std::string& name) {
    const bool refine = so.exact_near_contact;
    const AllowedCollisions allowed = AllowedCollisions::Default(*model, so.max_overshoot);
    // Bare; holding a can; beside another arm (whose spheres overshoot too: the padded
    // judge grows by both).
    for (int setup = 0; setup < 3; ++setup) {
      SphereChecker spheres(model, X_WB, obstacles, so, &allowed);
      FclChecker exact(model, X_WB, obstacles, {}, &allowed);
      FclCheckerOptions grown;
      grown.padding = spheres.worst_overshoot() * (setup == 2 ? 2 : 1);
      FclChecker padded(model, X_WB, obstacles, grown, &allowed);
      if (setup == 1) {
        const Pose X_LO = MakePose({0, 0, 0.0}, 0, 0, 0);
        spheres.Attach("can", Shape::Cylinder(0.03, 0.12), "panda_hand_tcp", X_LO, touching);
        exact.Attach("can", Shape::Cylinder(0.03, 0.12), "panda_hand_tcp", X_LO, touching);
        padded.Attach("can", Shape::Cylinder(0.03, 0.12), "panda_hand_tcp", X_LO, touching);
      }
      if (setup == 2) {
        for (CollisionChecker* c : std::initializer_list<CollisionChecker*>{&spheres, &exact, &padded}) {
          if (auto* s = dynamic_cast<SphereChecker*>(c)) s->AddRobotObstacle("r2", *model, scene.robots[1].X_WB, Ready());
          if (auto* f = dynamic_cast<FclChecker*>(c)) f->AddRobotObstacle("r2", *model, scene.robots[1].X_WB, Ready());
        }
      }
      const Agreement a = Compare(spheres, exact, padded, RandomStates(*model, MRTMP_TEST_SANITIZED ? 500 : 4000, 11 + setup));
      const std::string what = fmt::format("{}, setup {}", name, setup);
      EXPECT_EQ(a.false_free, 0) << what;
      EXPECT_EQ(a.false_contact, 0) << what;
      // Near contact the spheres alone report contact the geometry does not have; the
      // exact checker there answers as FCL does.
      if (refine) EXPECT_EQ(a.differ, 0) << what;
      else EXPECT_GT(a.differ, 0) << what;
      EXPECT_GT(a.sphere_free, a.states / 20) << what << ": some states are free";
      EXPECT_LT(a.sphere_free, a.states) << what << ": some are not";
    }
  });
}

// The rake finds a thin wall in the middle of a long segment whose ends are free, at the
// resolution asked for, on every instruction set; a wall thinner than the resolution may
// slip through, one thicker may not.
TEST(SphereCheckerTest, TheRakeChecksAtTheResolution) {
  const auto model = PandaModel();
  const Obstacle wall{"wall", Shape::Box(0.004, 0.4, 1.0), MakePose({0.30, 0, 0.5}, 0, 0, 0)};
  Eigen::VectorXd a = Ready(), b = Ready();
  a[0] = -1.2;
  b[0] = 1.2;
  for (SimdIsa isa : {SimdIsa::kPortable, SimdIsa::kAvx2, SimdIsa::kAvx512}) {
    if (!SimdIsaAvailable(isa)) continue;
    SphereCheckerOptions so;
    so.isa = isa;
    const SphereChecker checker(model, Pose::Identity(), {wall}, so);
    ASSERT_TRUE(checker.IsStateValid(a));
    ASSERT_TRUE(checker.IsStateValid(b));
    EXPECT_FALSE(checker.IsMotionValidWithin(a, b, 0.003)) << SimdIsaName(isa);
    EXPECT_TRUE(checker.IsMotionValidWithin(a, a, 0.003));
    // Every state the rake checks: as many as the resolution needs, not fewer (unscreened).
    so.screen = 0;
    const SphereChecker open(model, Pose::Identity(), {}, so);
    EXPECT_TRUE(open.IsMotionValidWithin(a, b, 0.003));
    const int steps = StepsFor(a, b, JointStepFor(open.MotionRadii(), a, b, 0.003));
    EXPECT_EQ(open.checks(), steps + 1) << "each state of the segment once";
  }
}

// Joint 1 turning the arm stretched out by 0.6 rad: its far points move fastest.
std::pair<Eigen::VectorXd, Eigen::VectorXd> StretchedTurn() {
  Eigen::VectorXd a(8);
  a << -0.3, 0.9, 0, -0.6, 0, 1.6, 0.785, 0.04;
  Eigen::VectorXd b = a;
  b[0] = 0.3;
  return {a, b};
}

// The spheres alone (no exact checker near contact), screened and not.
std::pair<SphereCheckerOptions, SphereCheckerOptions> BareScreenedAndNot() {
  SphereCheckerOptions so;
  so.exact_near_contact = false;
  SphereCheckerOptions unscreened = so;
  unscreened.screen = 0;
  return {so, unscreened};
}

// The screen misses no wall the walk asked for finds: one a little thicker than the
// resolution, wherever it stands between the screened states, reached only by the
// points of the arm that move fastest (the arm stretched out, turning about joint 1,
// the wall at the far end of its reach).
TEST(SphereCheckerTest, TheScreenFindsAWallThickerThanTheResolution) {
  const auto model = PandaModel();
  const Eigen::VectorXd a = StretchedTurn().first, b = StretchedTurn().second;
  const SphereCheckerOptions so = BareScreenedAndNot().first;
  const SphereCheckerOptions unscreened = BareScreenedAndNot().second;
  for (int shift = 0; shift < 24; ++shift) {
    // x from 0.815 m out: the outermost 5 mm or so of the arm's reach.
    const double y = -0.006 + 0.0005 * shift;
    const Obstacle wall{"wall", Shape::Box(0.2, 0.0021, 1.0), MakePose({0.915, y, 0.4}, 0, 0, 0)};
    const SphereChecker checker(model, Pose::Identity(), {wall}, so);
    const SphereChecker full(model, Pose::Identity(), {wall}, unscreened);
    ASSERT_TRUE(full.IsStateValid(a) && full.IsStateValid(b)) << full.Explain(a);
    ASSERT_FALSE(full.IsMotionValidWithin(a, b, 0.002)) << "the walk finds the wall at y " << y;
    EXPECT_FALSE(checker.IsMotionValidWithin(a, b, 0.002)) << "wall at y " << y;
  }
  // In the open, the screened states alone: as few as keep every state of the walk within
  // `screen` of one (no point moves farther than the motion radii say), not fewer.
  const SphereChecker open(model, Pose::Identity(), {}, so);
  ASSERT_TRUE(open.IsMotionValidWithin(a, b, 0.002));
  const Eigen::VectorXd radii = open.MotionRadii();
  const int n = StepsFor(a, b, JointStepFor(radii, a, b, 0.002));
  const double step = radii.dot((b - a).cwiseAbs()) / n;  // m any point moves per step
  const long long screened = open.checks() - 1;           // steps between the screened states
  EXPECT_LE(static_cast<double>(n) / screened * step / 2, so.screen + 1e-12);
  EXPECT_GT(static_cast<double>(n) / (screened - 1) * step / 2, so.screen) << "not fewer";
}

// The screen misses no contact that only one state of the walk has: a speck just inside
// a finger's sphere far out on the stretched arm, beside its path, touched at that state
// alone, for states at every place between screened ones. A screen that left the states
// near a screened state that touches unwalked would miss them. (The Panda's spheres, 1
// cm and more, reach such a speck from screened states even 4 k steps apart: k itself is
// checked by the count in the open, above.)
TEST(SphereCheckerTest, TheScreenFindsAContactOfOneStateOfTheWalk) {
  const auto model = PandaModel();
  const Eigen::VectorXd a = StretchedTurn().first, b = StretchedTurn().second;
  const SphereCheckerOptions so = BareScreenedAndNot().first;
  const SphereCheckerOptions unscreened = BareScreenedAndNot().second;
  const SphereChecker open(model, Pose::Identity(), {}, so);
  const Eigen::VectorXd radii = open.MotionRadii();
  const int n = StepsFor(a, b, JointStepFor(radii, a, b, 0.002));
  const double step = radii.dot((b - a).cwiseAbs()) / n;
  const int k = static_cast<int>(2 * so.screen / step);
  ASSERT_GE(k, 4);
  // A speck 5 um inside a sphere at state i, straight out from it in `dir` (within it,
  // and its 10 um float margin, for well under 1 mm of the sphere's path).
  const auto state = [&](int i) -> Eigen::VectorXd { return a + (b - a) * (double(i) / n); };
  std::vector<Pose> X_BL;
  const auto speck = [&](int i, int l, const CoverSphere& c, const Eigen::Vector3d& dir) {
    model->ForwardKinematics(state(i), X_BL);
    const Eigen::Vector3d p = X_BL[l] * c.p + dir * (c.radius - 0.000005);
    return Obstacle{"speck", Shape::Box(0.00005, 0.00005, 0.00005), MakePose(p, 0, 0, 0)};
  };
  const auto touching = [&](const Obstacle& o) {
    const SphereChecker full(model, Pose::Identity(), {o}, unscreened);
    int count = 0;
    for (int j = 0; j <= n; ++j) count += !full.IsStateValid(state(j));
    return count;
  };
  // Of the spheres of at most 15 mm (the fingers'), the one farthest from the base's axis
  // whose speck straight up, down or out touches at one state alone: the fastest points,
  // the tightest screen.
  int link = -1, index = -1;
  Eigen::Vector3d dir;
  double best = 0;
  model->ForwardKinematics(state(n / 2), X_BL);
  for (int l = 0; l < open.spheres().num_links(); ++l) {
    for (std::size_t s = 0; s < open.spheres().link(l).size(); ++s) {
      const CoverSphere& c = open.spheres().link(l)[s];
      const Eigen::Vector3d centre = X_BL[l] * c.p;
      if (c.radius > 0.015 || centre.head<2>().norm() <= best) continue;
      const Eigen::Vector3d out = Eigen::Vector3d(centre.x(), centre.y(), 0).normalized();
      for (const Eigen::Vector3d& d : {Eigen::Vector3d(Eigen::Vector3d::UnitZ()),
                                       Eigen::Vector3d(-Eigen::Vector3d::UnitZ()), out}) {
        if (touching(speck(n / 2, l, c, d)) != 1) continue;
        best = centre.head<2>().norm(), link = l, index = static_cast<int>(s), dir = d;
        break;
      }
      model->ForwardKinematics(state(n / 2), X_BL);
    }
  }
  ASSERT_GE(link, 0) << "no sphere with a contact of one state";
  const CoverSphere& sphere = open.spheres().link(link)[index];
  std::vector<int> at;
  for (int r = 0; r < 4 * k; ++r) at.push_back(n / 2 + r);  // every place, for coarser k too
  for (int i : at) {
    const Obstacle o = speck(i, link, sphere, dir);
    const SphereChecker screened(model, Pose::Identity(), {o}, so);
    const SphereChecker full(model, Pose::Identity(), {o}, unscreened);
    const int count = touching(o);
    ASSERT_GE(count, 1) << "state " << i;
    ASSERT_LE(count, 2) << "state " << i << ": a contact of one state or two";
    ASSERT_FALSE(full.IsMotionValidWithin(a, b, 0.002)) << "state " << i;
    EXPECT_FALSE(screened.IsMotionValidWithin(a, b, 0.002))
        << "the screen misses the contact at state " << i << " of " << n << " (k " << k << ")";
  }
}

// The screen grows each self pair only by how far the joints between its two links move
// them apart (kernel::Model::self_margin): it still finds a self-contact of one state or
// two of the walk. Motions that cross a self-contact are moved off it in joint space (the
// same offset at both ends) by bisection until they graze it; every graze the walk finds,
// the screen finds.
TEST(SphereCheckerTest, TheScreenFindsASelfContactTheWalkGrazes) {
  const auto model = PandaModel();
  const SphereCheckerOptions so = BareScreenedAndNot().first;
  SphereChecker screened(model, Pose::Identity(), {}, so);
  SphereChecker full(model, Pose::Identity(), {}, BareScreenedAndNot().second);
  // Past the joint limits the arm folds into itself: self-contacts to cross.
  screened.set_check_limits(false);
  full.set_check_limits(false);
  const Eigen::VectorXd radii = full.MotionRadii();
  const std::vector<Eigen::VectorXd> states =
      RandomStates(*model, MRTMP_TEST_SANITIZED ? 1000 : 10000, 77);
  int grazes = 0, crossing = 0, cleared = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    // One joint of the arm turned 2.5 rad, on past its limits.
    const Eigen::VectorXd& a = states[i];
    Eigen::VectorXd b = a;
    b[static_cast<Eigen::Index>(i % 7)] += (i / 7) % 2 ? 2.5 : -2.5;
    if (!full.IsStateValid(a) || !full.IsStateValid(b) || full.IsMotionValidWithin(a, b, 0.002))
      continue;
    ++crossing;
    // Off the contact by turning another joint of the arm (the first of them, either way,
    // that clears it within 1.5 rad), the same at both ends.
    Eigen::VectorXd u = Eigen::VectorXd::Zero(a.size());
    const auto free_at = [&](double e) {
      return full.IsStateValid(a + e * u) && full.IsStateValid(b + e * u) &&
             full.IsMotionValidWithin(a + e * u, b + e * u, 0.002);
    };
    bool clears = false;
    for (int m = 0; m < 7 && !clears; ++m) {
      for (double sign : {1.0, -1.0}) {
        if (m == static_cast<int>(i % 7)) continue;
        u.setZero();
        u[m] = sign;
        if ((clears = free_at(1.5))) break;
      }
    }
    if (!clears) continue;
    double lo = 0, hi = 1.5;  // lo: crosses it; hi: clear
    ++cleared;
    for (int it = 0; it < 40; ++it) (free_at((lo + hi) / 2) ? hi : lo) = (lo + hi) / 2;
    const Eigen::VectorXd a1 = a + lo * u, b1 = b + lo * u;
    if (!full.IsStateValid(a1) || !full.IsStateValid(b1)) continue;
    const int n = StepsFor(a1, b1, JointStepFor(radii, a1, b1, 0.002));
    int touching = 0;
    for (int j = 0; j <= n; ++j) touching += !full.IsStateValid(a1 + (b1 - a1) * (double(j) / n));
    if (touching < 1 || touching > 2) continue;  // not a graze of the walk's states
    ++grazes;
    EXPECT_FALSE(screened.IsMotionValidWithin(a1, b1, 0.002))
        << "the screen misses a self-contact at motion " << i << ": " << touching << " of " << n + 1
        << " states of the walk touch";
  }
  EXPECT_GE(grazes, MRTMP_TEST_SANITIZED ? 2 : 20)
      << "grazes found (of " << crossing << " motions across a self-contact, " << cleared
      << " moved off it)";
}

// A held object is screened as the arm is: the far end of a rod held straight out beyond
// the fingers (it moves faster than any point of the arm) touches a speck beside its path
// at one state of the walk alone, for states at every place between screened ones. The
// screen finds it in a checker that checked the same motion before the rod was attached
// (its motion radii and screen made without it), in a Clone of that one, and after a
// Detach and an Attach again; detached, the motion is free. In the open it screens as
// many states as the rod's motion bound asks for, not the arm's.
TEST(SphereCheckerTest, TheScreenFindsAContactOfAHeldObjectAtOneStateOfTheWalk) {
  const auto model = PandaModel();
  const Eigen::VectorXd a = StretchedTurn().first, b = StretchedTurn().second;
  const SphereCheckerOptions so = BareScreenedAndNot().first;
  const SphereCheckerOptions unscreened = BareScreenedAndNot().second;
  const std::vector<std::string> touching = {"panda_hand", "panda_leftfinger", "panda_rightfinger"};
  // The rod, 30 cm long, from the fingertips out along the arm's direction at the middle of
  // the turn (joint 1 at 0: the arm in the x-z plane, pointing along +x).
  const int tcp = model->LinkIndex("panda_hand_tcp");
  const Eigen::VectorXd mid = (a + b) / 2;
  const Eigen::Vector3d u_T =
      model->LinkPose(mid, tcp).linear().transpose() * Eigen::Vector3d::UnitX();
  Pose X_TO = Pose::Identity();
  X_TO.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u_T).toRotationMatrix();
  X_TO.translation() = u_T * 0.16;
  const Shape rod = Shape::Cylinder(0.01, 0.30);
  const auto hold = [&](SphereChecker& c) {
    c.Attach("rod", rod, "panda_hand_tcp", X_TO, touching);
  };
  // Its sphere farthest from the tcp, in the tcp's frame.
  CoverSphere far{};
  for (const CoverSphere& c : CoverShape(rod, X_TO, so.max_overshoot)) {
    if (c.p.norm() + c.radius > far.p.norm() + far.radius) far = c;
  }
  SphereChecker open(model, Pose::Identity(), {}, so);
  hold(open);
  const Eigen::VectorXd radii = open.MotionRadii();
  const int n = StepsFor(a, b, JointStepFor(radii, a, b, 0.002));
  const double step = radii.dot((b - a).cwiseAbs()) / n;
  const int k = static_cast<int>(2 * so.screen / step);
  ASSERT_GE(k, 4);
  EXPECT_GT(radii[0], SphereChecker(model, Pose::Identity(), {}, so).MotionRadii()[0] + 0.2)
      << "the rod's end turns about joint 1 farther out than the arm";
  // In the open, as many screened states as the rod's motion bound asks for, in a checker
  // that walked the motion before the rod came (at a fine resolution, k about 16: a bound
  // a sixth too small shows in the count).
  {
    const double fine = 0.0005;
    const int n_fine = StepsFor(a, b, JointStepFor(radii, a, b, fine));
    const double step_fine = radii.dot((b - a).cwiseAbs()) / n_fine;
    SphereChecker warm(model, Pose::Identity(), {}, so);
    ASSERT_TRUE(warm.IsMotionValidWithin(a, b, fine));
    hold(warm);
    const long long before = warm.checks();
    ASSERT_TRUE(warm.IsMotionValidWithin(a, b, fine));
    const long long screened = warm.checks() - before - 1;  // steps between screened states
    EXPECT_LE(static_cast<double>(n_fine) / screened * step_fine / 2, so.screen + 1e-12)
        << n_fine << " states, " << screened + 1 << " screened";
  }
  const auto state = [&](int i) -> Eigen::VectorXd { return a + (b - a) * (double(i) / n); };
  // A speck 5 um inside that sphere at state i, straight out from the base's axis.
  const auto speck = [&](int i) {
    const Eigen::Vector3d c = model->LinkPose(state(i), tcp) * far.p;
    const Eigen::Vector3d out = Eigen::Vector3d(c.x(), c.y(), 0).normalized();
    return Obstacle{"speck", Shape::Box(0.00005, 0.00005, 0.00005),
                    MakePose(c + out * (far.radius - 0.000005), 0, 0, 0)};
  };
  for (int r = 0; r < 4 * k; ++r) {
    const int i = n / 2 + r;
    const Obstacle o = speck(i);
    SphereChecker full(model, Pose::Identity(), {o}, unscreened);
    hold(full);
    int count = 0;
    for (int j = 0; j <= n; ++j) count += !full.IsStateValid(state(j));
    ASSERT_GE(count, 1) << "state " << i;
    ASSERT_LE(count, 2) << "state " << i << ": a contact of one state or two";
    SphereChecker warm(model, Pose::Identity(), {o}, so);
    ASSERT_TRUE(warm.IsMotionValidWithin(a, b, 0.002)) << "the arm alone is far from it";
    hold(warm);
    EXPECT_FALSE(warm.IsMotionValidWithin(a, b, 0.002))
        << "the rod attached after a check: the screen misses its contact at state " << i << " of "
        << n << " (k " << k << ")";
    const std::unique_ptr<CollisionChecker> clone = warm.Clone();
    EXPECT_FALSE(clone->IsMotionValidWithin(a, b, 0.002)) << "a clone, state " << i;
    warm.Detach("rod");
    EXPECT_TRUE(warm.IsMotionValidWithin(a, b, 0.002)) << "detached, state " << i;
    EXPECT_FALSE(clone->IsMotionValidWithin(a, b, 0.002)) << "the clone still holds it";
    hold(warm);
    EXPECT_FALSE(warm.IsMotionValidWithin(a, b, 0.002)) << "attached again, state " << i;
  }
}

// The screen (SphereCheckerOptions::screen) gives the answers of the walk asked for, at a
// fraction of its checks where the motion is free: over random motions at a 64-object
// table, some free, some not, some grazing, the same answer with and without it, on every
// instruction set, bare and with the exact checker near contact.
TEST(SphereCheckerTest, TheScreenAnswersAsTheFullWalk) {
  const auto model = PandaModel();
  const Scene scene = ClutterOf64(9);
  const Pose X_WB = scene.robots[0].X_WB;
  const auto obstacles = SceneObstacles(scene);
  const std::vector<Eigen::VectorXd> states =
      RandomStates(*model, MRTMP_TEST_SANITIZED ? 300 : 3000, 21);
  ForEachIsaBareAndExact([&](SphereCheckerOptions so, const std::string& what) {
      const SphereChecker screened(model, X_WB, obstacles, so);
      so.screen = 0;
      const SphereChecker full(model, X_WB, obstacles, so);
      int free = 0, blocked = 0;
      for (std::size_t i = 0; i + 1 < states.size(); i += 2) {
        // From a state towards another, 0.05 to 1.5 rad in the joint that moves most.
        const Eigen::VectorXd& a = states[i];
        const Eigen::VectorXd d = states[i + 1] - a;
        const double reach = 0.05 + 1.45 * static_cast<double>(i % 7) / 6;
        const Eigen::VectorXd b = a + d * (reach / d.cwiseAbs().maxCoeff());
        if (!full.IsStateValid(a) || !full.IsStateValid(b)) continue;
        const bool want = full.IsMotionValidWithin(a, b, 0.002);
        ASSERT_EQ(screened.IsMotionValidWithin(a, b, 0.002), want) << what << ", motion " << i;
        (want ? free : blocked) += 1;
      }
      // Both kinds among them (the sanitized build draws a tenth of the motions).
      EXPECT_GT(free, MRTMP_TEST_SANITIZED ? 2 : 20) << what;
      EXPECT_GT(blocked, MRTMP_TEST_SANITIZED ? 0 : 5) << what;
      // Bare, the free motions are those clear of contact: the screen saves most checks.
      // With the exact checker near contact the free ones include motions grazing the
      // objects, walked as asked wherever they graze.
      if (!so.exact_near_contact)
        EXPECT_LT(screened.checks(), full.checks() / 2) << what << ": fewer checks";
  });
}

}  // namespace
}  // namespace mrtmp::motion::test
