#include "mrtmp/motion/sphere_checker.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>

#include "mrtmp/motion/primitives.h"
#include "sphere_kernel.h"

namespace mrtmp::motion {
namespace {

// m added to every robot and held sphere: covers the kernels' float rounding (about
// 1e-7 m at a metre from the origin) many times over.
constexpr double kFloatMargin = 1e-5;

kernel::Frame ToFrame(const Pose& X) {
  kernel::Frame f;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) f.R[3 * r + c] = static_cast<float>(X.linear()(r, c));
    f.t[r] = static_cast<float>(X.translation()[r]);
  }
  return f;
}

struct Ball {
  Eigen::Vector3d p;
  double r;
  double overshoot = 0;  // how far it may reach beyond the geometry it covers
};

// Appends `balls` to the kernel's `out` and bounds them: [begin, end) and a sphere
// (cx, cy, cz, r) about their mean that holds them all (a kernel Group or Cluster).
template <typename Bounded>
void AppendBounded(const std::vector<Ball>& balls, std::vector<kernel::Sphere>& out, Bounded& k) {
  k.begin = static_cast<int>(out.size());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Ball& b : balls) c += b.p / static_cast<double>(balls.size());
  double r = 0;
  for (const Ball& b : balls) {
    r = std::max(r, (b.p - c).norm() + b.r);
    out.push_back({float(b.p.x()), float(b.p.y()), float(b.p.z()), float(b.r)});
  }
  k.end = static_cast<int>(out.size());
  k.cx = float(c.x());
  k.cy = float(c.y());
  k.cz = float(c.z());
  k.r = float(r + kFloatMargin);
}

}  // namespace

const char* SimdIsaName(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kPortable:
      return "portable";
    case SimdIsa::kAvx2:
      return "avx2";
    case SimdIsa::kAvx512:
      return "avx512";
  }
  return "?";
}

bool SimdIsaAvailable(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::kPortable:
      return true;
    case SimdIsa::kAvx2:
#if defined(__x86_64__)
      return kernel::BuiltAvx2() && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
    case SimdIsa::kAvx512:
#if defined(__x86_64__)
      return kernel::BuiltAvx512() && __builtin_cpu_supports("avx512f") &&
             __builtin_cpu_supports("avx512dq");
#else
      return false;
#endif
  }
  return false;
}

SimdIsa DefaultSimdIsa() {
  if (const char* env = std::getenv("MRTMP_SIMD")) {
    for (SimdIsa isa : {SimdIsa::kPortable, SimdIsa::kAvx2, SimdIsa::kAvx512}) {
      if (std::strcmp(env, SimdIsaName(isa)) == 0 && SimdIsaAvailable(isa)) return isa;
    }
  }
  for (SimdIsa isa : {SimdIsa::kAvx512, SimdIsa::kAvx2}) {
    if (SimdIsaAvailable(isa)) return isa;
  }
  return SimdIsa::kPortable;
}

int SimdLanes(SimdIsa isa) { return isa == SimdIsa::kAvx512 ? 16 : 8; }

struct SphereChecker::Impl {
  Pose X_WB;
  SphereCheckerOptions options;
  std::vector<Obstacle> obstacles;
  struct Held {
    std::string id;
    int link;
    std::vector<CoverSphere> spheres;  // in the link frame
    std::set<int> touching;
  };
  std::vector<Held> held;
  struct Other {
    std::string name;                       // "<arm>/<link>"
    std::vector<Ball> balls;                // in W
  };
  std::map<std::string, std::vector<Other>> others;  // by arm

  // Built from the above:
  kernel::Model km;
  // The same with every robot, held and other-arm sphere shrunk by its overshoot (and
  // the float margin): a state whose shrunk spheres touch an obstacle is in collision
  // for the exact geometry too, for each sphere lies within its overshoot of a convex
  // primitive. Between the two lies the band where the exact checker decides.
  kernel::Model deep;
  // The same with every robot and held sphere grown by options.screen, made when first
  // needed after a Build (IsMotionValid's screen).
  mutable std::optional<kernel::Model> screen;
  mutable std::optional<Eigen::VectorXd> radii;  // MotionRadii, made when first needed
  mutable std::vector<char> hits;                // the screen's, scratch
  // Per self pair of km, the q entries of the joints between its two links: only they
  // move the two apart.
  std::vector<std::vector<int>> pair_joints;

