#pragma once

/// @file
/// Logging (spdlog): every line names the process role and, for agents, the robot id.

#include <string>

#include <spdlog/spdlog.h>

namespace mrtmp {

/// Sets up the default logger on stderr with the pattern
/// "HH:MM:SS.mmm level [role instance] message", and routes Fast DDS's own warnings and
/// errors through it. `level` is one of trace, debug, info, warn, error, off; throws
/// ConfigError otherwise.
void InitLogging(const std::string& role, const std::string& instance, const std::string& level);

/// Writes out what is buffered, Fast DDS's log included (before a process exits).
void FlushLogs();

/// Logs at most `burst` messages, then one in every `every`, for floods of bad input.
class RateLimitedLog {
 public:
  RateLimitedLog(int burst = 5, int every = 100) : burst_(burst), every_(every) {}
  /// True when this occurrence should be logged.
  bool ShouldLog();
  long long count() const { return count_; }

 private:
  int burst_;
  int every_;
  long long count_ = 0;
};

}  // namespace mrtmp
