// The Simbody part of the world simulation (built as C++17, see physics.h).
#include "physics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Simbody.h>

namespace mrtmp::world::internal {

namespace {

// Spheres one radius apart: their envelope dips 13 % of the radius between two of them
// (3 % at half a radius). Simbody's broad phase tests every pair of surfaces, so the
// number of spheres costs quadratically; the exact contact monitor sees the true shapes.
constexpr double kSphereSpacing = 1.0;

SimTK::Vec3 ToSim(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d FromSim(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

SimTK::Transform ToSim(const Pose& X) {
  SimTK::Mat33 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = X.linear()(i, j);
  }
  return SimTK::Transform(SimTK::Rotation(m), ToSim(X.translation()));
}

Pose FromSim(const SimTK::Transform& X) {
  Pose out = Pose::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out.linear()(i, j) = X.R().asMat33()(i, j);
  }
  out.translation() = FromSim(X.p());
  return out;
}

// A pose whose `from` axis points along `axis`.
Pose AxisFrame(const Eigen::Vector3d& from, const Eigen::Vector3d& axis) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(from, axis.normalized()).toRotationMatrix();
  return X;
}

// Points evenly spaced on [-half, half] no further than `spacing` apart.
std::vector<double> Spread(double half, double spacing) {
  if (half <= 1e-9) return {0.0};
  const int n = static_cast<int>(std::ceil(2 * half / spacing)) + 1;
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(-half + 2 * half * i / (n - 1));
  return out;
}

// One joint of an arm follows its drive (mimic joints scaled and offset).
class DriveMotion : public SimTK::Motion::Custom::Implementation {
 public:
  DriveMotion(const ArmDrive* drive, int index, double multiplier, double offset)
      : drive_(drive), index_(index), multiplier_(multiplier), offset_(offset) {}
  Implementation* clone() const override { return new DriveMotion(*this); }
  SimTK::Motion::Level getLevel(const SimTK::State&) const override {
    return SimTK::Motion::Position;
  }
  void calcPrescribedPosition(const SimTK::State& s, int, SimTK::Real* q) const override {
    q[0] = multiplier_ * drive_->Joint(index_, s.getTime(), 0) + offset_;
  }
  void calcPrescribedPositionDot(const SimTK::State& s, int, SimTK::Real* qdot) const override {
    qdot[0] = multiplier_ * drive_->Joint(index_, s.getTime(), 1);
  }
  void calcPrescribedPositionDotDot(const SimTK::State& s, int,
                                    SimTK::Real* qdotdot) const override {
    qdotdot[0] = multiplier_ * drive_->Joint(index_, s.getTime(), 2);
  }

 private:
  const ArmDrive* drive_;
  int index_;
  double multiplier_;
  double offset_;
};

}  // namespace

std::vector<ContactSphere> SpheresInBox(const Eigen::Vector3d& size, const Pose& X_BG) {
  const double r = size.minCoeff() / 2;
  const Eigen::Vector3d inner = size / 2 - Eigen::Vector3d::Constant(r);
  std::vector<ContactSphere> out;
  for (double x : Spread(inner.x(), kSphereSpacing * r)) {
    for (double y : Spread(inner.y(), kSphereSpacing * r)) {
      for (double z : Spread(inner.z(), kSphereSpacing * r))
        out.push_back({X_BG * Eigen::Vector3d(x, y, z), r});
    }
  }
  return out;
}

std::vector<ContactSphere> SpheresInCylinder(double radius, double length, const Pose& X_BG,
                                             bool capped) {
  const double r = capped ? radius : std::min(radius, length / 2);
  const double half = capped ? length / 2 : length / 2 - r;
  std::vector<ContactSphere> out;
  for (double z : Spread(half, kSphereSpacing * r)) {
    out.push_back({X_BG * Eigen::Vector3d(0, 0, z), r});
    // A cylinder wider than it is long: rings of spheres out to its rim.
    for (double rho = radius - r; rho > r / 2; rho -= kSphereSpacing * r) {
      const int n = std::max(3, static_cast<int>(std::ceil(2 * M_PI * rho / (kSphereSpacing * r))));
      for (int k = 0; k < n; ++k) {
        const double phi = 2 * M_PI * k / n;
        out.push_back({X_BG * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z), r});
      }
    }
  }
  return out;
}

