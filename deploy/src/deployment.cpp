#include "mrtmp/deploy/deployment.h"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/common/error.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/common/yaml_field.h"

namespace mrtmp::deploy {

namespace fs = std::filesystem;

namespace {

// Host names and robot ids name files and units: letters, digits, '_', '-', '.', not
// starting with '.'.
bool PlainName(const std::string& s) {
  return !s.empty() && s[0] != '.' && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

// The multihost.xml template's discovery server locator.
const std::string kTemplateLocator = "<address>10.203.1.1</address><port>11811</port>";

// One word of a unit's ExecStart or of install.sh: systemd splits on spaces and expands
// '%' and '$', a shell much more; only plain words pass.
std::string UnitWord(const std::string& w, const std::string& file) {
  const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_./:=@+,-", c);
  });
  if (!plain) {
    throw ConfigError(file, "a path or an option of a unit", w,
                      "units take plain words only: letters, digits and _ . / : = @ + , -");
  }
  return w;
}

std::string Words(const std::vector<std::string>& words, const std::string& file) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    out += UnitWord(w, file);
  }
  return out;
}

}  // namespace

const DeploymentHost* Deployment::HostOf(const std::string& role) const {
  for (const auto& h : hosts) {
    if (std::find(h.roles.begin(), h.roles.end(), role) != h.roles.end()) return &h;
  }
  return nullptr;
}

const DeploymentHost& Deployment::Host(const std::string& name) const {
  for (const auto& h : hosts) {
    if (h.name == name) return h;
  }
  throw std::logic_error("no host " + name);
}

std::vector<std::string> Deployment::Agents() const {
  std::vector<std::string> out;
  for (const auto& h : hosts) {
    for (const auto& r : h.roles) {
      if (r.rfind("agent ", 0) == 0) out.push_back(r.substr(6));
    }
  }
  return out;
}

Deployment LoadDeployment(const std::string& path) {
  const YamlField root = YamlField::Load(path);
  root.RejectUnknownKeys({"domain", "discovery", "paths", "hosts", "scene", "args"});
  Deployment d;
  d.file = path;
  if (root.Has("domain")) {
    const long long domain = root["domain"].AsInt();
    if (domain < 0 || domain > 232) root["domain"].Fail("a DDS domain is 0 to 232");
    d.domain = static_cast<int>(domain);
  }
  const YamlField discovery = root["discovery"];
  discovery.RejectUnknownKeys({"host", "port"});
  d.discovery_host = discovery["host"].AsString();
  if (discovery.Has("port")) {
    const long long port = discovery["port"].AsInt();
    if (port < 1024 || port > 65535) discovery["port"].Fail("a UDP port from 1024 to 65535");
    d.discovery_port = static_cast<int>(port);
  }
  if (root.Has("paths")) {
    const YamlField p = root["paths"];
    p.RejectUnknownKeys({"bin_dir", "config_dir", "state_dir", "discovery_server"});
    for (auto [key, field] :
         {std::pair{"bin_dir", &d.paths.bin_dir}, std::pair{"config_dir", &d.paths.config_dir},
          std::pair{"state_dir", &d.paths.state_dir},
          std::pair{"discovery_server", &d.paths.discovery_server}}) {
      if (!p.Has(key)) continue;
      *field = p[key].AsString();
      if (!fs::path(*field).is_absolute()) p[key].Fail("an absolute path (units need one)");
    }
  }
  if (root.Has("scene")) {
    d.scene = ResolveDataUri(root["scene"].AsString(), fs::path(path).parent_path()).string();
  }
  if (root.Has("args")) {
    const YamlField a = root["args"];
    a.RejectUnknownKeys({"world", "allocator", "agent"});
    for (const auto& key : a.Keys()) d.args[key] = a[key].AsStrings();
  }
  std::set<std::string> names, addresses, roles;
  const YamlField hosts = root["hosts"];
  if (hosts.size() == 0) hosts.Fail("list at least one host");
  for (const YamlField& h : hosts.Elements()) {
    h.RejectUnknownKeys({"name", "address", "exec", "roles"});
    DeploymentHost host;
    host.name = h["name"].AsString();
    if (!PlainName(host.name)) h["name"].Fail("a host name of letters, digits, '_', '-', '.'");
    if (!names.insert(host.name).second) h["name"].Fail("two hosts have this name");
    host.address = h["address"].AsString();
    in_addr parsed{};
    if (::inet_pton(AF_INET, host.address.c_str(), &parsed) != 1) {
      h["address"].Fail("an IPv4 address, like 192.168.10.2");
    }
    if (!addresses.insert(host.address).second) h["address"].Fail("two hosts have this address");
    if (h.Has("exec")) {
      // A list of words, or one string split at spaces like --launch-prefix.
      const YamlField e = h["exec"];
      if (e.IsSequence()) {
        host.exec = e.AsStrings();
      } else {
        std::istringstream words(e.AsString());
        for (std::string w; words >> w;) host.exec.push_back(w);
      }
    }
    for (const YamlField& r : h["roles"].Elements()) {
      const std::string role = r.AsString();
      const bool agent = role.rfind("agent ", 0) == 0 && PlainName(role.substr(6));
      if (role != "world" && role != "allocator" && !agent) {
        r.Fail("a role is world, allocator or 'agent <robot id>'");
      }
      if (!roles.insert(role).second) r.Fail("this role is listed twice");
      host.roles.push_back(role);
    }
    d.hosts.push_back(std::move(host));
  }
  for (const char* role : {"world", "allocator"}) {
    if (!roles.count(role)) hosts.Fail(fmt::format("no host runs the {}", role));
  }
  if (!names.count(d.discovery_host)) {
    discovery["host"].Fail(fmt::format("not one of the hosts ({})", fmt::join(names, ", ")));
  }
  if (d.Agents().empty()) hosts.Fail("no host runs an agent");
  for (std::size_t i = 0; i < d.hosts.size(); ++i) {
    if (d.hosts[i].roles.empty() && d.hosts[i].name != d.discovery_host) {
      hosts[i]["roles"].Fail("a host runs at least one role, or the discovery server");
    }
  }
  return d;
}

