#pragma once

/// @file
/// The JSON report every process writes on exit (--report), and that `mrtmp run` merges.

#include <string>

#include <nlohmann/json.hpp>

#include "mrtmp/common/process.h"

namespace mrtmp {

namespace dds {
class Participant;
}  // namespace dds

/// The fields every process report starts with: role, instance, pid, host, domain, when it
/// started (`started_at`, ISO 8601) and when the report was made.
nlohmann::json ReportHeader(const CommonOptions& options, const std::string& started_at);

/// {"accepted": n, "rejected": m, "writers": matched now, "writers_matched": matched ever}
/// of a dds::Reader.
template <class Reader>
nlohmann::json SampleCounts(const Reader& reader) {
  return {{"accepted", reader.accepted()},
          {"rejected", reader.rejected()},
          {"writers", reader.writers()},
          {"writers_matched", reader.writers_matched()}};
}

/// The process's participant id (ParticipantIdLock; -1: Fast DDS chose it) and what its
/// participant saw of the others: every peer with its name, whether it
/// is alive, how often it was discovered and lost; and how often this participant
/// re-announced its endpoints (dds::Participant::reannouncements), and how often because a
/// peer asked (resyncs_answered).
nlohmann::json DiscoveryReport(const dds::Participant& participant);

/// Writes a report atomically; does nothing when `path` is empty. Failures are logged and
/// returned (false), never thrown: a report must not turn a finished run into a crash.
bool WriteReport(const std::string& path, const nlohmann::json& report);

/// Current wall-clock time as ISO 8601 (UTC, milliseconds).
std::string NowIso8601();

}  // namespace mrtmp