  static std::vector<int> JointsBetween(const RobotModel& model, int a, int b) {
    std::vector<int> out;
    const std::vector<int> ca = model.Chain(a), cb = model.Chain(b);
    std::size_t common = 0;
    while (common < ca.size() && common < cb.size() && ca[common] == cb[common]) ++common;
    for (const std::vector<int>* chain : {&ca, &cb}) {
      for (std::size_t i = common; i < chain->size(); ++i) {
        const int joint = model.links()[(*chain)[i]].joint;
        if (joint >= 0 && model.joints()[joint].q_index >= 0)
          out.push_back(model.joints()[joint].q_index);
      }
    }
    return out;
  }
  std::unique_ptr<FclChecker> exact;  // null: no exact decision (SphereCheckerOptions)
  struct GroupInfo {
    std::string name;
    int link;
    std::vector<Ball> spheres;  // padded, in the link frame
    const std::set<int>* touching = nullptr;  // a held object's: links it may touch
  };
  std::vector<GroupInfo> groups;
  std::vector<std::string> cluster_names;
  std::vector<Primitive> primitives;  // the obstacles, for Collisions' exact distances
  kernel::BatchFn batch = nullptr;
  int lanes = 8;
  // Scratch, aligned for the widest registers.
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  mutable std::unique_ptr<float, Free> scratch;
  mutable std::vector<float> qbuf;

