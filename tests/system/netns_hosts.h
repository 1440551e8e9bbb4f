#pragma once

// Hosts of their own for tests: network namespaces joined by a bridge (needs root).

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include <fmt/format.h>

namespace mrtmp::test {

// Runs a shell command; throws when it fails.
inline void Sh(const std::string& command) {
  if (std::system(command.c_str()) != 0) throw std::runtime_error("failed: " + command);
}

// Whether this process may make network namespaces: root of the machine, not only of a
// user namespace (deploy/run-isolated.sh maps a user to root in one).
inline bool CanMakeHosts() {
  const std::string probe = fmt::format("mrtmp-probe{}", ::getpid());
  if (std::system(("ip netns add " + probe + " 2>/dev/null").c_str()) != 0) return false;
  (void)std::system(("ip netns del " + probe + " 2>/dev/null").c_str());
  return true;
}

// Hosts of their own: network namespaces <p>-h1.. joined by a bridge in <p>-sw, host i at
// 10.231.0.i/24 on its eth0 (<p> is `tag` and the pid). Needs root. Gone with the object.
class Hosts {
 public:
  explicit Hosts(int n, const std::string& tag = "mf")
      : prefix_(fmt::format("{}{}", tag, ::getpid())), n_(n) {
    try {
      Sh(
          fmt::format("ip netns add {0}-sw && ip -n {0}-sw link set lo up && "
                      "ip -n {0}-sw link add br0 type bridge && ip -n {0}-sw link set br0 up",
                      prefix_));
      for (int i = 1; i <= n; ++i) {
        Sh(fmt::format(
            "ip netns add {0}-h{1} && ip -n {0}-h{1} link set lo up && "
            "ip link add {0}-p{1} type veth peer name {0}-e{1} && "
            "ip link set {0}-p{1} netns {0}-sw && ip link set {0}-e{1} netns {0}-h{1} && "
            "ip -n {0}-sw link set {0}-p{1} master br0 && ip -n {0}-sw link set {0}-p{1} up && "
            "ip -n {0}-h{1} link set {0}-e{1} name eth0 && "
            "ip -n {0}-h{1} addr add 10.231.0.{1}/24 dev eth0 && ip -n {0}-h{1} link set eth0 up",
            prefix_, i));
      }
    } catch (...) {
      Remove();
      throw;
    }
  }
  ~Hosts() { Remove(); }
  std::string Ns(int i) const { return fmt::format("{}-h{}", prefix_, i); }
  std::string Exec(int i) const { return "ip netns exec " + Ns(i); }
  static std::string Address(int i) { return fmt::format("10.231.0.{}", i); }
  // Host i's link at the bridge.
  void Link(int i, bool up) const {
    Sh(fmt::format("ip -n {0}-sw link set {0}-p{1} {2}", prefix_, i, up ? "up" : "down"));
  }

 private:
  void Remove() {
    for (int i = 1; i <= n_; ++i)
      (void)std::system(fmt::format("ip netns del {}-h{} 2>/dev/null", prefix_, i).c_str());
    (void)std::system(fmt::format("ip netns del {}-sw 2>/dev/null", prefix_).c_str());
  }
  std::string prefix_;
  int n_;
};

// A deployment file (see deploy/hosts/example.yaml) for `hosts`: host i is named
// roles[i - 1].first and runs roles[i - 1].second (e.g. "world, allocator"); the discovery
// server runs on host 1; `extra` holds more top-level keys.
inline std::string DeploymentYaml(const Hosts& hosts,
                                  const std::vector<std::pair<std::string, std::string>>& roles,
                                  const std::string& extra = "") {
  std::string yaml = "discovery: {host: " + roles.at(0).first + "}\n" + extra + "hosts:\n";
  for (std::size_t i = 0; i < roles.size(); ++i) {
    const int h = static_cast<int>(i) + 1;
    yaml += fmt::format("  - {{name: {}, address: {}, exec: {}, roles: [{}]}}\n", roles[i].first,
                        Hosts::Address(h), hosts.Exec(h), roles[i].second);
  }
  return yaml;
}

}  // namespace mrtmp::test
