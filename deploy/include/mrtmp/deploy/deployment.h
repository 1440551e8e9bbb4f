#pragma once

/// \file
/// A deployment: which host runs which role of a run, and how the roles find each other
/// across hosts (a Fast DDS discovery server; UDP; no multicast, no shared memory). Read
/// from a deployment file (YAML, see deploy/hosts/example.yaml); `mrtmp run --deployment`
/// starts a run that way and `mrtmp deploy units` writes systemd units for it.

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mrtmp::deploy {

struct DeploymentHost {
  std::string name;
  std::string address;  ///< IPv4 address the other hosts reach this one at
  /// The command that runs a command on this host, as words, e.g. {"ssh", "table"} or
  /// {"ip", "netns", "exec", "h1"}; empty: the machine mrtmp runs on.
  std::vector<std::string> exec;
  /// "world", "allocator" or "agent <robot id>".
  std::vector<std::string> roles;
};

/// Where files are on every host (the same paths on each).
struct DeploymentPaths {
  std::string bin_dir = "/usr/local/bin";    ///< mrtmp-world, mrtmp-allocator, mrtmp-agent
  std::string config_dir = "/etc/mrtmp";     ///< the profile and the scene, as units read them
  std::string state_dir = "/var/lib/mrtmp";  ///< reports and journals written by the units
  /// From Debian's fastdds-tools.
  std::string discovery_server = "/usr/bin/fast-discovery-server";
};

struct Deployment {
  std::string file;            ///< where it was read from (for error messages)
  std::optional<int> domain;   ///< DDS domain of the run (the units': 0 when not given)
  std::string discovery_host;  ///< the host that runs the discovery server
  int discovery_port = 11811;
  DeploymentPaths paths;
  std::vector<DeploymentHost> hosts;
  std::string scene;  ///< the world's scene file (resolved against the file's directory)
  /// Options given to each role by its unit, beside those the units set: by "world",
  /// "allocator", "agent".
  std::map<std::string, std::vector<std::string>> args;

  /// The host that runs `role` ("world", "allocator", "agent r1"); nullptr: none.
  const DeploymentHost* HostOf(const std::string& role) const;
  const DeploymentHost& Host(const std::string& name) const;  ///< precondition: it exists
  /// Robot ids of the agents, in file order.
  std::vector<std::string> Agents() const;
};

/// Reads and checks a deployment file: known keys only, host names and robot ids plain
/// names, IPv4 addresses, absolute paths, exactly one world and one allocator, every role
/// on one host, at least one agent, every host running a role or the discovery server.
/// Throws ConfigError naming the file, field and value.
Deployment LoadDeployment(const std::string& path);

/// The multi-host participant profile for `d`: `template_xml` (deploy/qos/multihost.xml)
/// with its discovery server's locator set to the discovery host's address and port.
/// Throws ConfigError naming `template_file` when the template has no such locator.
std::string MultihostProfile(const Deployment& d, const std::string& template_xml,
                             const std::string& template_file);

/// MultihostProfile from the installed template, DataDir()/qos/multihost.xml.
std::string MultihostProfile(const Deployment& d);

/// The command that starts the discovery server, without the host's exec prefix.
std::vector<std::string> DiscoveryServerCommand(const Deployment& d);

/// systemd units for every host, by path relative to the output directory: for each host
/// "<host>/multihost.xml" (`profile_xml`), its role units "<host>/mrtmp-world.service",
/// "<host>/mrtmp-allocator.service", "<host>/mrtmp-agent@.service" (a template whose
/// instance is the robot id), "<host>/mrtmp-discovery.service" on the discovery host, and
/// "<host>/install.sh", which installs that host's files and starts its units. The units
/// run the roles as `mrtmp run` does: restarted when a signal kills them (on-abnormal),
/// reports and journals in paths.state_dir, the profile and the scene from
/// paths.config_dir, and each role's `args` from the file.
std::map<std::string, std::string> SystemdUnits(const Deployment& d,
                                                const std::string& profile_xml);

}  // namespace mrtmp::deploy
