#include "mrtmp/common/dds.h"

#include <atomic>
#include <chrono>
#include <set>
#include <sstream>

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#if defined(__SANITIZE_ADDRESS__)
// Fast DDS 2.9 (Debian's build) allocates a StatisticsReaderImpl and deletes it as an
// RTPSReader of another size, which AddressSanitizer reports at every reader deletion.
// That check alone is off for binaries using these helpers; every other one stays on.
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
#endif

#if defined(__SANITIZE_THREAD__)
// Fast DDS and spdlog come uninstrumented from Debian: ThreadSanitizer cannot see their
// locks (their shared-memory transport also writes across processes) and reports
// races and mutex misuse inside them. Reports inside those libraries are suppressed;
// our own code stays checked.
extern "C" const char* __tsan_default_suppressions() {
  return "called_from_lib:libfastrtps.so\n"
         "race:libfastrtps.so\n"
         "mutex:libfastrtps.so\n"
         "deadlock:libfastrtps.so\n"
         "race:libspdlog.so\n"
         "deadlock:libspdlog.so\n";
}
#endif

namespace mrtmp::dds {

using eprosima::fastrtps::types::ReturnCode_t;

void LoadProfiles(const std::string& file) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (loaded.count(file)) return;
  if (file.empty()) throw ConfigError("command line", "--qos", "", "no QoS profile file given");
  if (fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
      ReturnCode_t::RETCODE_OK) {
    throw ConfigError(file, "", "", "not a valid Fast DDS XML profile file (see the log above)");
  }
  loaded.insert(file);
}

void CheckProfiles(const std::string& file, const std::string& topic_file,
                   const std::vector<std::string>& topics, const std::string& profile) {
  LoadProfiles(file);
  LoadProfiles(topic_file);
  fdds::DomainParticipantQos qos;
  if (fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
          profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw ConfigError(file, "participant profile_name", profile,
                      "no such participant profile in the file");
  }
  // The network rule: never Fast DDS's built-in transports or its default multicast
  // discovery, which send out of every interface.
  const std::string field = "participant '" + profile + "' rtps.";
  if (qos.transport().use_builtin_transports) {
    throw ConfigError(file, field + "useBuiltinTransports", "true",
                      "the built-in transports send multicast out of every interface; set it "
                      "false and name the transports (see qos/mrtmp.xml)");
  }
  const auto& builtin = qos.wire_protocol().builtin;
  if (!builtin.metatrafficMulticastLocatorList.empty()) {
    throw ConfigError(
        file, field + "builtin.metatrafficMulticastLocatorList",
        LocatorString(*builtin.metatrafficMulticastLocatorList.begin()),
        "multicast discovery is not allowed (use unicast peers or a discovery server)");
  }
  if (builtin.discovery_config.discoveryProtocol ==
          eprosima::fastrtps::rtps::DiscoveryProtocol_t::SIMPLE &&
      builtin.metatrafficUnicastLocatorList.empty()) {
    throw ConfigError(file, field + "builtin.metatrafficUnicastLocatorList", "",
                      "empty: Fast DDS would then use multicast discovery; give unicast locators");
  }
  using eprosima::fastrtps::xmlparser::XMLP_ret;
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  for (const auto& topic : topics) {
    eprosima::fastrtps::PublisherAttributes w;
    eprosima::fastrtps::SubscriberAttributes r;
    if (XMLProfileManager::fillPublisherAttributes(topic, w, false) != XMLP_ret::XML_OK) {
      throw ConfigError(topic_file, "data_writer profile_name", topic,
                        "missing: every topic needs one");
    }
    if (XMLProfileManager::fillSubscriberAttributes(topic, r, false) != XMLP_ret::XML_OK) {
      throw ConfigError(topic_file, "data_reader profile_name", topic,
                        "missing: every topic needs one");
    }
  }
}

Participant::Options ParticipantOptionsFor(const CommonOptions& common, const std::string& name) {
  Participant::Options o;
  o.domain_id = common.domain_id;
  o.profiles_file = common.qos_profile;
  o.topic_profiles_file = common.topic_qos;
  o.name = name;
  return o;
}

std::string LocatorString(const eprosima::fastrtps::rtps::Locator_t& locator) {
  std::ostringstream s;
  s << locator;
  return s.str();
}

bool IsLoopbackOrShm(const std::string& locator) {
  if (locator.rfind("SHM:", 0) == 0) return true;
  for (const char* kind : {"UDPv4:[127.", "TCPv4:[127."}) {
    if (locator.rfind(kind, 0) == 0) return true;
  }
  return false;
}

