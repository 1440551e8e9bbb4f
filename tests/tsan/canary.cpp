// Deliberate data races, for deploy/tsan.sh: each must be reported as ours, or the check of
// the multi-process tests could not fail. One between two threads of ours; one between a
// DDS listener, which runs on a thread Fast DDS made, and the main thread. Run it in a
// private network namespace (deploy/run-isolated.sh), like every DDS program here.
#include <chrono>
#include <thread>

#include "mrtmp/common/dds.h"
#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/paths.h"
#include "mrtmp/msg/run.h"
#include "mrtmp/msg/runPubSubTypes.h"
#include "mrtmp/msg/topics.h"

namespace {
int between_threads = 0;  // written by two threads without a lock
int in_listener = 0;      // written by a DDS listener, read by main without a lock
}  // namespace

int main() {
  std::thread other([] { ++between_threads; });
  ++between_threads;
  other.join();

  namespace dds = mrtmp::dds;
  namespace msg = mrtmp::msg;
  namespace topic = mrtmp::topic;
  const mrtmp::DomainLock domain = mrtmp::DomainLock::Acquire();
  dds::Participant::Options o;
  o.domain_id = domain.id();
  o.profiles_file = mrtmp::DefaultQosProfile().string();
  o.topic_profiles_file = mrtmp::DefaultTopicQos().string();
  o.name = "canary";
  dds::Participant p(o);
  dds::Reader<msg::RunStatusPubSubType> reader(
      p, topic::RUN_STATUS, {msg::SCHEMA_VERSION, {msg::ROLE_ALLOCATOR}},
      [](const msg::RunStatus&, const auto&) { ++in_listener; });
  dds::Writer<msg::RunStatusPubSubType> writer(
      p, topic::RUN_STATUS, {msg::SCHEMA_VERSION, msg::ROLE_ALLOCATOR, "allocator", 1});
  for (int i = 0; i < 500 && reader.matched() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // The writes come from a thread of their own, so that nothing orders the listener's
  // writes before main's reads (a lock the writer and the listener share would).
  std::thread writes([&] {
    msg::RunStatus status;
    for (int i = 0; i < 20; ++i) {
      writer.Write(status);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  for (int i = 0; i < 300 && in_listener < 20; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  writes.join();
  return between_threads + in_listener == 0;
}
