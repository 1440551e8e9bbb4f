// Loads the installed Panda, puts a box in front of it and asks both collision checkers
// and the planner: the arm at its ready pose is free, with its hand in the box it is not,
// and a motion around the box is planned. Exit 0 only when all of that holds.
#include <iostream>
#include <memory>

#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"
#include "mrtmp/common/robot_model.h"
#include "mrtmp/motion/fcl_checker.h"
#include "mrtmp/motion/planner.h"
#include "mrtmp/motion/sphere_checker.h"

int main() {
  using namespace mrtmp;
  const std::string urdf = ResolveDataUri("mrtmp://robots/panda.urdf", {}).string();
  auto model = std::make_shared<const RobotModel>(LoadRobotDescription(urdf));
  Eigen::VectorXd ready(model->num_q());
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.04;
  // The hand of the ready pose, and a box around it there.
  std::vector<Pose> X_BL;
  model->ForwardKinematics(ready, X_BL);
  const Eigen::Vector3d hand = X_BL[model->LinkIndex("panda_hand")].translation();
  std::vector<motion::Obstacle> obstacles = {
      {"box", Shape::Box(0.1, 0.1, 0.1), Pose(Eigen::Translation3d(hand))}};
  motion::FclChecker fcl(model, Pose::Identity(), {});
  motion::SphereChecker spheres(model, Pose::Identity(), {});
  motion::FclChecker blocked(model, Pose::Identity(), obstacles);
  bool ok = fcl.IsStateValid(ready) && spheres.IsStateValid(ready) && !blocked.IsStateValid(ready);
  Eigen::VectorXd left = ready, right = ready;
  left[0] = -1.2;
  right[0] = 1.2;
  // Joint 1 alone from left to right sweeps the hand through the box: planned around it.
  motion::MotionPlanner planner(
      model, std::make_unique<motion::SphereChecker>(model, Pose::Identity(), obstacles),
      "panda_hand_tcp");
  const motion::PlanResult plan = planner.Plan({left, right, std::nullopt, 5.0});
  ok = ok && plan.status == motion::PlanStatus::kSolved && plan.path.size() > 2 &&
       blocked.IsStateValid(plan.path[1]);
  std::cout << (ok ? "ok" : "FAILED") << ": " << model->num_q() << " joints, plan "
            << motion::PlanStatusName(plan.status) << " with " << plan.path.size() << " states\n";
  return ok ? 0 : 1;
}
