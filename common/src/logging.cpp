#include "mrtmp/common/logging.h"

#include <memory>

#include <spdlog/sinks/stdout_sinks.h>
#include <fastdds/dds/log/Log.hpp>

#include "mrtmp/common/error.h"

namespace mrtmp {

namespace {

namespace fdds = eprosima::fastdds::dds;

// Fast DDS's log entries (from its logging thread) as lines of ours.
class SpdlogConsumer : public fdds::LogConsumer {
 public:
  void Consume(const fdds::Log::Entry& e) override {
    auto level = e.kind == fdds::Log::Kind::Error     ? spdlog::level::err
                 : e.kind == fdds::Log::Kind::Warning ? spdlog::level::warn
                                                      : spdlog::level::debug;
    // Two warnings every run prints and that say nothing wrong: a private network
    // namespace has no MAC address to build the GUID from, and the shared-memory
    // transport recycles a buffer after normal traffic (eProsima/Fast-DDS#6206; reliable
    // topics resend). With DDS-Security, a reader gets samples before the writer's key
    // token has arrived, dozens per match (the writer resends them). A reader re-announced
    // (Participant::Reannounce) reaches the peers that still hold it too: they refuse the
    // "update" and keep what they have (thousands of lines when 34 processes on two cores
    // keep losing each other). Readers and writers in different partitions do not match by
    // design (an agent reads the claims and arm states of the robots that can meet its arm
    // only): one line per such pair, a thousand at 32 agents. They stay visible at debug
    // level.
    for (const char* benign :
         {"Cannot get MAC addresses", "Buffer is being invalidated", "No key material yet",
          "Received incompatible update for ReaderQos", "): Different Partitions",
          "Data sharing configuration cannot be changed after the creation of a subscriber"}) {
      if (e.message.find(benign) != std::string::npos) level = spdlog::level::debug;
    }
    spdlog::log(level, "Fast DDS {}: {}", e.context.category ? e.context.category : "", e.message);
  }
};

}  // namespace

void InitLogging(const std::string& role, const std::string& instance, const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    throw ConfigError("command line", "--log-level", level,
                      "expected trace, debug, info, warn, error or off");
  }
  // Not registered by name: a process (or a test) may set logging up more than once.
  auto logger =
      std::make_shared<spdlog::logger>(role, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  const std::string tag = instance.empty() ? role : role + " " + instance;
  logger->set_pattern("%H:%M:%S.%e %-5l [" + tag + "] %v");
  logger->set_level(parsed);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
  fdds::Log::ClearConsumers();
  fdds::Log::RegisterConsumer(std::make_unique<SpdlogConsumer>());
  fdds::Log::SetVerbosity(fdds::Log::Kind::Warning);
}

void FlushLogs() {
  fdds::Log::Flush();
  spdlog::default_logger()->flush();
}

bool RateLimitedLog::ShouldLog() {
  ++count_;
  return count_ <= burst_ || (count_ - burst_) % every_ == 0;
}

}  // namespace mrtmp
