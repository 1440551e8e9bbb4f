#include "mrtmp/agents/feasibility_oracle.h"

#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"

namespace mrtmp::agents {

ArmDynamics ArmDynamicLimits(const RobotModel& model) {
  const DynamicLimits& d = model.description().Config().limits;
  ArmDynamics out;
  out.max_acceleration = Eigen::Map<const Eigen::VectorXd>(
      d.max_acceleration.data(), static_cast<Eigen::Index>(d.max_acceleration.size()));
  out.max_jerk = Eigen::Map<const Eigen::VectorXd>(d.max_jerk.data(),
                                                   static_cast<Eigen::Index>(d.max_jerk.size()));
  return out;
}

FeasibilityOracle::FeasibilityOracle(const Scene& scene, MotionLayerOptions options)
    : scene_(scene) {
  for (const auto& r : scene_.robots) {
    const std::string urdf = r.description_path.empty()
                                 ? ResolveDataUri(r.description, {}).string()
                                 : r.description_path.string();
    auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
    layers_[r.id] = std::make_unique<MotionLayer>(model, r, ArmDynamicLimits(*model), options);
    models_[r.id] = std::move(model);
  }
  // Each arm sees the others in their own shape.
  const std::map<std::string, std::shared_ptr<const RobotModel>> all(models_.begin(),
                                                                     models_.end());
  for (auto& [id, layer] : layers_) layer->SetArmModels(all);
}

FeasibilityOracle::~FeasibilityOracle() = default;

WorldSnapshot FeasibilityOracle::Alone(const std::string& object) const {
  WorldSnapshot w;
  w.scene = scene_;
  // Off the tables go all movable objects but this one; what stands elsewhere (set down
  // in a safe region) stays and keeps its slot.
  std::erase_if(w.scene.objects, [&](const SceneObject& o) {
    return o.id != object && w.scene.TableUnder(o.X_WO.translation().head<2>()) != nullptr;
  });
  w.scene.targets = {object};
  for (const auto& o : w.scene.objects) {
    const bool on_table = w.scene.TableUnder(o.X_WO.translation().head<2>()) != nullptr;
    w.status[o.id] = on_table ? ObjectStatus::kOnTable : ObjectStatus::kInSafeRegion;
  }
  for (const auto& r : scene_.robots) {
    const RobotModel& model = *models_.at(r.id);
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.num_q());
    for (int j = 0; j < model.num_q() && j < static_cast<int>(r.initial_joints.size()); ++j)
      q[j] = r.initial_joints[j];
    w.arms[r.id] = q;
  }
  return w;
}

ReachVerdict FeasibilityOracle::Check(const std::string& robot, const std::string& object) {
  ReachVerdict v;
  v.robot = robot;
  v.target = object;
  const auto layer = layers_.find(robot);
  if (layer == layers_.end()) {
    v.reason = fmt::format("no robot '{}' in the scene", robot);
    return v;
  }
  if (!scene_.FindObject(object)) {
    v.reason = fmt::format("no object '{}' in the scene", object);
    return v;
  }
  MotionLayer& m = *layer->second;
  WorldSnapshot w = Alone(object);
  const QueryResult pick = m.PlanPick(w, object);
  v.plans += pick.plans;
  v.planning_s += pick.planning_s;
  if (pick.status != QueryStatus::kPlanned) {
    v.reason = "pick: " + pick.detail;
    return v;
  }
  // In the hand at the end of the lift, as the world would have it.
  const SceneRobot& self = m.self();
  const Eigen::VectorXd& q = pick.motion.path.back();
  const int tool = m.model().LinkIndex(m.options().tool_link);
  w.arms[robot] = q;
  w.held = object;
  w.status[object] = ObjectStatus::kHeld;
  for (auto& o : w.scene.objects) {
    if (o.id == object) o.X_WO = self.X_WB * m.model().LinkPose(q, tool) * pick.X_TO;
  }
  const QueryResult place = m.PlanPlace(w, object, pick.X_TO, std::nullopt, false);
  v.plans += place.plans;
  v.planning_s += place.planning_s;
  if (place.status != QueryStatus::kPlanned) {
    v.reason = "place: " + place.detail;
    return v;
  }
  v.feasible = true;
  v.angle = pick.angle;
  v.slot = place.slot;
  return v;
}

TargetReach FeasibilityOracle::CheckTarget(const std::string& object) {
  TargetReach t;
  t.target = object;
  std::vector<std::string> reasons;
  for (const auto& r : scene_.robots) {
    ReachVerdict v = Check(r.id, object);
    t.feasible = t.feasible || v.feasible;
    if (!v.feasible) reasons.push_back(r.id + ": " + v.reason);
    t.robots.push_back(std::move(v));
  }
  if (!t.feasible) {
    t.reason = reasons.empty() ? "no robot in the scene" : fmt::format("{}", fmt::join(reasons, "; "));
  }
  return t;
}

std::vector<TargetReach> FeasibilityOracle::CheckTargets() {
  std::vector<TargetReach> out;
  for (const auto& t : scene_.targets) out.push_back(CheckTarget(t));
  return out;
}

}  // namespace mrtmp::agents