  void Build(const RobotModel& model, const SphereModel& spheres, const AllowedCollisions& allowed) {
    kernel::Model m;
    pair_joints.clear();
    m.num_q = model.num_q();
    m.X_WB = ToFrame(X_WB);
    for (const ModelLink& l : model.links()) {
      kernel::Link k;
      k.parent = l.parent;
      k.X_PJ = ToFrame(Pose::Identity());
      if (l.joint >= 0) {
        const ModelJoint& j = model.joints()[l.joint];
        k.X_PJ = ToFrame(j.X_PJ);
        k.type = j.type == ModelJoint::Type::kFixed ? 0 : j.type == ModelJoint::Type::kRevolute ? 1 : 2;
        k.q_index = j.q_index;
        k.multiplier = static_cast<float>(j.multiplier);
        k.offset = static_cast<float>(j.offset);
        const Eigen::Vector3d a = j.axis.normalized();
        k.z_axis = (a - Eigen::Vector3d::UnitZ()).norm() < 1e-12;
        Eigen::Matrix3d K;
        K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
        const Eigen::Matrix3d K2 = K * K;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) {
            k.K[3 * r + c] = static_cast<float>(K(r, c));
            k.K2[3 * r + c] = static_cast<float>(K2(r, c));
          }
          k.axis[r] = static_cast<float>(a[r]);
        }
      }
      m.links.push_back(k);
    }
    const double pad = options.padding + kFloatMargin;
    groups.clear();
    for (int l = 0; l < spheres.num_links(); ++l) {
      if (spheres.link(l).empty()) continue;
      GroupInfo g{model.links()[l].name, l, {}, nullptr};
      for (const auto& s : spheres.link(l)) g.spheres.push_back({s.p, s.radius + pad, s.overshoot});
      groups.push_back(std::move(g));
    }
    const std::size_t n_robot = groups.size();
    for (const Held& h : held) {
      GroupInfo g{h.id, h.link, {}, &h.touching};
      for (const auto& s : h.spheres) g.spheres.push_back({s.p, s.radius + pad, s.overshoot});
      groups.push_back(std::move(g));
    }
    for (const GroupInfo& g : groups) {
      kernel::Group k;
      k.link = g.link;
      AppendBounded(g.spheres, m.spheres, k);
      m.groups.push_back(k);
    }
    for (std::size_t i = 0; i < groups.size(); ++i) {
      for (std::size_t j = i + 1; j < groups.size(); ++j) {
        const GroupInfo& a = groups[i];
        const GroupInfo& b = groups[j];
        if (a.link == b.link) continue;
        if (i < n_robot && j < n_robot && (!options.self_collision || allowed.Allowed(a.link, b.link)))
          continue;
        if ((a.touching && a.touching->count(b.link)) || (b.touching && b.touching->count(a.link)))
          continue;
        m.self_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
        pair_joints.push_back(JointsBetween(model, a.link, b.link));
      }
    }
    primitives.clear();
    for (const Obstacle& o : obstacles) {
      Primitive prim;
      prim.X_WP = o.X_WO;
      if (o.shape.kind == Shape::Kind::kBox) {
        prim.kind = Primitive::Kind::kBox;
        prim.half = o.shape.box_size / 2;
      } else {
        prim.kind = Primitive::Kind::kCylinder;
        prim.radius = o.shape.radius;
        prim.half_length = o.shape.length / 2;
      }
      primitives.push_back(prim);
      const Eigen::Vector3d c = o.X_WO.translation();
      if (o.shape.kind == Shape::Kind::kBox) {
        kernel::Box b;
        const Eigen::Matrix3d Rt = o.X_WO.linear().transpose();
        for (int r = 0; r < 3; ++r) {
          b.c[r] = float(c[r]);
          b.e[r] = float(o.shape.box_size[r] / 2);
          for (int k = 0; k < 3; ++k) b.Rt[3 * r + k] = float(Rt(r, k));
        }
        m.boxes.push_back(b);
      } else {
        kernel::Cylinder y;
        const Eigen::Vector3d a = o.X_WO.linear().col(2);
        for (int r = 0; r < 3; ++r) {
          y.c[r] = float(c[r]);
          y.a[r] = float(a[r]);
        }
        y.r = float(o.shape.radius);
        y.h = float(o.shape.length / 2);
        m.cylinders.push_back(y);
      }
    }
    BuildBounds(m);
    cluster_names.clear();
    for (const auto& [arm, links] : others) {
      for (const Other& o : links) {
        if (o.balls.empty()) continue;
        kernel::Cluster k;
        AppendBounded(o.balls, m.balls, k);
        m.clusters.push_back(k);
        cluster_names.push_back(o.name);
      }
    }
    deep = m;
    std::size_t k = 0;
    const auto shrink = [](kernel::Sphere& s, double overshoot) {
      s.r = std::max(0.0f, s.r - static_cast<float>(overshoot + 2 * kFloatMargin));
    };
    for (const GroupInfo& g : groups)
      for (const Ball& b : g.spheres) shrink(deep.spheres[k++], b.overshoot);
    k = 0;
    for (const auto& [arm, links] : others)
      for (const Other& o : links)
        for (const Ball& b : o.balls) shrink(deep.balls[k++], b.overshoot + kFloatMargin);
    km = std::move(m);
    screen.reset();
    radii.reset();
    const std::size_t floats = kernel::ScratchFloats(km, 16);
    scratch.reset(static_cast<float*>(std::aligned_alloc(64, ((floats * 4 + 63) / 64) * 64)));
  }

  // The obstacles' bounds, in rows a kernel compares a lane's worth at a time.
  static void BuildBounds(kernel::Model& m) {
    // Each obstacle's box in W: only for finding where it goes.
    std::vector<kernel::Aabb> bounds;
    m.bound_balls.clear();
    for (const kernel::Box& b : m.boxes) {
      m.bound_balls.push_back(
          {b.c[0], b.c[1], b.c[2],
           std::sqrt(b.e[0] * b.e[0] + b.e[1] * b.e[1] + b.e[2] * b.e[2]) * 1.0001f});
      kernel::Aabb a;
      for (int k = 0; k < 3; ++k) {
        // |R| e, R the box's rotation (the transpose of Rt).
        const float ext = std::abs(b.Rt[k]) * b.e[0] + std::abs(b.Rt[3 + k]) * b.e[1] +
                          std::abs(b.Rt[6 + k]) * b.e[2];
        a.lo[k] = b.c[k] - ext;
        a.hi[k] = b.c[k] + ext;
      }
      bounds.push_back(a);
    }
    for (const kernel::Cylinder& y : m.cylinders) {
      m.bound_balls.push_back({y.c[0], y.c[1], y.c[2], std::sqrt(y.r * y.r + y.h * y.h) * 1.0001f});
      kernel::Aabb a;
      for (int k = 0; k < 3; ++k) {
        const float ext = std::abs(y.a[k]) * y.h + y.r * std::sqrt(std::max(0.0f, 1 - y.a[k] * y.a[k]));
        a.lo[k] = y.c[k] - ext;
        a.hi[k] = y.c[k] + ext;
      }
      bounds.push_back(a);
    }
    // Slots: the large obstacles (a table, a wall) first, then the others in Morton order
    // of their centres over x and y, so that a block holds neighbours.
    constexpr float kLarge = 0.3f, kCell = 0.02f;
    const int n = static_cast<int>(bounds.size());
    std::vector<int> large, small;
    for (int o = 0; o < n; ++o) {
      const kernel::Aabb& a = bounds[o];
      (a.hi[0] - a.lo[0] > kLarge || a.hi[1] - a.lo[1] > kLarge ? large : small).push_back(o);
    }
    const auto morton = [&](int o) {
      const kernel::Aabb& a = bounds[o];
      std::uint64_t code = 0;
      for (int k = 0; k < 2; ++k) {
        const float c = (a.lo[k] + a.hi[k]) / 2;
        const auto v = static_cast<std::uint32_t>(std::clamp(c / kCell + 32768.0f, 0.0f, 65535.0f));
        for (int b = 0; b < 16; ++b) code |= std::uint64_t{(v >> b) & 1u} << (2 * b + k);
      }
      return code;
    };
    std::stable_sort(small.begin(), small.end(),
                     [&](int a, int b) { return morton(a) < morton(b); });
    m.bounds_order.clear();
    for (const auto* part : {&large, &small}) {
      m.bounds_order.insert(m.bounds_order.end(), part->begin(), part->end());
      m.bounds_order.resize(
          (m.bounds_order.size() + kernel::kBlock - 1) / kernel::kBlock * kernel::kBlock, -1);
    }
    m.bounds_stride = static_cast<int>(m.bounds_order.size());
    const int blocks = m.bounds_stride / kernel::kBlock;
    m.blocks_stride = (blocks + 15) / 16 * 16;
    m.bounds_soa.assign(6 * static_cast<std::size_t>(m.bounds_stride), 0.0f);
    m.blocks_soa.assign(6 * static_cast<std::size_t>(m.blocks_stride), 0.0f);
    // Rows lo x, y, z, hi x, y, z; an empty bound (lo above hi) touches nothing.
    const auto set = [](std::vector<float>& rows, int stride, int i, const float* lo,
                        const float* hi) {
      for (int k = 0; k < 3; ++k) {
        rows[k * stride + i] = lo[k];
        rows[(3 + k) * stride + i] = hi[k];
      }
    };
    const float empty_lo[3] = {1e30f, 1e30f, 1e30f}, empty_hi[3] = {-1e30f, -1e30f, -1e30f};
    for (int b = 0; b < m.blocks_stride; ++b) {
      float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
      for (int i = b * kernel::kBlock; i < (b + 1) * kernel::kBlock && i < m.bounds_stride; ++i) {
        const int o = m.bounds_order[i];
        if (o < 0) {
          set(m.bounds_soa, m.bounds_stride, i, empty_lo, empty_hi);
          continue;
        }
        const kernel::Aabb& a = bounds[o];
        set(m.bounds_soa, m.bounds_stride, i, a.lo, a.hi);
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], a.lo[k]);
          hi[k] = std::max(hi[k], a.hi[k]);
        }
      }
      set(m.blocks_soa, m.blocks_stride, b, lo, hi);
    }
  }

  // Whether state q is in collision: the spheres; where only they touch, the shrunk
  // spheres; where only the full ones touch, the exact checker (when there is one).
  bool Collides(const Eigen::VectorXd& q) const {
    qbuf.resize(q.size());
    for (int j = 0; j < q.size(); ++j) qbuf[j] = static_cast<float>(q[j]);
    if (kernel::CheckPortable1(km, qbuf.data(), true, scratch.get()) == 0) return false;
    if (!exact || kernel::CheckPortable1(deep, qbuf.data(), true, scratch.get()) != 0) return true;
    return !exact->IsStateValid(q);
  }

  // Of the lanes `hit` of the batch in qbuf (states state(l)), those in collision: the
  // shrunk spheres, then the exact checker for the lanes in between. `first`: return once
  // one is found.
  template <typename State>
  std::uint32_t Decide(std::uint32_t hit, int n, const State& state, bool first) const {
    if (!exact || hit == 0) return hit;
    const std::uint32_t sure = batch(deep, qbuf.data(), first, scratch.get()) & hit;
    if (first && sure) return sure;
    std::uint32_t out = sure;
    for (int l = 0; l < n; ++l) {
      if (!(hit >> l & 1u) || (sure >> l & 1u)) continue;
      if (!exact->IsStateValid(state(l))) {
        out |= 1u << l;
        if (first) return out;
      }
    }
    return out;
  }

  // States 0..n-1 (n <= lanes; the rest repeat the last) in one batch of `model`;
  // joint(l, j) is joint j of state l.
  template <typename Joint>
  std::uint32_t Batch(int n, const Joint& joint, bool first,
                      const kernel::Model* model = nullptr) const {
    const int nq = km.num_q;
    qbuf.resize(static_cast<std::size_t>(nq) * lanes);
    for (int l = 0; l < lanes; ++l) {
      for (int j = 0; j < nq; ++j) qbuf[j * lanes + l] = static_cast<float>(joint(std::min(l, n - 1), j));
    }
    return batch(model ? *model : km, qbuf.data(), first, scratch.get());
  }

  kernel::Model& Screen() const {
    if (!screen) {
      screen = km;
      // Float rounding (forward kinematics in float) is left room.
      const float grow = static_cast<float>(options.screen + 2 * kFloatMargin);
      for (kernel::Sphere& s : screen->spheres) s.r += grow;
      for (kernel::Group& g : screen->groups) g.r += grow;
      screen->self_margin.assign(screen->self_pairs.size(), 0.0f);
    }
    return *screen;
  }

  // The walk q0 -> q1 of n steps, screened: its states k steps apart (and the last) on
  // the screen model, and only the states nearest those that touch walked on km. A
  // screened state that touches and is in collision on km itself ends the check at once.
  bool ScreenedRake(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, int n, int k,
                    long long& checks) const {
    const int coarse = (n + k - 1) / k;  // screened states 0..coarse at steps min(c k, n)
    const auto at = [&](int c) { return std::min(c * k, n); };
    std::vector<char>& touched = hits;
    touched.assign(coarse + 1, 0);
    const int rounds = (coarse + 1 + lanes - 1) / lanes;
    for (int round = 0; round < rounds; ++round) {
      const int used = std::min(lanes, (coarse - round) / rounds + 1);
      checks += used;
      const auto joint = [&](int l, int j) {
        return q0[j] + (q1[j] - q0[j]) * (static_cast<double>(at(round + l * rounds)) / n);
      };
      const std::uint32_t hit = Batch(used, joint, false, &*screen);
      if (hit == 0) continue;
      // These are states of the walk too: one in collision for sure (without the exact
      // checker: its spheres touch; with it: its shrunk spheres do) ends the check.
      std::uint32_t sure = Batch(used, joint, true) & hit;
      if (sure && exact) sure &= batch(deep, qbuf.data(), true, scratch.get());
      if (sure) return false;
      for (int l = 0; l < used; ++l) touched[round + l * rounds] = hit >> l & 1u;
    }
    for (int c = 0; c <= coarse; ++c) {
      if (!touched[c]) continue;
      int last = c;
      while (last < coarse && touched[last + 1]) ++last;
      const int lo = std::max(0, at(c) - (k + 1) / 2);
      const int hi = std::min(n, at(last) + (k + 1) / 2);
      if (!Rake(q0, q1, n, lo, hi, km, true, checks)) return false;
      c = last;
    }
    return true;
  }

  // The rake over the states q0 + (q1 - q0) i / n, i = lo..hi, of `model`: true when none is
  // in collision (the exact checker deciding near contact when `decide`).
  bool Rake(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, int n, int lo, int hi,
            const kernel::Model& model, bool decide, long long& checks) const {
    // Lane l walks its own stretch of the segment, all lanes a step at a time.
    const int span = hi - lo;
    const int rounds = (span + 1 + lanes - 1) / lanes;
    for (int round = 0; round < rounds; ++round) {
      // Lanes whose state of this round lies on the segment (the last lanes may not).
      const int used = std::min(lanes, (span - round) / rounds + 1);
      checks += used;
      const auto joint = [&](int l, int j) {
        return q0[j] + (q1[j] - q0[j]) * (static_cast<double>(lo + round + l * rounds) / n);
      };
      // With the exact checker every lane that touches is decided, so the kernel reports
      // all of them (no early exit); without it the first touch ends the segment.
      const bool exact_here = decide && exact;
      const std::uint32_t hit = Batch(used, joint, !exact_here, &model);
      if (hit == 0) continue;
      if (!exact_here) return false;
      const auto state = [&](int l) -> Eigen::VectorXd {
        return q0 + (q1 - q0) * (static_cast<double>(lo + round + l * rounds) / n);
      };
      if (Decide(hit, used, state, true) != 0) return false;
    }
    return true;
  }
};