std::string MultihostProfile(const Deployment& d, const std::string& template_xml,
                             const std::string& template_file) {
  const std::size_t at = template_xml.find(kTemplateLocator);
  if (at == std::string::npos) {
    throw ConfigError(template_file, "RemoteServer metatrafficUnicastLocatorList", "",
                      "expected the template's locator " + kTemplateLocator);
  }
  std::string xml = template_xml;
  xml.replace(at, kTemplateLocator.size(),
              fmt::format("<address>{}</address><port>{}</port>", d.Host(d.discovery_host).address,
                          d.discovery_port));
  return xml;
}

std::string MultihostProfile(const Deployment& d) {
  const fs::path tmpl = DataDir() / "qos" / "multihost.xml";
  return MultihostProfile(d, ReadFile(tmpl), tmpl.string());
}

std::vector<std::string> DiscoveryServerCommand(const Deployment& d) {
  return {d.paths.discovery_server,        "-i", "0", "-l", d.Host(d.discovery_host).address, "-p",
          std::to_string(d.discovery_port)};
}

std::map<std::string, std::string> SystemdUnits(const Deployment& d,
                                                const std::string& profile_xml) {
  const DeploymentPaths& p = d.paths;
  const std::vector<std::string> common = {"--domain", std::to_string(d.domain.value_or(0)),
                                           "--qos", p.config_dir + "/multihost.xml"};
  const auto extra = [&](const std::string& role) {
    auto it = d.args.find(role);
    return it == d.args.end() ? std::vector<std::string>{} : it->second;
  };
  const auto command = [&](const std::string& exe, std::vector<std::string> own,
                           const std::string& role) {
    std::vector<std::string> words = {p.bin_dir + "/" + exe};
    words.insert(words.end(), common.begin(), common.end());
    words.insert(words.end(), own.begin(), own.end());
    const auto more = extra(role);
    words.insert(words.end(), more.begin(), more.end());
    return Words(words, d.file);
  };
  // The world and the allocator as `mrtmp run --restart`: again when a signal killed them
  // (a crash), not when they exited with a status of their own (the run ended, or failed).
  // An agent also when it gave up waiting for a world or an allocator that is not up yet
  // (exit 1), not on bad configuration (exit 2).
  const std::string kRestartOnSignal =
      "# Again when a signal killed it (a crash), not when it exited with a status of its\n"
      "# own: the run ended or failed, as `mrtmp run --restart` does.\n"
      "Restart=on-abnormal\n"
      "RestartSec=1\n";
  const std::string kRestartAgent =
      "# Again when a signal killed it (a crash, its watchdog's abort) or when it gave up\n"
      "# waiting for the world or the allocator (exit 1); not after a finished run (0) or\n"
      "# on bad configuration (2).\n"
      "Restart=on-failure\n"
      "RestartPreventExitStatus=2\n"
      "RestartSec=5\n";
  const auto unit = [&](const std::string& what, const std::string& host,
                        const std::string& exec_start, bool after_discovery,
                        const std::string& restart) {
    return fmt::format(
        "# {what} on host {host}; written by `mrtmp deploy units` from {file}.\n"
        "[Unit]\n"
        "Description=mrtmp {what}\n"
        "Wants=network-online.target\n"
        "After=network-online.target{after}\n"
        "\n"
        "[Service]\n"
        "ExecStart={exec}\n"
        "{restart}"
        "\n"
        "[Install]\n"
        "WantedBy=multi-user.target\n",
        fmt::arg("what", what), fmt::arg("host", host), fmt::arg("file", d.file),
        fmt::arg("after", after_discovery ? " mrtmp-discovery.service" : ""),
        fmt::arg("exec", exec_start), fmt::arg("restart", restart));
  };
  std::map<std::string, std::string> files;
  for (const auto& h : d.hosts) {
    std::vector<std::string> enable;
    const bool discovery = h.name == d.discovery_host;
    files[h.name + "/multihost.xml"] = profile_xml;
    if (discovery) {
      files[h.name + "/mrtmp-discovery.service"] =
          unit("discovery server", h.name, Words(DiscoveryServerCommand(d), d.file), false,
               kRestartOnSignal);
      enable.push_back("mrtmp-discovery.service");
    }
    for (const auto& role : h.roles) {
      if (role == "world") {
        files[h.name + "/mrtmp-world.service"] =
            unit("world-state server", h.name,
                 command("mrtmp-world",
                         {"--scene", p.config_dir + "/scene.yaml", "--journal",
                          p.state_dir + "/world.journal", "--report", p.state_dir + "/world.json"},
                         "world"),
                 true, kRestartOnSignal);
        enable.push_back("mrtmp-world.service");
      } else if (role == "allocator") {
        files[h.name + "/mrtmp-allocator.service"] =
            unit("allocator", h.name,
                 command("mrtmp-allocator",
                         {"--journal", p.state_dir + "/allocator.journal", "--report",
                          p.state_dir + "/allocator.json"},
                         "allocator"),
                 true, kRestartOnSignal);
        enable.push_back("mrtmp-allocator.service");
      } else {
        // One template per host; %i is the robot id.
        const std::string exec = command("mrtmp-agent", {}, "agent") + " --robot %i --report " +
                                 UnitWord(p.state_dir, d.file) + "/agent-%i.json";
        files[h.name + "/mrtmp-agent@.service"] =
            unit("agent of robot %i", h.name, exec, true, kRestartAgent);
        enable.push_back("mrtmp-agent@" + role.substr(6) + ".service");
      }
    }
    const bool world = std::find(h.roles.begin(), h.roles.end(), "world") != h.roles.end();
    files[h.name + "/install.sh"] = fmt::format(
        "#!/bin/sh\n"
        "# Installs and starts host {host}'s mrtmp units; run it as root on {host}.\n"
        "# Written by `mrtmp deploy units` from {file}.\n"
        "set -eu\n"
        "here=$(cd \"$(dirname \"$0\")\" && pwd)\n"
        "install -d {config} {state}\n"
        "install -m 644 \"$here/multihost.xml\" {config}/\n"
        "# A new deployment is a new run: the journals of an earlier one would be resumed.\n"
        "rm -f {state}/world.journal {state}/allocator.journal\n"
        "{scene}"
        "install -m 644 \"$here\"/*.service /etc/systemd/system/\n"
        "systemctl daemon-reload\n"
        "systemctl enable --now {units}\n",
        fmt::arg("host", h.name), fmt::arg("file", d.file),
        fmt::arg("config", UnitWord(p.config_dir, d.file)),
        fmt::arg("state", UnitWord(p.state_dir, d.file)),
        fmt::arg(
            "scene",
            world ? fmt::format("install -m 644 \"$here/scene.yaml\" {}/\n", p.config_dir) : ""),
        fmt::arg("units", fmt::join(enable, " ")));
  }
  return files;
}

}  // namespace mrtmp::deploy
