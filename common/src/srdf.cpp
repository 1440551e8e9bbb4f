#include "mrtmp/common/srdf.h"

#include <set>

#include <fmt/format.h>
#include <tinyxml2.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/robot_description.h"

namespace mrtmp {

namespace {

// The attribute, or a ConfigError naming the element (with its line) and the attribute.
std::string Required(const tinyxml2::XMLElement& e, const char* attribute,
                     const std::string& source, const std::string& where) {
  const char* v = e.Attribute(attribute);
  if (!v || !*v)
    throw ConfigError(
        source, fmt::format("{}.{}", where, attribute), "",
        fmt::format("line {}: <{}> has no '{}'", e.GetLineNum(), e.Name(), attribute));
  return v;
}

}  // namespace

const Srdf::Group* Srdf::FindGroup(const std::string& name) const {
  for (const auto& g : groups)
    if (g.name == name) return &g;
  return nullptr;
}

Srdf ParseSrdf(const std::string& text, const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw ConfigError(
        source, "", "",
        fmt::format("not valid XML: line {}: {}", doc.ErrorLineNum(), doc.ErrorStr()));
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "robot")
    throw ConfigError(source, "", root ? root->Name() : "", "an SRDF's root element is <robot>");
  Srdf out;
  out.source = source;
  out.robot = Required(*root, "name", source, "robot");
  for (const auto* e = root->FirstChildElement("group"); e; e = e->NextSiblingElement("group")) {
    Srdf::Group g;
    g.name = Required(*e, "name", source, "group");
    const std::string where = "group '" + g.name + "'";
    for (const auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string kind = c->Name();
      if (kind == "link") {
        g.links.push_back(Required(*c, "name", source, where + ".link"));
      } else if (kind == "joint") {
        g.joints.push_back(Required(*c, "name", source, where + ".joint"));
      } else if (kind == "chain") {
        g.chains.emplace_back(Required(*c, "base_link", source, where + ".chain"),
                              Required(*c, "tip_link", source, where + ".chain"));
      } else if (kind == "group") {
        g.subgroups.push_back(Required(*c, "name", source, where + ".group"));
      } else {
        throw ConfigError(source, where, kind,
                          fmt::format("line {}: a group holds <link>, <joint>, <chain> or <group>",
                                      c->GetLineNum()));
      }
    }
    if (out.FindGroup(g.name)) throw ConfigError(source, "group", g.name, "defined twice");
    out.groups.push_back(std::move(g));
  }
  for (const auto* e = root->FirstChildElement("end_effector"); e;
       e = e->NextSiblingElement("end_effector")) {
    Srdf::EndEffector ee;
    ee.name = Required(*e, "name", source, "end_effector");
    const std::string where = "end_effector '" + ee.name + "'";
    ee.parent_link = Required(*e, "parent_link", source, where);
    ee.group = Required(*e, "group", source, where);
    if (const char* pg = e->Attribute("parent_group")) ee.parent_group = pg;
    out.end_effectors.push_back(std::move(ee));
  }
  for (const auto* e = root->FirstChildElement("disable_collisions"); e;
       e = e->NextSiblingElement("disable_collisions")) {
    Srdf::DisabledPair p;
    p.link1 = Required(*e, "link1", source, "disable_collisions");
    p.link2 = Required(*e, "link2", source, "disable_collisions");
    if (const char* r = e->Attribute("reason")) p.reason = r;
    out.disabled.push_back(std::move(p));
  }
  // Groups and end effectors name groups of this file.
  for (const auto& g : out.groups)
    for (const auto& s : g.subgroups)
      if (!out.FindGroup(s))
        throw ConfigError(source, "group '" + g.name + "'.group", s, "no such group in this file");
  for (const auto& ee : out.end_effectors) {
    if (!out.FindGroup(ee.group))
      throw ConfigError(source, "end_effector '" + ee.name + "'.group", ee.group,
                        "no such group in this file");
    if (!ee.parent_group.empty() && !out.FindGroup(ee.parent_group))
      throw ConfigError(source, "end_effector '" + ee.name + "'.parent_group", ee.parent_group,
                        "no such group in this file");
  }
  return out;
}

void CheckSrdfAgainst(const Srdf& srdf, const RobotDescription& robot) {
  std::set<std::string> links, joints;
  for (const auto& [name, link] : robot.model->links_) links.insert(name);
  for (const auto& [name, joint] : robot.model->joints_) joints.insert(name);
  if (srdf.robot != robot.name)
    throw ConfigError(srdf.source, "robot.name", srdf.robot,
                      fmt::format("the URDF ({}) describes '{}'", robot.source, robot.name));
  const auto link = [&](const std::string& field, const std::string& name) {
    if (!links.count(name))
      throw ConfigError(srdf.source, field, name, fmt::format("{} has no such link", robot.source));
  };
  for (const auto& g : srdf.groups) {
    const std::string where = "group '" + g.name + "'";
    for (const auto& l : g.links) link(where + ".link", l);
    for (const auto& j : g.joints)
      if (!joints.count(j))
        throw ConfigError(srdf.source, where + ".joint", j,
                          fmt::format("{} has no such joint", robot.source));
    for (const auto& [base, tip] : g.chains) {
      link(where + ".chain.base_link", base);
      link(where + ".chain.tip_link", tip);
    }
  }
  for (const auto& ee : srdf.end_effectors)
    link("end_effector '" + ee.name + "'.parent_link", ee.parent_link);
  for (const auto& p : srdf.disabled) {
    link("disable_collisions.link1", p.link1);
    link("disable_collisions.link2", p.link2);
  }
}

Srdf LoadSrdf(const std::string& path) { return ParseSrdf(ReadFile(path), path); }

}  // namespace mrtmp