SphereChecker::SphereChecker(std::shared_ptr<const RobotModel> model, const Pose& X_WB,
                             std::vector<Obstacle> obstacles, SphereCheckerOptions options,
                             const AllowedCollisions* allowed,
                             std::shared_ptr<const SphereModel> spheres)
    : impl_(std::make_unique<Impl>()),
      model_(std::move(model)),
      spheres_(spheres ? std::move(spheres)
                       : std::make_shared<const SphereModel>(*model_, options.max_overshoot)),
      // Pairs within the spheres' reach of touching in nearly every state are touching by
      // construction for the spheres too.
      allowed_(allowed ? *allowed
                       : AllowedCollisions::Default(*model_, options.padding + options.max_overshoot)),
      isa_(options.isa.value_or(DefaultSimdIsa())) {
  if (!SimdIsaAvailable(isa_)) {
    throw std::invalid_argument(std::string("SphereChecker: this CPU or build has no ") +
                                SimdIsaName(isa_));
  }
  impl_->X_WB = X_WB;
  impl_->options = options;
  impl_->obstacles = std::move(obstacles);
  impl_->lanes = SimdLanes(isa_);
  impl_->batch = isa_ == SimdIsa::kAvx512 ? kernel::CheckAvx512
                 : isa_ == SimdIsa::kAvx2 ? kernel::CheckAvx2
                                          : kernel::CheckPortable8;
  if (options.exact_near_contact) {
    FclCheckerOptions fo;
    fo.padding = options.padding;
    fo.self_collision = options.self_collision;
    impl_->exact = std::make_unique<FclChecker>(model_, X_WB, impl_->obstacles, fo, &allowed_);
  }
  impl_->Build(*model_, *spheres_, allowed_);
}