class Participant::Listener : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    PeerInfo peer;
    peer.name = info.info.m_participantName.to_string();
    std::ostringstream prefix;
    prefix << info.info.m_guid.guidPrefix;
    peer.guid_prefix = prefix.str();
    const auto& meta = info.info.metatraffic_locators;
    const auto& data = info.info.default_locators;
    for (const auto& l : meta.unicast) peer.metatraffic_unicast.push_back(LocatorString(l));
    for (const auto& l : meta.multicast) peer.metatraffic_multicast.push_back(LocatorString(l));
    for (const auto& l : data.unicast) peer.default_unicast.push_back(LocatorString(l));
    for (const auto& l : data.multicast) peer.default_multicast.push_back(LocatorString(l));
    switch (info.status) {
      case Status::DISCOVERED_PARTICIPANT:
        peer.last_change = "discovered";
        break;
      case Status::CHANGED_QOS_PARTICIPANT:
        peer.last_change = "changed";
        break;
      case Status::REMOVED_PARTICIPANT:
        peer.last_change = "removed";
        break;
      case Status::DROPPED_PARTICIPANT:
        peer.last_change = "dropped";
        break;
      default:
        peer.last_change = "unknown";
        break;
    }
    peer.alive = info.status == Status::DISCOVERED_PARTICIPANT ||
                 info.status == Status::CHANGED_QOS_PARTICIPANT;
    spdlog::debug("participant '{}' {}", peer.name, peer.last_change);
    std::lock_guard<std::mutex> lock(mutex_);
    peers_[peer.guid_prefix] = std::move(peer);
  }

  std::vector<PeerInfo> Peers() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<PeerInfo> out;
    for (const auto& [key, peer] : peers_) out.push_back(peer);
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, PeerInfo> peers_;
};

Participant::Participant(const Options& options)
    : options_(options), listener_(std::make_unique<Listener>()) {
  CheckProfiles(options.profiles_file, options.topic_profiles_file, {}, options.profile);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  factory->get_participant_qos_from_profile(options.profile, qos);
  if (!options.name.empty()) qos.name(options.name);
  participant_ = factory->create_participant(options.domain_id, qos, listener_.get(),
                                             fdds::StatusMask::none());
  if (!participant_) {
    throw ConfigError(options.profiles_file, "participant profile_name", options.profile,
                      "Fast DDS could not create a participant on domain " +
                          std::to_string(options.domain_id) + " from this profile");
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("could not create the DDS publisher and subscriber");
  }
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::GetTopic(const std::string& name, fdds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(topics_mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  const std::string type_name = type.get_type_name();
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register type " + type_name);
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (!topic) throw std::runtime_error("could not create topic " + name);
  topics_[name] = topic;
  return topic;
}

std::vector<PeerInfo> Participant::Peers() const { return listener_->Peers(); }

namespace detail {

fdds::DataWriter* CreateWriter(Participant& participant, fdds::Topic* topic,
                               const std::string& profile) {
  fdds::DataWriterQos qos;
  if (participant.publisher()->get_datawriter_qos_from_profile(profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw ConfigError(participant.options().topic_profiles_file, "data_writer profile_name",
                      profile, "missing: every topic needs its data_writer profile");
  }
  fdds::DataWriter* writer = participant.publisher()->create_datawriter(topic, qos);
  if (!writer) {
    throw ConfigError(participant.options().topic_profiles_file, "data_writer profile_name",
                      profile, "Fast DDS refused this QoS (see the log above)");
  }
  return writer;
}

fdds::DataReader* CreateReader(Participant& participant, fdds::Topic* topic,
                               const std::string& profile, fdds::DataReaderListener* listener) {
  fdds::DataReaderQos qos;
  if (participant.subscriber()->get_datareader_qos_from_profile(profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw ConfigError(participant.options().topic_profiles_file, "data_reader profile_name",
                      profile, "missing: every topic needs its data_reader profile");
  }
  fdds::DataReader* reader = participant.subscriber()->create_datareader(
      topic, qos, listener,
      fdds::StatusMask::data_available()
          << fdds::StatusMask::liveliness_changed() << fdds::StatusMask::subscription_matched());
  if (!reader) {
    throw ConfigError(participant.options().topic_profiles_file, "data_reader profile_name",
                      profile, "Fast DDS refused this QoS (see the log above)");
  }
  return reader;
}

namespace {
std::atomic<std::uint64_t> undecodable{0};
}  // namespace

void CountUndecodable() { undecodable.fetch_add(1, std::memory_order_relaxed); }

std::uint64_t NowNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace detail

std::uint64_t UndecodableSamples() { return detail::undecodable.load(); }

}  // namespace mrtmp::dds
