// Built into libmrtmp_vamp_bridge.so when CMake has MRTMP_VAMP_DIR (see vamp_bridge.h).
#include "vamp_bridge.h"

#include <chrono>

#include <vamp/collision/factory.hh>
#include <vamp/planning/rrtc.hh>
#include <vamp/planning/simplify.hh>
#include <vamp/planning/validate.hh>
#include <vamp/random/halton.hh>
#include <vamp/robots/panda.hh>

namespace {

using Robot = vamp::robots::Panda;
constexpr std::size_t kRake = vamp::FloatVectorWidth;
using EnvironmentInput = vamp::collision::Environment<float>;
using EnvironmentVector = vamp::collision::Environment<vamp::FloatVector<kRake>>;
using Rrtc = vamp::planning::RRTC<Robot, kRake, Robot::resolution>;

Robot::Configuration ToConfiguration(const mrtmp::bench::VampConfiguration& q) {
  Robot::ConfigurationArray a{};
  for (std::size_t i = 0; i < Robot::dimension; ++i) a[i] = static_cast<float>(q[i]);
  return Robot::Configuration(a);
}

}  // namespace

extern "C" __attribute__((visibility("default"))) bool mrtmp_have_vamp() { return true; }

extern "C" __attribute__((visibility("default"))) void mrtmp_vamp_solve(
    const std::vector<mrtmp::bench::VampObstacle>* obstacles,
    const mrtmp::bench::VampConfiguration* start, const mrtmp::bench::VampConfiguration* goal,
    mrtmp::bench::VampResult* out) {
  using Clock = std::chrono::steady_clock;
  EnvironmentInput environment;
  for (const auto& o : *obstacles) {
    const Eigen::Vector3f c(o.centre[0], o.centre[1], o.centre[2]);
    const Eigen::Quaternionf r(o.quaternion_xyzw[3], o.quaternion_xyzw[0], o.quaternion_xyzw[1],
                               o.quaternion_xyzw[2]);
    if (o.box) {
      const Eigen::Vector3f half(o.size[0] / 2, o.size[1] / 2, o.size[2] / 2);
      environment.cuboids.emplace_back(vamp::collision::factory::cuboid::eigen_rot(c, r, half));
    } else {
      environment.cylinders.emplace_back(
          vamp::collision::factory::cylinder::center::eigen_rot(c, r, o.radius, o.length));
    }
  }
  environment.sort();
  const EnvironmentVector env(environment);
  *out = {};
  const auto s = ToConfiguration(*start), g = ToConfiguration(*goal);
  out->start_valid = vamp::planning::validate_motion<Robot, kRake, 1>(s, s, env);
  out->goal_valid = vamp::planning::validate_motion<Robot, kRake, 1>(g, g, env);
  if (!out->start_valid || !out->goal_valid) return;
  auto rng = std::make_shared<vamp::rng::Halton<Robot>>();
  const vamp::planning::RRTCSettings settings;
  const auto t0 = Clock::now();
  const auto planned = Rrtc::solve(s, g, env, settings, rng);
  out->planning_us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
  if (planned.path.size() == 0) return;
  const auto t1 = Clock::now();
  const auto simple = vamp::planning::simplify<Robot, kRake, Robot::resolution>(
      planned.path, env, vamp::planning::SimplifySettings{}, rng);
  out->simplify_us = std::chrono::duration<double, std::micro>(Clock::now() - t1).count();
  out->solved = true;
  for (const auto& c : simple.path) {
    const auto a = c.to_array();
    mrtmp::bench::VampConfiguration q{};
    for (std::size_t i = 0; i < Robot::dimension; ++i) q[i] = a[i];
    out->path.push_back(q);
  }
}
