#include "mrtmp/common/logging.h"

#include <memory>

#include <spdlog/sinks/stdout_sinks.h>

#include "mrtmp/common/error.h"

namespace mrtmp {

void InitLogging(const std::string& role, const std::string& instance, const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    throw ConfigError("command line", "--log-level", level,
                      "expected trace, debug, info, warn, error or off");
  }
  // Not registered by name: a process (or a test) may set logging up more than once.
  auto logger = std::make_shared<spdlog::logger>(
      role, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  const std::string tag = instance.empty() ? role : role + " " + instance;
  logger->set_pattern("%H:%M:%S.%e %-5l [" + tag + "] %v");
  logger->set_level(parsed);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

bool RateLimitedLog::ShouldLog() {
  ++count_;
  return count_ <= burst_ || (count_ - burst_) % every_ == 0;
}

}  // namespace mrtmp
