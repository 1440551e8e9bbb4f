#include "mrtmp/common/robot_description.h"

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include <fmt/format.h>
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

std::string RobotConfigPath(const std::string& urdf_path) {
  std::filesystem::path p(urdf_path);
  p.replace_extension(".yaml");
  return p.string();
}

std::string SrdfPath(const std::string& urdf_path) {
  std::filesystem::path p(urdf_path);
  p.replace_extension(".srdf");
  return p.string();
}

const RobotConfig& RobotDescription::Config() const {
  if (!config)
    throw ConfigError(source, "", "",
                      fmt::format("no robot YAML beside it ({}): the tool frame, the gripper and "
                                  "the acceleration limits come from there",
                                  RobotConfigPath(source)));
  return *config;
}

namespace {

// The actuated joints' names, the keys of a robot YAML's per-joint maps.
std::vector<std::string> JointNames(const RobotDescription& robot) {
  std::vector<std::string> names;
  for (const auto& j : robot.joints) names.push_back(j.name);
  return names;
}

}  // namespace

DynamicLimits ReadDynamicLimits(const YamlField& limits, const RobotDescription& robot) {
  DynamicLimits out;
  bool any_jerk = false;
  limits.RejectUnknownKeys(JointNames(robot));
  for (const auto& j : robot.joints) {
    const YamlField f = limits[j.name];
    f.RejectUnknownKeys({"max_acceleration", "max_jerk"});
    out.max_acceleration.push_back(f["max_acceleration"].AsPositive());
    any_jerk = any_jerk || f.Has("max_jerk");
    out.max_jerk.push_back(f.Has("max_jerk") ? f["max_jerk"].AsPositive()
                                             : std::numeric_limits<double>::infinity());
  }
  if (!any_jerk) out.max_jerk.clear();
  return out;
}

RobotConfig LoadRobotConfig(const std::string& path, const RobotDescription& robot) {
  return ParseRobotConfig(ReadFile(path), path, robot);
}

RobotConfig ParseRobotConfig(const std::string& text, const std::string& source,
                             const RobotDescription& robot) {
  const YamlField root = YamlField::Parse(text, source);
  root.RejectUnknownKeys(
      {"tool_frame", "hand_link", "gripper", "grasp_families", "ready", "limits"});
  RobotConfig c;
  c.source = source;
  const auto link = [&](const YamlField& f) {
    const std::string name = f.AsString();
    if (!robot.model->getLink(name)) f.Fail(fmt::format("{} has no such link", robot.source));
    return name;
  };
  c.tool_frame = link(root["tool_frame"]);
  c.hand_link = link(root["hand_link"]);
  const YamlField gripper = root["gripper"];
  gripper.RejectUnknownKeys({"joints", "open_width", "closed_width"});
  // The opening with every gripper joint at its upper limit.
  std::vector<double> q(robot.joints.size(), 0.0);
  for (const YamlField& f : gripper["joints"].Elements()) {
    const std::string name = f.AsString();
    const int j = robot.JointIndex(name);
    if (j < 0) f.Fail(fmt::format("{} has no such actuated joint", robot.source));
    if (robot.joints[j].type != ActuatedJoint::Type::kPrismatic)
      f.Fail("a gripper joint is prismatic (a linkage is modelled by its mimic fingers)");
    c.gripper_joints.push_back(name);
    q[j] = robot.joints[j].upper;
  }
  if (c.gripper_joints.empty()) gripper["joints"].Fail("a gripper has at least one joint");
  const double travel = GripperOpening(robot, q);
  c.open_width = gripper["open_width"].AsPositive();
  c.closed_width = gripper["closed_width"].AsDouble();
  if (c.open_width > travel + 1e-9)
    gripper["open_width"].Fail(fmt::format("beyond the fingers' travel in the URDF, {} m", travel));
  if (c.closed_width < 0 || c.closed_width >= c.open_width)
    gripper["closed_width"].Fail("not in [0, open_width)");
  for (const YamlField& f : root["grasp_families"].Elements()) {
    const std::string family = f.AsString();
    if (family != "side" && family != "top" && family != "lying")
      f.Fail("a grasp family is side, top or lying");
    for (const auto& seen : c.grasp_families)
      if (seen == family) f.Fail("listed twice");
    c.grasp_families.push_back(family);
  }
  if (c.grasp_families.empty()) root["grasp_families"].Fail("a hand supports at least one family");
  const YamlField ready = root["ready"];
  ready.RejectUnknownKeys(JointNames(robot));
  for (const auto& j : robot.joints) {
    const YamlField f = ready[j.name];
    const double v = f.AsDouble();
    if (v < j.lower - 1e-9 || v > j.upper + 1e-9)
      f.Fail(fmt::format("outside the joint's limits [{}, {}]", j.lower, j.upper));
    c.ready.push_back(v);
  }
  c.limits = ReadDynamicLimits(root["limits"], robot);
  return c;
}

void AddSemantics(RobotDescription& robot, const std::string& srdf_text,
                  const std::string& srdf_source, const std::string& config_text,
                  const std::string& config_source) {
  if (!srdf_text.empty()) {
    robot.srdf = ParseSrdf(srdf_text, srdf_source);
    CheckSrdfAgainst(*robot.srdf, robot);
    robot.srdf_text = srdf_text;
  }
  if (!config_text.empty()) {
    robot.config = ParseRobotConfig(config_text, config_source, robot);
    robot.config_text = config_text;
  }
}

RobotDescription LoadRobotDescription(const std::string& path) {
  RobotDescription robot = ParseRobotDescription(ReadFile(path), path);
  const std::string srdf = SrdfPath(path), yaml = RobotConfigPath(path);
  AddSemantics(robot, std::filesystem::exists(srdf) ? ReadFile(srdf) : "", srdf,
               std::filesystem::exists(yaml) ? ReadFile(yaml) : "", yaml);
  return robot;
}

}  // namespace mrtmp