SphereChecker::SphereChecker(const SphereChecker& other)
    : WorldChecker(),
      impl_(std::make_unique<Impl>()),
      model_(other.model_),
      spheres_(other.spheres_),
      allowed_(other.allowed_),
      isa_(other.isa_),
      check_limits_(other.check_limits_) {
  impl_->X_WB = other.impl_->X_WB;
  impl_->options = other.impl_->options;
  impl_->obstacles = other.impl_->obstacles;
  impl_->held = other.impl_->held;
  impl_->others = other.impl_->others;
  impl_->lanes = other.impl_->lanes;
  impl_->batch = other.impl_->batch;
  if (other.impl_->exact) impl_->exact = std::make_unique<FclChecker>(*other.impl_->exact);
  impl_->Build(*model_, *spheres_, allowed_);
}

SphereChecker::~SphereChecker() = default;

int SphereChecker::num_q() const { return model_->num_q(); }

std::unique_ptr<CollisionChecker> SphereChecker::Clone() const {
  return std::make_unique<SphereChecker>(*this);
}

bool SphereChecker::IsStateValid(const Eigen::VectorXd& q) const {
  ++checks_;
  if (q.size() != model_->num_q() || !q.allFinite()) return false;
  if (check_limits_ && !model_->WithinLimits(q)) return false;
  return !impl_->Collides(q);
}

