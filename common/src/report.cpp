#include "mrtmp/common/report.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>

#include <fmt/format.h>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/paths.h"

namespace mrtmp {

std::string NowIso8601() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%S", &tm);
  return fmt::format("{}.{:03d}Z", buf, static_cast<int>(ms));
}

namespace {

// The process's network namespace ("net:[4026531840]"): roles of one run on hosts of their
// own show different ones.
std::string NetworkNamespace() {
  std::error_code ec;
  const auto link = std::filesystem::read_symlink("/proc/self/ns/net", ec);
  return ec ? "" : link.string();
}

}  // namespace

nlohmann::json ReportHeader(const CommonOptions& options, const std::string& started_at) {
  return {{"role", options.role},
          {"instance", options.instance},
          {"executable", options.executable},
          {"pid", static_cast<long>(::getpid())},
          {"host", HostName()},
          {"network_namespace", NetworkNamespace()},
          {"domain", options.domain_id},
          {"qos_profile", options.qos_profile},
          {"security", options.security_dir.empty() ? "off" : options.security_dir},
          {"started_at", started_at},
          {"finished_at", NowIso8601()},
          // Samples dropped before any reader saw them: they did not decode.
          {"undecodable_samples", dds::UndecodableSamples()}};
}

nlohmann::json DiscoveryReport(const dds::Participant& participant) {
  nlohmann::json peers = nlohmann::json::array();
  for (const auto& p : participant.Peers()) {
    peers.push_back({{"name", p.name},
                     {"guid_prefix", p.guid_prefix},
                     {"alive", p.alive},
                     {"last_change", p.last_change},
                     {"discoveries", p.discoveries},
                     {"losses", p.losses}});
  }
  return {{"participant_id", participant.get()->get_qos().wire_protocol().participant_id},
          {"peers", std::move(peers)},
          {"reannouncements", participant.reannouncements()},
          {"resyncs_answered", participant.resyncs_answered()}};
}

bool WriteReport(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return true;
  try {
    WriteFileAtomically(path, report.dump(2) + "\n");
    return true;
  } catch (const std::exception& e) {
    spdlog::error("could not write the report: {}", e.what());
    return false;
  }
}

}  // namespace mrtmp