std::vector<std::vector<ContactSphere>> LinkSpheres(const RobotModel& model) {
  std::vector<std::vector<ContactSphere>> out(model.links().size());
  for (std::size_t l = 0; l < model.links().size(); ++l) {
    const auto& geoms = model.links()[l].collisions;
    for (const auto& g : geoms) {
      switch (g.kind) {
        case LinkGeometry::Kind::kSphere:
          out[l].push_back({g.X_LG.translation(), g.radius});
          break;
        case LinkGeometry::Kind::kBox: {
          const auto s = SpheresInBox(g.box_size, g.X_LG);
          out[l].insert(out[l].end(), s.begin(), s.end());
          break;
        }
        case LinkGeometry::Kind::kCylinder: {
          // The body of a capsule: spheres of the same radius close both ends.
          bool capped = true;
          for (double end : {-g.length / 2, g.length / 2}) {
            const Eigen::Vector3d c = g.X_LG * Eigen::Vector3d(0, 0, end);
            bool found = false;
            for (const auto& h : geoms) {
              found = found || (h.kind == LinkGeometry::Kind::kSphere &&
                                std::abs(h.radius - g.radius) < 1e-6 &&
                                (h.X_LG.translation() - c).norm() < 1e-4);
            }
            capped = capped && found;
          }
          const auto s = SpheresInCylinder(g.radius, g.length, g.X_LG, capped);
          out[l].insert(out[l].end(), s.begin(), s.end());
          break;
        }
      }
    }
  }
  return out;
}

struct Physics::Impl {
  PhysicsOptions options;
  double table_z = 0;
  std::vector<PhysicsArm> arms;
  long steps_before = 0;  // steps of the integrators of earlier builds
  long realizations_before = 0;

  // The system first: the subsystem handles below must go before it.
  std::unique_ptr<SimTK::MultibodySystem> system;
  std::unique_ptr<SimTK::SimbodyMatterSubsystem> matter;
  std::unique_ptr<SimTK::GeneralForceSubsystem> forces;
  std::unique_ptr<SimTK::ContactTrackerSubsystem> tracker;
  std::unique_ptr<SimTK::CompliantContactSubsystem> contact;
  std::unique_ptr<SimTK::RungeKuttaMersonIntegrator> integrator;
  std::unique_ptr<SimTK::TimeStepper> stepper;
  std::vector<SimTK::MobilizedBodyIndex> free_bodies;
  // Per arm, per link: the mobilized body carrying the link and the link in its frame.
  std::vector<std::vector<std::pair<SimTK::MobilizedBodyIndex, Pose>>> link_bodies;

  void Clear() {
    if (integrator) steps_before += integrator->getNumStepsTaken();
    if (integrator) realizations_before += integrator->getNumRealizations();
    stepper.reset();
    integrator.reset();
    contact.reset();
    tracker.reset();
    forces.reset();
    matter.reset();
    system.reset();
  }

  SimTK::ContactMaterial Material(double stiffness) const {
    return SimTK::ContactMaterial(stiffness, options.dissipation, options.static_friction,
                                  options.dynamic_friction, options.viscous_friction);
  }
  SimTK::ContactMaterial Material() const { return Material(options.stiffness); }
  SimTK::ContactMaterial TableMaterial() const { return Material(options.table_stiffness); }