void SphereChecker::AreStatesValid(const std::vector<Eigen::VectorXd>& states,
                                   std::vector<char>& valid) const {
  valid.assign(states.size(), 0);
  std::vector<int> todo;  // the states worth the kernel
  for (std::size_t i = 0; i < states.size(); ++i) {
    const auto& q = states[i];
    if (q.size() == model_->num_q() && q.allFinite() && (!check_limits_ || model_->WithinLimits(q)))
      todo.push_back(static_cast<int>(i));
  }
  checks_ += static_cast<long long>(states.size());
  const int lanes = impl_->lanes;
  for (std::size_t b = 0; b < todo.size(); b += lanes) {
    const int n = static_cast<int>(std::min<std::size_t>(lanes, todo.size() - b));
    const std::uint32_t hit = impl_->Decide(
        impl_->Batch(n, [&](int l, int j) { return states[todo[b + l]][j]; }, false), n,
        [&](int l) -> const Eigen::VectorXd& { return states[todo[b + l]]; }, false);
    for (int l = 0; l < n; ++l) valid[todo[b + l]] = (hit >> l & 1u) == 0;
  }
}

bool SphereChecker::IsMotionValid(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                  double max_step) const {
  const int nq = model_->num_q();
  if (q0.size() != nq || q1.size() != nq || !q0.allFinite() || !q1.allFinite()) return false;
  // Within the limits at both ends, the segment is (the limits are a box).
  if (check_limits_ && (!model_->WithinLimits(q0) || !model_->WithinLimits(q1))) return false;
  const int n = StepsFor(q0, q1, max_step);
  const Impl& m = *impl_;
  // The screen: states k steps apart with the spheres grown by `screen`. A step moves any
  // point at most `step` (the motion radii); every state of the walk asked for lies within
  // k * step / 2 <= screen of a screened one, so its spheres lie inside the grown ones.
  // Only the states nearest a screened state that touches need the walk asked for.
  if (m.options.screen > 0) {
    // The radii bound the motion while each prismatic joint stays within the travel of its
    // limits (RobotModel::MotionRadii); one beyond it (limits unchecked) puts the points
    // below it farther from the joints above, by the excess: they move that much more per
    // rad of any of them.
    double excess = 0;
    for (const ModelJoint& j : model_->joints()) {
      if (check_limits_ || j.type != ModelJoint::Type::kPrismatic || j.q_index < 0) continue;
      const auto& limits = model_->description().joints[j.q_index];
      const double travel = std::max(std::abs(limits.lower), std::abs(limits.upper));
      const double far = std::max(std::abs(q0[j.q_index]), std::abs(q1[j.q_index]));
      excess += std::abs(j.multiplier) * std::max(0.0, far - travel);
    }
    const Eigen::VectorXd dq = (q1 - q0).cwiseAbs();
    const double turn = excess * dq.sum();
    if (!m.radii) m.radii = MotionRadii();
    const double step = (m.radii->dot(dq) + turn) / n;
    const int k = step > 0 ? static_cast<int>(std::min(2 * m.options.screen / step, 1e6)) : n;
    if (k >= 2) {
      // A state of the walk and its nearest screened one are at most k / 2 steps apart;
      // the spheres of a self pair move apart only by the joints between them.
      kernel::Model& screen = m.Screen();
      const Eigen::VectorXd moved = m.radii->cwiseProduct(dq) * (std::min(k, n) / (2.0 * n));
      for (std::size_t p = 0; p < m.pair_joints.size(); ++p) {
        // Float room as the growth's, and what a prismatic joint's excess adds.
        double apart = 2 * kFloatMargin + turn * std::min(k, n) / (2.0 * n);
        for (int j : m.pair_joints[p]) apart += moved[j];
        screen.self_margin[p] = static_cast<float>(apart - 2 * (m.options.screen + 2 * kFloatMargin));
      }
      return m.ScreenedRake(q0, q1, n, k, checks_);
    }
  }
  return m.Rake(q0, q1, n, 0, n, m.km, true, checks_);
}

