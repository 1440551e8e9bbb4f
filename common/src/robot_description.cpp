#include "mrtmp/common/robot_description.h"

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include <urdf_parser/urdf_parser.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/yaml_field.h"

namespace mrtmp {

int RobotDescription::JointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

RobotDescription ParseRobotDescription(const std::string& urdf_text, const std::string& source) {
  // urdfdom prints its own diagnostics through console_bridge and returns null on failure.
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_text);
  if (!model) throw ConfigError(source, "", "", "not a valid URDF robot description");
  if (!model->getRoot()) throw ConfigError(source, "", "", "URDF has no root link");

  RobotDescription out;
  out.name = model->getName();
  out.source = source;
  out.urdf_text = urdf_text;

  std::function<void(const urdf::LinkConstSharedPtr&)> visit = [&](const auto& link) {
    for (const auto& joint : link->child_joints) {
      const std::string field = "joint '" + joint->name + "'";
      if (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC ||
          joint->type == urdf::Joint::CONTINUOUS) {
        if (!joint->mimic) {
          ActuatedJoint j;
          j.name = joint->name;
          j.parent_link = joint->parent_link_name;
          j.child_link = joint->child_link_name;
          j.type = joint->type == urdf::Joint::REVOLUTE    ? ActuatedJoint::Type::kRevolute
                   : joint->type == urdf::Joint::PRISMATIC ? ActuatedJoint::Type::kPrismatic
                                                           : ActuatedJoint::Type::kContinuous;
          if (j.type == ActuatedJoint::Type::kContinuous) {
            j.lower = -std::numeric_limits<double>::infinity();
            j.upper = std::numeric_limits<double>::infinity();
          } else {
            if (!joint->limits) throw ConfigError(source, field, "", "has no <limit>");
            j.lower = joint->limits->lower;
            j.upper = joint->limits->upper;
            if (!(j.lower <= j.upper)) {
              throw ConfigError(source, field + ".limit",
                                std::to_string(j.lower) + ".." + std::to_string(j.upper),
                                "lower limit above upper limit");
            }
          }
          if (joint->limits) {
            j.velocity = joint->limits->velocity;
            j.effort = joint->limits->effort;
          }
          if (joint->limits && !(j.velocity > 0)) {
            throw ConfigError(source, field + ".limit.velocity", std::to_string(j.velocity),
                              "must be positive");
          }
          out.joints.push_back(j);
        }
      } else if (joint->type != urdf::Joint::FIXED) {
        throw ConfigError(source, field, "", "unsupported joint type (floating or planar)");
      }
      visit(model->getLink(joint->child_link_name));
    }
  };
  visit(model->getRoot());
  for (const auto& [name, joint] : model->joints_) {
    if (!joint->mimic || joint->type != urdf::Joint::PRISMATIC) continue;
    for (auto& j : out.joints) {
      if (j.name == joint->mimic->joint_name)
        j.mimic_multipliers.push_back(joint->mimic->multiplier);
    }
  }
  if (out.joints.empty()) throw ConfigError(source, "", "", "URDF has no actuated joint");
  out.model = model;
  return out;
}

double GripperOpening(const RobotDescription& robot, const std::vector<double>& q) {
  double opening = 0;
  for (std::size_t i = 0; i < robot.joints.size() && i < q.size(); ++i) {
    const auto& j = robot.joints[i];
    if (j.type != ActuatedJoint::Type::kPrismatic) continue;
    opening += q[i];
    for (double m : j.mimic_multipliers) opening += m * q[i];
  }
  return opening;
}

std::string AccelerationLimitsPath(const std::string& urdf_path) {
  std::filesystem::path p(urdf_path);
  p.replace_extension(".limits.yaml");
  return p.string();
}

DynamicLimits LoadDynamicLimits(const std::string& yaml_path, const RobotDescription& robot) {
  const YamlField root = YamlField::Load(yaml_path);
  root.RejectUnknownKeys({"joints"});
  const YamlField joints = root["joints"];
  DynamicLimits out;
  bool any_jerk = false;
  for (const auto& j : robot.joints) {
    const YamlField f = joints[j.name];
    f.RejectUnknownKeys({"max_acceleration", "max_jerk"});
    out.max_acceleration.push_back(f["max_acceleration"].AsPositive());
    any_jerk = any_jerk || f.Has("max_jerk");
    out.max_jerk.push_back(f.Has("max_jerk") ? f["max_jerk"].AsPositive()
                                             : std::numeric_limits<double>::infinity());
  }
  if (!any_jerk) out.max_jerk.clear();
  return out;
}

RobotDescription LoadRobotDescription(const std::string& path) {
  return ParseRobotDescription(ReadFile(path), path);
}

}  // namespace mrtmp