  void BuildArm(std::size_t a, SimTK::ContactCliqueId arms_clique,
                const std::vector<bool>& contact) {
    const PhysicsArm& arm = arms[a];
    const RobotModel& model = *arm.model;
    auto& bodies = link_bodies[a];
    bodies.assign(model.links().size(), {SimTK::MobilizedBodyIndex(0), Pose::Identity()});
    // Arm bodies are prescribed, so their mass only has to be valid.
    const SimTK::Body::Rigid body(SimTK::MassProperties(1.0, SimTK::Vec3(0), SimTK::Inertia(0.01)));
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      const ModelLink& link = model.links()[l];
      if (link.parent < 0) {
        bodies[l] = {SimTK::GroundIndex, arm.X_WB};
      } else {
        const ModelJoint& j = model.joints()[link.joint];
        const auto [parent_index, X_PbP] = bodies[link.parent];
        SimTK::MobilizedBody& parent = matter->updMobilizedBody(parent_index);
        const Pose X_PbJ = X_PbP * j.X_PJ;
        if (j.type == ModelJoint::Type::kFixed) {
          bodies[l] = {parent_index, X_PbJ};
        } else if (j.type == ModelJoint::Type::kRevolute) {
          // A pin turns about z of its frames: align z with the joint's axis.
          const Pose R = AxisFrame(Eigen::Vector3d::UnitZ(), j.axis);
          SimTK::MobilizedBody::Pin pin(parent, ToSim(X_PbJ * R), body, ToSim(R));
          SimTK::Motion::Custom(pin, new DriveMotion(arm.drive, j.q_index, j.multiplier, j.offset));
          bodies[l] = {pin.getMobilizedBodyIndex(), Pose::Identity()};
        } else {
          // A slider moves along x of its frames.
          const Pose R = AxisFrame(Eigen::Vector3d::UnitX(), j.axis);
          SimTK::MobilizedBody::Slider slider(parent, ToSim(X_PbJ * R), body, ToSim(R));
          SimTK::Motion::Custom(slider,
                                new DriveMotion(arm.drive, j.q_index, j.multiplier, j.offset));
          bodies[l] = {slider.getMobilizedBodyIndex(), Pose::Identity()};
        }
      }
      if (!contact[l]) continue;
      const auto [index, X_BL] = bodies[l];
      SimTK::Body& b = matter->updMobilizedBody(index).updBody();
      for (const auto& s : (*arm.link_spheres)[l]) {
        SimTK::ContactSurface surface(SimTK::ContactGeometry::Sphere(s.radius), Material());
        surface.joinClique(arms_clique);
        b.addContactSurface(SimTK::Transform(ToSim(X_BL * s.p)), surface);
      }
    }
  }
};

Physics::Physics(const PhysicsOptions& options, double table_z, std::vector<PhysicsArm> arms)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->table_z = table_z;
  impl_->arms = std::move(arms);
  impl_->link_bodies.resize(impl_->arms.size());
}

Physics::~Physics() { impl_->Clear(); }