std::vector<CollisionPair> SphereChecker::Collisions(const Eigen::VectorXd& q) const {
  std::vector<CollisionPair> out = SpherePairs(q);
  if (impl_->exact && !out.empty()) return impl_->exact->Collisions(q);
  return out;
}

void SphereChecker::set_check_limits(bool check) {
  check_limits_ = check;
  if (impl_->exact) impl_->exact->set_check_limits(check);
}

std::vector<CollisionPair> SphereChecker::SpherePairs(const Eigen::VectorXd& q) const {
  std::vector<CollisionPair> out;
  if (q.size() != model_->num_q() || !q.allFinite()) return out;
  std::vector<Pose> X_BL;
  model_->ForwardKinematics(q, X_BL);
  const Impl& m = *impl_;
  std::vector<std::vector<Ball>> placed;
  std::vector<Ball> bounds;  // each group's, as the kernel's
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    const Pose X_WL = m.X_WB * X_BL[m.groups[g].link];
    std::vector<Ball> w;
    for (const Ball& b : m.groups[g].spheres) w.push_back({X_WL * b.p, b.r});
    placed.push_back(std::move(w));
    const kernel::Group& k = m.km.groups[g];
    bounds.push_back({X_WL * Eigen::Vector3d(k.cx, k.cy, k.cz), k.r + 1e-6});
  }
  const auto add = [&](const std::string& a, const std::string& b, double depth) {
    for (auto& p : out) {
      if (p.a == a && p.b == b) {
        p.depth = std::max(p.depth, depth);
        return;
      }
    }
    out.push_back({a, b, depth});
  };
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    // Only what the group's bound reaches, as in the kernel.
    for (std::size_t i = 0; i < m.obstacles.size(); ++i) {
      const Obstacle& o = m.obstacles[i];
      if (PointDistance(m.primitives[i], bounds[g].p) >= bounds[g].r) continue;
      for (const Ball& s : placed[g]) {
        const double d = PointDistance(m.primitives[i], s.p);
        if (d < s.r) add(m.groups[g].name, o.id, s.r - d);
      }
    }
    for (std::size_t c = 0; c < m.km.clusters.size(); ++c) {
      const kernel::Cluster& k = m.km.clusters[c];
      if ((Eigen::Vector3d(k.cx, k.cy, k.cz) - bounds[g].p).norm() >= k.r + bounds[g].r) continue;
      for (int b = k.begin; b < k.end; ++b) {
        const kernel::Sphere& B = m.km.balls[b];
        for (const Ball& s : placed[g]) {
          const double d = (Eigen::Vector3d(B.x, B.y, B.z) - s.p).norm();
          if (d < s.r + B.r) add(m.groups[g].name, m.cluster_names[c], s.r + B.r - d);
        }
      }
    }
  }
  for (const auto& [a, b] : m.km.self_pairs) {
    for (const Ball& x : placed[a]) {
      for (const Ball& y : placed[b]) {
        const double d = (x.p - y.p).norm();
        if (d < x.r + y.r) add(m.groups[a].name, m.groups[b].name, x.r + y.r - d);
      }
    }
  }
  return out;
}

