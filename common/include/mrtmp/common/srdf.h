#pragma once

/// @file
/// A robot's SRDF (MoveIt's Semantic Robot Description Format): its planning groups, end
/// effectors and the link pairs whose collisions are disabled. Read with tinyxml2 (Debian
/// packages no SRDF library); the disabled pairs join the allowed set the collision
/// checkers compute (motion::AllowedCollisions::Default takes the union).

#include <string>
#include <utility>
#include <vector>

namespace mrtmp {

struct RobotDescription;

struct Srdf {
  /// A planning group: links, joints, chains (base link to tip link) and groups it names.
  struct Group {
    std::string name;
    std::vector<std::string> links;
    std::vector<std::string> joints;
    std::vector<std::pair<std::string, std::string>> chains;
    std::vector<std::string> subgroups;
  };
  struct EndEffector {
    std::string name;
    std::string parent_link;   ///< the link it hangs from
    std::string group;         ///< the group of its links
    std::string parent_group;  ///< empty when the file gives none
  };
  /// A pair of links whose contact is never a collision, and the file's reason.
  struct DisabledPair {
    std::string link1, link2, reason;
  };

  std::string source;  ///< file it came from
  std::string robot;   ///< the <robot name>
  std::vector<Group> groups;
  std::vector<EndEffector> end_effectors;
  std::vector<DisabledPair> disabled;

  /// The group named so, or null.
  const Group* FindGroup(const std::string& name) const;
};

/// Parses SRDF text. Throws ConfigError naming `source`, the element and the value when
/// the XML is malformed, an element lacks a required attribute, or an end effector names
/// a group the file does not define.
Srdf ParseSrdf(const std::string& text, const std::string& source);

/// Throws ConfigError when `srdf` names a link or joint that `robot` does not have, or
/// was written for a robot of another name.
void CheckSrdfAgainst(const Srdf& srdf, const RobotDescription& robot);

/// Reads and parses a file; throws ConfigError naming it.
Srdf LoadSrdf(const std::string& path);

}  // namespace mrtmp
