#include "add_targets.h"

#include <chrono>
#include <iostream>
#include <mutex>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/msg/allocationPubSubTypes.h"
#include "mrtmp/msg/topics.h"
#include "mrtmp/wire/allocation.h"

namespace mrtmp::deploy {

AddTargets::AddTargets(const CommonOptions& common, std::vector<std::string> targets, double wait)
    : common_(common), targets_(std::move(targets)), wait_(wait) {
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (targets_[i].empty() || targets_[i].size() > 64) {
      throw ConfigError("command line", fmt::format("targets[{}]", i), targets_[i],
                        "an object id has 1 to 64 characters");
    }
  }
  if (targets_.empty() || targets_.size() > 1024) {
    throw ConfigError("command line", "targets", std::to_string(targets_.size()),
                      "give 1 to 1024 object ids");
  }
}

int AddTargets::Run(StopSignal& stop) {
  using namespace std::chrono_literals;
  const dds::Identity identity{msg::SCHEMA_VERSION, msg::ROLE_TOOL, "add-targets",
                               RandomIncarnation()};
  dds::Participant participant(
      dds::ParticipantOptionsFor(common_, "mrtmp-add-targets", dds::SecurityIdentity("tool")));
  const std::string request_id = fmt::format("{:016x}", identity.incarnation);
  std::mutex mutex;
  std::optional<msg::TargetReply> answer;
  dds::Reader<msg::TargetReplyPubSubType> replies(
      participant, topic::ALLOC_TARGET_REPLY,
      dds::ReaderChecks{msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}},
      [&](const msg::TargetReply& r, const auto&) {
        if (r.request_id().to_string() != request_id) return;  // another tool's
        std::lock_guard<std::mutex> lock(mutex);
        answer = r;
      });
  dds::Writer<msg::TargetRequestPubSubType> requests(participant, topic::ALLOC_TARGET_REQUEST,
                                                     identity);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(wait_));
  // The request is durable, but a reply only comes from an allocator that is there.
  while (requests.matched() == 0 && std::chrono::steady_clock::now() < deadline) {
    if (stop.WaitFor(20ms)) return 128 + stop.signal_number();
  }
  if (requests.matched() == 0) {
    spdlog::error("no allocator on domain {} within {} s", common_.domain_id, wait_);
    return kExitFailure;
  }
  requests.Write(wire::EncodeTargetRequest({request_id, targets_}));
  spdlog::info("asked the allocator on domain {} to pick {}", common_.domain_id,
               fmt::join(targets_, ","));
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (answer) break;
    }
    if (stop.WaitFor(20ms)) return 128 + stop.signal_number();
  }
  std::lock_guard<std::mutex> lock(mutex);
  if (!answer) {
    spdlog::error("the allocator on domain {} did not answer within {} s", common_.domain_id,
                  wait_);
    return kExitFailure;
  }
  const TargetReplyMessage reply = wire::DecodeTargetReply(*answer);
  std::cout << fmt::format("accepted: [{}]\n", fmt::join(reply.accepted, ", "));
  for (const auto& [id, why] : reply.refused) std::cout << fmt::format("refused: {}: {}\n", id, why);
  return reply.refused.empty() ? kExitOk : kExitFailure;
}

}  // namespace mrtmp::deploy