Eigen::VectorXd SphereChecker::MotionRadii() const {
  Eigen::VectorXd radii = model_->MotionRadii();
  for (const auto& h : impl_->held) {
    double extent = 0;
    for (const auto& s : h.spheres) extent = std::max(extent, s.p.norm() + s.radius);
    GrowMotionRadii(*model_, h.link, extent + impl_->options.padding, radii);
  }
  return radii;
}

void SphereChecker::Attach(const std::string& id, const Shape& shape, const std::string& link,
                           const Pose& X_LO, const std::vector<std::string>& touching) {
  const int l = model_->LinkIndex(link);
  if (l < 0) throw std::invalid_argument("SphereChecker::Attach: no link " + link);
  Impl::Held h{id, l, CoverShape(shape, X_LO, impl_->options.max_overshoot), {}};
  for (const auto& t : touching) {
    const int k = model_->LinkIndex(t);
    if (k < 0) throw std::invalid_argument("SphereChecker::Attach: no link " + t);
    h.touching.insert(k);
  }
  auto& held = impl_->held;
  held.erase(std::remove_if(held.begin(), held.end(), [&](const auto& x) { return x.id == id; }),
             held.end());
  held.push_back(std::move(h));
  if (impl_->exact) impl_->exact->Attach(id, shape, link, X_LO, touching);
  impl_->Build(*model_, *spheres_, allowed_);
}

void SphereChecker::Detach(const std::string& id) {
  auto& held = impl_->held;
  held.erase(std::remove_if(held.begin(), held.end(), [&](const auto& x) { return x.id == id; }),
             held.end());
  if (impl_->exact) impl_->exact->Detach(id);
  impl_->Build(*model_, *spheres_, allowed_);
}

void SphereChecker::AddRobotObstacle(const std::string& name, const RobotModel& model,
                                     const Pose& X_WB, const Eigen::VectorXd& q) {
  // This robot's own model (another arm of the same kind): its spheres, made once.
  std::shared_ptr<const SphereModel> own;
  if (&model == model_.get()) own = spheres_;
  const SphereModel& spheres = own ? *own : *(own = std::make_shared<const SphereModel>(
                                                  model, impl_->options.max_overshoot));
  std::vector<Pose> X_BL;
  model.ForwardKinematics(q, X_BL);
  std::vector<Impl::Other> links;
  for (int l = 0; l < spheres.num_links(); ++l) {
    Impl::Other o{name + "/" + model.links()[l].name, {}};
    for (const auto& s : spheres.link(l))
      o.balls.push_back({X_WB * X_BL[l] * s.p, s.radius, s.overshoot});
    links.push_back(std::move(o));
  }
  impl_->others[name] = std::move(links);
  if (impl_->exact) impl_->exact->AddRobotObstacle(name, model, X_WB, q);
  impl_->Build(*model_, *spheres_, allowed_);
}

void SphereChecker::SetObstacles(std::vector<Obstacle> obstacles) {
  if (impl_->exact) impl_->exact->SetObstacles(obstacles);
  impl_->obstacles = std::move(obstacles);
  impl_->Build(*model_, *spheres_, allowed_);
}

double SphereChecker::worst_overshoot() const {
  double w = spheres_->worst_overshoot();
  for (const auto& h : impl_->held)
    for (const auto& s : h.spheres) w = std::max(w, s.overshoot);
  return w + kFloatMargin;
}

}  // namespace mrtmp::motion