void Physics::Rebuild(const std::vector<FreeBody>& bodies, double t,
                      const std::vector<std::vector<bool>>& link_contact) {
  Impl& m = *impl_;
  m.Clear();
  m.system = std::make_unique<SimTK::MultibodySystem>();
  m.matter = std::make_unique<SimTK::SimbodyMatterSubsystem>(*m.system);
  m.forces = std::make_unique<SimTK::GeneralForceSubsystem>(*m.system);
  m.tracker = std::make_unique<SimTK::ContactTrackerSubsystem>(*m.system);
  m.contact = std::make_unique<SimTK::CompliantContactSubsystem>(*m.system, *m.tracker);
  m.contact->setTransitionVelocity(m.options.transition_velocity);
  SimTK::Force::UniformGravity(*m.forces, *m.matter, SimTK::Vec3(0, 0, -m.options.gravity));

  // Cliques: the arms never touch each other or the table (they are prescribed, so such
  // forces would change nothing); each body's spheres touch every other body's spheres but
  // not the table, which only its brick touches.
  const SimTK::ContactCliqueId arms_clique = SimTK::ContactSurface::createNewContactClique();
  SimTK::ContactSurface table(SimTK::ContactGeometry::HalfSpace(), m.TableMaterial());
  table.joinClique(arms_clique);
  std::vector<SimTK::ContactCliqueId> body_cliques;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    body_cliques.push_back(SimTK::ContactSurface::createNewContactClique());
    table.joinClique(body_cliques.back());
  }
  // Simbody's half-space is solid on x > 0 of its frame: turn x to point down.
  m.matter->Ground().updBody().addContactSurface(
      SimTK::Transform(SimTK::Rotation(SimTK::Pi / 2, SimTK::YAxis), SimTK::Vec3(0, 0, m.table_z)),
      table);
  // An arm that touches nothing needs no bodies: its motion is then only kinematics,
  // which the caller computes anyway.
  for (std::size_t a = 0; a < m.arms.size(); ++a) {
    const auto& contact = link_contact.at(a);
    if (std::find(contact.begin(), contact.end(), true) != contact.end())
      m.BuildArm(a, arms_clique, contact);
  }

  m.free_bodies.clear();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const FreeBody& fb = bodies[i];
    SimTK::Body::Rigid body(SimTK::MassProperties(
        fb.mass, SimTK::Vec3(0), SimTK::Inertia(ToSim(fb.inertia), SimTK::Vec3(0))));
    for (const auto& s : fb.geometry->spheres) {
      SimTK::ContactSurface surface(SimTK::ContactGeometry::Sphere(s.radius), m.Material());
      surface.joinClique(body_cliques[i]);
      // A held body does not touch the arm that holds it (nor any arm: see above).
      if (fb.held_arm >= 0) surface.joinClique(arms_clique);
      body.addContactSurface(SimTK::Transform(ToSim(s.p)), surface);
    }
    if (fb.geometry->has_brick) {
      body.addContactSurface(
          SimTK::Transform(),
          SimTK::ContactSurface(SimTK::ContactGeometry::Brick(ToSim(fb.geometry->brick_half)),
                                m.TableMaterial()));
    }
    SimTK::MobilizedBody::Free mobod(m.matter->Ground(), SimTK::Transform(), body,
                                     SimTK::Transform());
    m.free_bodies.push_back(mobod.getMobilizedBodyIndex());
    if (fb.held_arm >= 0) {
      const auto [index, X_BL] = m.link_bodies[fb.held_arm][fb.held_link];
      SimTK::Constraint::Weld(m.matter->updMobilizedBody(index), ToSim(X_BL * fb.X_LO), mobod,
                              SimTK::Transform());
    }
  }

  m.system->realizeTopology();
  SimTK::State state = m.system->getDefaultState();
  state.setTime(t);
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& mobod = m.matter->getMobilizedBody(m.free_bodies[i]);
    mobod.setQToFitTransform(state, ToSim(bodies[i].X_WO));
    mobod.setUToFitVelocity(state, SimTK::SpatialVec(ToSim(bodies[i].w_W), ToSim(bodies[i].v_W)));
  }
  m.integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(*m.system);
  m.integrator->setAccuracy(m.options.accuracy);
  m.stepper = std::make_unique<SimTK::TimeStepper>(*m.system, *m.integrator);
  m.stepper->initialize(state);
}

void Physics::StepTo(double t) {
  Impl& m = *impl_;
  if (!m.stepper) throw std::logic_error("Physics::StepTo before Rebuild");
  try {
    m.stepper->stepTo(t);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("Simbody integration failed: ") + e.what());
  }
}

void Physics::DriveChanged() {
  Impl& m = *impl_;
  if (!m.stepper) return;
  SimTK::State state = m.integrator->getState();
  state.invalidateAll(SimTK::Stage::Time);
  m.stepper->initialize(state);
}

double Physics::time() const {
  return impl_->integrator ? impl_->integrator->getState().getTime() : 0.0;
}

void Physics::Read(std::vector<FreeBody>& bodies) const {
  const Impl& m = *impl_;
  const SimTK::State& state = m.integrator->getState();
  for (std::size_t i = 0; i < bodies.size() && i < m.free_bodies.size(); ++i) {
    const auto& mobod = m.matter->getMobilizedBody(m.free_bodies[i]);
    bodies[i].X_WO = FromSim(mobod.getBodyTransform(state));
    const SimTK::SpatialVec& V = mobod.getBodyVelocity(state);
    bodies[i].w_W = FromSim(V[0]);
    bodies[i].v_W = FromSim(V[1]);
  }
}

Pose Physics::LinkPose(int arm, int link) const {
  const Impl& m = *impl_;
  SimTK::State state = m.integrator->getState();
  m.system->realize(state, SimTK::Stage::Position);
  const auto [index, X_BL] = m.link_bodies.at(arm).at(link);
  return FromSim(m.matter->getMobilizedBody(index).getBodyTransform(state)) * X_BL;
}

long Physics::realizations() const {
  return impl_->realizations_before +
         (impl_->integrator ? impl_->integrator->getNumRealizations() : 0);
}

long Physics::steps() const {
  return impl_->steps_before + (impl_->integrator ? impl_->integrator->getNumStepsTaken() : 0);
}

}  // namespace mrtmp::world::internal
