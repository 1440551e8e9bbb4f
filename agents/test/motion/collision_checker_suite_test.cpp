// The CollisionChecker suite, run by every implementation that models obstacles (FCL, and
// the sphere checker on each instruction set this CPU runs) for every robot model.
#include "collision_checker_suite.h"
#include "mrtmp/motion/sphere_checker.h"

namespace mrtmp::motion::test {
namespace {

const NamedFactory kFcl{
    "Fcl",
    [](std::shared_ptr<const RobotModel> model, const Pose& X_WB,
       const std::vector<Obstacle>& obstacles) -> std::unique_ptr<CollisionChecker> {
      return std::make_unique<FclChecker>(model, X_WB, obstacles);
    }};

std::vector<NamedFactory> Implementations() {
  std::vector<NamedFactory> out{kFcl};
  for (SimdIsa isa : {SimdIsa::kPortable, SimdIsa::kAvx2, SimdIsa::kAvx512}) {
    if (!SimdIsaAvailable(isa)) continue;
    out.push_back({std::string("Spheres_") + SimdIsaName(isa),
                   [isa](std::shared_ptr<const RobotModel> model, const Pose& X_WB,
                         const std::vector<Obstacle>& obstacles) -> std::unique_ptr<CollisionChecker> {
                     SphereCheckerOptions o;
                     o.isa = isa;
                     return std::make_unique<SphereChecker>(model, X_WB, obstacles, o);
                   }});
  }
  return out;
}

// Every implementation, for every robot model of deploy/robots.
std::vector<SuiteCase> Cases() {
  std::vector<SuiteCase> out;
  for (const auto& robot : RobotModelNames())
    for (const auto& f : Implementations()) out.push_back({robot, f});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Checkers, CollisionCheckerSuite, ::testing::ValuesIn(Cases()),
                         [](const auto& info) {
                           return info.param.robot + "_" + info.param.factory.name;
                         });

}  // namespace
}  // namespace mrtmp::motion::test
