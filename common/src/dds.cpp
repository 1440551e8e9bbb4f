#include "mrtmp/common/dds.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#if defined(__SANITIZE_ADDRESS__)
// Fast DDS 2.9 (Debian's build) allocates a StatisticsReaderImpl and deletes it as an
// RTPSReader of another size, which AddressSanitizer reports at every reader deletion.
// That check alone is off for binaries using these helpers; every other one stays on.
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
#endif

#if defined(__SANITIZE_THREAD__)
// Fast DDS comes uninstrumented from Debian. Nothing of it is suppressed: a suppression
// matches any frame of a report, thread creation included, and every listener of ours
// runs on a thread Fast DDS made (`race:libfastrtps.so` hides a race in one). Its locks
// stay visible through the interceptors, so that what it hands from one thread to another
// under a lock is ordered; deploy/tsan.sh sorts the reports.
extern "C" const char* __tsan_default_suppressions() { return ""; }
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

Participant::Options ParticipantOptionsFor(const CommonOptions& common, const std::string& name,
                                           const std::string& identity) {
  Participant::Options o;
  o.domain_id = common.domain_id;
  o.profiles_file = common.qos_profile;
  o.topic_profiles_file = common.topic_qos;
  o.name = name;
  o.security_dir = common.security_dir;
  o.security_identity = identity;
  return o;
}

std::string SecurityIdentity(const std::string& role, const std::string& robot_id) {
  return role == "agent" ? "agent-" + robot_id : role;
}

namespace {

// DDS-Security's built-in plugins, configured with the files of `dir` (made by
// deploy/security/make-security.sh). Only where the files are comes from the command
// line; what is protected and who may publish what is in the signed governance and
// permissions documents.
void AddSecurityProperties(const Participant::Options& o, fdds::DomainParticipantQos& qos) {
  const std::filesystem::path dir = std::filesystem::absolute(o.security_dir);
  if (!std::filesystem::is_directory(dir)) {
    throw ConfigError("command line", "--security", o.security_dir,
                      "not a directory (make one with deploy/security/make-security.sh)");
  }
  if (o.security_identity.empty()) {
    throw std::logic_error("a secure participant needs a security identity");
  }
  auto file = [&](const std::string& name) {
    const std::filesystem::path p = dir / name;
    if (::access(p.c_str(), R_OK) != 0) {
      throw ConfigError(p.string(), "", "",
                        "missing or unreadable: identity '" + o.security_identity +
                            "' needs it (make it with deploy/security/make-security.sh)");
    }
    return "file://" + p.string();
  };
  const std::string& id = o.security_identity;
  auto& props = qos.properties().properties();
  auto add = [&](const std::string& name, const std::string& value) {
    props.emplace_back(name, value);
  };
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.pem"));
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(id + ".pem"));
  add("dds.sec.auth.builtin.PKI-DH.private_key", file(id + ".key"));
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", file("permissions_ca.pem"));
  add("dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s"));
  add("dds.sec.access.builtin.Access-Permissions.permissions", file("permissions_" + id + ".p7s"));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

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
    const auto& user_data = info.info.m_userData.data_vec();
    std::lock_guard<std::mutex> lock(mutex_);
    auto& known = peers_[peer.guid_prefix];
    peer.discoveries = known.discoveries + (info.status == Status::DISCOVERED_PARTICIPANT);
    peer.losses = known.losses + (info.status == Status::DROPPED_PARTICIPANT ||
                                  info.status == Status::REMOVED_PARTICIPANT);
    // Discovered again after it was lost: it may still hold this participant and so never
    // send its endpoints again (see Watch below); it is asked to.
    if (info.status == Status::DISCOVERED_PARTICIPANT && known.losses > 0 &&
        come_back_.size() < 1024) {
      come_back_.emplace_back(peer.guid_prefix, peer.name);
    }
    if (peer.alive) {
      std::pair<std::string, std::string> entry{peer.name,
                                                std::string(user_data.begin(), user_data.end())};
      auto& stored = user_data_[peer.guid_prefix];
      if (stored != entry) {
        stored = std::move(entry);
        user_data_changed_ = true;
      }
    } else if (user_data_.erase(peer.guid_prefix) > 0) {
      user_data_changed_ = true;
    }
    known = std::move(peer);
  }

  // Called before the writer is matched with any local reader (PDP::addWriterProxyData),
  // so its partitions are known when its first sample arrives.
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    const fdds::InstanceHandle_t handle(info.info.guid());
    std::lock_guard<std::mutex> lock(mutex_);
    const std::vector<std::string> partitions = info.info.m_qos.m_partition.names();
    auto known = writers_.find(handle);
    if (info.status == Status::DISCOVERED_WRITER ||
        (info.status == Status::CHANGED_QOS_WRITER && known != writers_.end() &&
         known->second == partitions)) {
      writers_[handle] = partitions;
    } else {
      // Gone, or moved to another partition: a writer matched in one partition is not
      // trusted in another (DDS-Security checks partitions when endpoints match), so its
      // samples count as an unknown writer's from now on.
      writers_.erase(handle);
    }
  }

  // Peers discovered again after a loss since the last call: (GUID prefix, name).
  std::vector<std::pair<std::string, std::string>> TakeComeBack() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(come_back_, {});
  }

  // The user data of every live peer, (name, data) by GUID prefix, if it changed since the
  // last call: it changes only on discovery events, and Watch asks every tick.
  std::optional<std::map<std::string, std::pair<std::string, std::string>>> TakeUserData() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!std::exchange(user_data_changed_, false)) return std::nullopt;
    return user_data_;
  }

  std::vector<PeerInfo> Peers() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<PeerInfo> out;
    for (const auto& [key, peer] : peers_) out.push_back(peer);
    return out;
  }

  std::vector<std::string> WriterPartitions(const fdds::InstanceHandle_t& writer) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = writers_.find(writer);
    return it == writers_.end() ? std::vector<std::string>{} : it->second;
  }

  void SetWriter(const fdds::InstanceHandle_t& writer, std::vector<std::string> partitions) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (partitions.empty()) {
      writers_.erase(writer);
    } else {
      writers_[writer] = std::move(partitions);
    }
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, PeerInfo> peers_;
  std::map<fdds::InstanceHandle_t, std::vector<std::string>> writers_;  // local and remote
  std::vector<std::pair<std::string, std::string>> come_back_;
  std::map<std::string, std::pair<std::string, std::string>> user_data_;
  bool user_data_changed_ = true;
};

namespace {

// How many participant ids to choose from when the participant talks over shared memory
// (ParticipantIdLock says why): as many as its discovery probes for peers (the widest
// initial-peers range of its transports: that of UDPv4 with qos/mrtmp.xml), and no more
// than Fast DDS's port scheme holds in one domain (gain 250 per domain, 2 per id). 0: no
// shared memory, or the profile sets the id itself; Fast DDS then picks it.
int SharedMemoryIdCount(const fdds::DomainParticipantQos& qos) {
  constexpr uint32_t kIdsPerDomain = 120;
  if (qos.wire_protocol().participant_id >= 0) return 0;
  bool shared_memory = false;
  uint32_t range = 0;
  for (const auto& transport : qos.transport().user_transports) {
    shared_memory =
        shared_memory || dynamic_cast<const eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(
                             transport.get()) != nullptr;
    range = std::max(range, transport->max_initial_peers_range());
  }
  return shared_memory ? static_cast<int>(std::min(range, kIdsPerDomain)) : 0;
}

}  // namespace

Participant::Participant(const Options& options)
    : options_(options), listener_(std::make_unique<Listener>()) {
  CheckProfiles(options.profiles_file, options.topic_profiles_file, {}, options.profile);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  factory->get_participant_qos_from_profile(options.profile, qos);
  if (const int ids = SharedMemoryIdCount(qos); ids > 0) {
    id_lock_ = ParticipantIdLock::Acquire(options.domain_id, ids);
    if (id_lock_) {
      qos.wire_protocol().participant_id = id_lock_->id();
    } else {
      spdlog::warn(
          "no participant id of its own on domain {} (all {} taken or left by crashes, or "
          "the lock directory cannot be written): Fast DDS picks one, and this process, if "
          "it was restarted after a crash, may hear nothing over shared memory",
          options.domain_id, ids);
    }
  }
  if (!options.name.empty()) qos.name(options.name);
  if (options.lease_s > 0) {
    qos.wire_protocol().builtin.discovery_config.leaseDuration =
        eprosima::fastrtps::Duration_t(options.lease_s);
  }
  if (secure()) AddSecurityProperties(options, qos);
  {
    // The factory's setting decides whether a new participant starts at once; it is the
    // process's, so participants made at the same time take turns.
    static std::mutex factory_mutex;
    std::lock_guard<std::mutex> lock(factory_mutex);
    fdds::DomainParticipantFactoryQos factory_qos;
    factory->get_qos(factory_qos);
    const bool autoenable = factory_qos.entity_factory().autoenable_created_entities;
    factory_qos.entity_factory().autoenable_created_entities = options.start_enabled;
    factory->set_qos(factory_qos);
    participant_ = factory->create_participant(options.domain_id, qos, listener_.get(),
                                               fdds::StatusMask::none());
    factory_qos.entity_factory().autoenable_created_entities = autoenable;
    factory->set_qos(factory_qos);
  }
  if (!participant_) Refused();
  if (id_lock_)
    spdlog::info("DDS participant id {} on domain {} ({})", id_lock_->id(), options.domain_id,
                 options.name);
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  // Readers take every partition: each writer's is its sender's (see dds.h).
  fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  subscriber_qos.partition().push_back("*");
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("could not create the DDS publisher and subscriber");
  }
  // Through a discovery server (qos/multihost.xml) the endpoints are not announced again:
  // with Fast DDS 2.9 a peer that received the updated endpoints aborted on an assertion
  // (OutputTrafficManager, "it != collection_.end()") in the fault suite's
  // partition-oneway scenario; there, every client loses the others along with the
  // server, and finds them again afresh.
  // (ROS_DISCOVERY_SERVER makes Fast DDS a client of that server whatever the profile.)
  const char* server = std::getenv("ROS_DISCOVERY_SERVER");
  reannounce_ = qos.wire_protocol().builtin.discovery_config.discoveryProtocol ==
                    eprosima::fastrtps::rtps::DiscoveryProtocol::SIMPLE &&
                !(server && *server);
  if (options.start_enabled) watchdog_ = std::thread([this] { Watch(); });
}

namespace {

// Fast DDS would not make or start an endpoint of the topic profile `profile` (a writer's
// in `partitions`): DDS-Security refused it to this identity or, without security, its QoS.
[[noreturn]] void EndpointRefused(const Participant::Options& o, bool writer,
                                  const std::string& profile,
                                  const std::vector<std::string>& partitions = {}) {
  if (!o.security_dir.empty()) {
    throw ConfigError(
        o.security_dir + "/permissions_" + o.security_identity + ".p7s",
        writer ? "publish" : "subscribe",
        writer ? fmt::format("{} in partition {}", profile, fmt::join(partitions, ",")) : profile,
        "refused: identity '" + o.security_identity + "' may not " +
            (writer ? "publish this topic in this partition" : "subscribe to this topic") +
            ", or its QoS is inconsistent (see the log above)");
  }
  throw ConfigError(o.topic_profiles_file,
                    writer ? "data_writer profile_name" : "data_reader profile_name", profile,
                    "Fast DDS refused this QoS (see the log above)");
}

}  // namespace

void Participant::Enable() {
  if (participant_->is_enabled()) return;
  if (participant_->enable() != ReturnCode_t::RETCODE_OK) Refused();
  std::vector<fdds::DataWriter*> writers;
  std::vector<fdds::DataReader*> readers;
  {
    std::lock_guard<std::mutex> lock(entities_mutex_);
    writers = local_writers_;
    readers = local_readers_;
  }
  // A participant made stopped checks DDS-Security's permissions only now, and Fast DDS
  // starts it even when it refuses some of its writers or readers: refused as at making.
  for (auto* w : writers) {
    const eprosima::fastrtps::rtps::GUID_t made = w->guid(), now = WriterGuid(w);
    const std::vector<std::string> partitions = WriterPartitions(fdds::InstanceHandle_t(made));
    if (!w->is_enabled()) EndpointRefused(options_, true, w->get_topic()->get_name(), partitions);
    // DDS-Security gives the participant its GUID only now: the writer's partitions go
    // under the GUID its samples carry.
    if (made != now) listener_->SetWriter(fdds::InstanceHandle_t(now), partitions);
  }
  for (auto* r : readers) {
    if (!r->is_enabled()) EndpointRefused(options_, false, r->get_topicdescription()->get_name());
  }
  watchdog_ = std::thread([this] { Watch(); });
}

eprosima::fastrtps::rtps::GUID_t Participant::WriterGuid(const fdds::DataWriter* writer) const {
  eprosima::fastrtps::rtps::GUID_t guid = writer->guid();
  guid.guidPrefix = participant_->guid().guidPrefix;
  return guid;
}

void Participant::Refused() const {
  const Options& o = options_;
  if (secure()) {
    // Fast DDS does not say which check failed; these are the ones it makes.
    throw ConfigError(
        o.security_dir, "identity", o.security_identity,
        "DDS-Security refused this identity, most likely: its certificate is not signed by "
        "identity_ca.pem or is expired, a .p7s is not signed by permissions_ca.pem, or its "
        "grant does not name its certificate's subject or has expired "
        "(deploy/security/make-security.sh --check " +
            o.security_dir +
            " tells which); else see the log above (transports, or a Fast DDS without "
            "security)");
  }
  throw ConfigError(o.profiles_file, "participant profile_name", o.profile,
                    std::string("Fast DDS could not ") + (participant_ ? "start" : "create") +
                        " a participant on domain " + std::to_string(o.domain_id) +
                        " from this profile");
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(watch_mutex_);
    closing_ = true;
  }
  watch_cv_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
  {
    std::lock_guard<std::mutex> lock(deferred_mutex_);
    deferred_closing_ = true;
  }
  deferred_cv_.notify_all();
  if (deferred_thread_.joinable()) deferred_thread_.join();
  if (!participant_) return;
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

void Participant::Defer(std::function<void()> job) {
  std::lock_guard<std::mutex> lock(deferred_mutex_);
  if (deferred_closing_) return;
  deferred_.push_back(std::move(job));
  if (!deferred_thread_.joinable()) {
    deferred_thread_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(deferred_mutex_);
      while (true) {
        deferred_cv_.wait(lock, [this] { return deferred_closing_ || !deferred_.empty(); });
        if (deferred_closing_) return;
        auto next = std::move(deferred_.front());
        deferred_.pop_front();
        lock.unlock();
        next();
        lock.lock();
      }
    });
  }
  deferred_cv_.notify_one();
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

fdds::Publisher* Participant::PublisherFor(const std::vector<std::string>& partitions) {
  const std::string key = fmt::format("{}", fmt::join(partitions, ","));
  std::lock_guard<std::mutex> lock(topics_mutex_);
  auto it = publishers_.find(key);
  if (it != publishers_.end()) return it->second;
  fdds::PublisherQos qos = fdds::PUBLISHER_QOS_DEFAULT;
  for (const auto& partition : partitions) {
    // A partition name is a pattern for readers: a sender or scope must not be one.
    if (partition.empty() || partition.back() == '/' ||
        partition.find_first_of("*?[]\\,") != std::string::npos) {
      throw std::logic_error("writer partition '" + partition + "' cannot name a DDS partition");
    }
    qos.partition().push_back(partition.c_str());
  }
  if (partitions.empty()) throw std::logic_error("a writer needs a partition");
  fdds::Publisher* publisher = participant_->create_publisher(qos);
  if (!publisher) throw std::runtime_error("could not create the DDS publisher of " + key);
  publishers_[key] = publisher;
  return publisher;
}

fdds::Subscriber* Participant::SubscriberFor(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return subscriber_;
  std::lock_guard<std::mutex> lock(topics_mutex_);
  auto it = subscribers_.find(partitions);
  if (it != subscribers_.end()) return it->second;
  fdds::SubscriberQos qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  for (const auto& p : partitions) qos.partition().push_back(p.c_str());
  fdds::Subscriber* subscriber = participant_->create_subscriber(qos);
  if (!subscriber) {
    throw std::runtime_error(
        fmt::format("could not create the DDS subscriber of {}", fmt::join(partitions, ",")));
  }
  subscribers_[partitions] = subscriber;
  return subscriber;
}

std::vector<std::string> Participant::WriterPartitions(const fdds::InstanceHandle_t& writer) const {
  return listener_->WriterPartitions(writer);
}

void Participant::AddLocalWriter(fdds::DataWriter* writer,
                                 const std::vector<std::string>& partitions) {
  listener_->SetWriter(fdds::InstanceHandle_t(WriterGuid(writer)), partitions);
  std::lock_guard<std::mutex> lock(entities_mutex_);
  local_writers_.push_back(writer);
}

void Participant::RemoveLocalWriter(fdds::DataWriter* writer) {
  std::lock_guard<std::mutex> lock(entities_mutex_);
  local_writers_.erase(std::remove(local_writers_.begin(), local_writers_.end(), writer),
                       local_writers_.end());
}

void Participant::ForgetWriterPartitions(const eprosima::fastrtps::rtps::GUID_t& writer) {
  listener_->SetWriter(fdds::InstanceHandle_t(writer), {});
}

void Participant::AddLocalReader(fdds::DataReader* reader) {
  std::lock_guard<std::mutex> lock(entities_mutex_);
  local_readers_.push_back(reader);
}

void Participant::RemoveLocalReader(fdds::DataReader* reader) {
  std::lock_guard<std::mutex> lock(entities_mutex_);
  local_readers_.erase(std::remove(local_readers_.begin(), local_readers_.end(), reader),
                       local_readers_.end());
}

// A process stopped (SIGSTOP) or starved for longer than its lease was dropped by its
// peers, and on waking it may still hold theirs (it reads the announcements queued
// meanwhile). A peer then discovers it anew and asks for its endpoints, but its discovery
// writers, whose data that peer had acknowledged before, send no heartbeat the peer could
// answer: the peer never learns its endpoints, and the two stay deaf to each other.
// Watch() notices the gap; Reannounce() changes the user data of every writer and reader,
// which puts a new sample of each into the discovery writers: the peer learns every
// endpoint again (a writer does not resend what a peer had acknowledged before).
//
// That covers a process that notices its own standstill. A peer's lease may also run out
// while this process's watch goes on (its discovery thread alone starved, or the peer's
// receiving side): then the peer knows, and asks. Resync: a participant that discovers a
// peer again after losing it puts "<prefix>=<n>" for it into its own participant user data
// (kResyncTag, one entry per peer asked, n counting up); the peer sees the change of user
// data, finds its own prefix with a new n, and re-announces. The request rides on the
// participant announcements, which flow again as soon as the two hear each other.
namespace {
constexpr const char* kResyncTag = "mrtmp-resync";
}  // namespace

void Participant::Watch() {
  if (!reannounce_) return;
  using Clock = std::chrono::steady_clock;
  constexpr auto kTick = std::chrono::milliseconds(100);
  // Half the 1 s lease of qos/mrtmp.xml: a peer may have dropped this process by then.
  constexpr auto kGap = std::chrono::milliseconds(600);
  auto last = Clock::now();
  std::ostringstream own;
  own << participant_->guid().guidPrefix;
  const std::string own_prefix = own.str();
  std::map<std::string, int> asked;  // peers asked to resync: the number of the last ask
  int asks = 0;  // numbers asks, never again the same (a peer dropped and back remembers)
  std::map<std::string, int> answered;  // the last request of each peer answered
  std::map<std::string, std::pair<std::string, std::string>> user_data;  // of live peers
  std::unique_lock<std::mutex> lock(watch_mutex_);
  while (!watch_cv_.wait_for(lock, kTick, [&] { return closing_; })) {
    const auto now = Clock::now();
    lock.unlock();
    if (now - last > kGap) {
      Reannounce(fmt::format("this process stood still for {:.1f} s (stopped or starved)",
                             std::chrono::duration<double>(now - last).count()));
    }
    // Peers back after a loss (first: a peer's return and its user data arrive together,
    // so the user data taken next holds every peer taken here).
    const auto back = listener_->TakeComeBack();
    auto changed = listener_->TakeUserData();
    const bool fresh = changed.has_value();
    if (fresh) user_data = std::move(*changed);
    // Ask them.
    if (!back.empty()) {
      for (const auto& [p, name] : back) {
        spdlog::info(
            "participant '{}' is back after it was lost; asking it to announce its "
            "endpoints again",
            name);
        asked[p] = ++asks;
      }
      // Only live peers' requests stay: the user data does not grow with every peer that
      // came and went.
      std::erase_if(asked, [&](const auto& entry) { return !user_data.count(entry.first); });
      std::string data = kResyncTag;
      for (const auto& [p, n] : asked) data += ";" + p + "=" + std::to_string(n);
      fdds::DomainParticipantQos qos;
      participant_->get_qos(qos);
      qos.user_data().data_vec(
          std::vector<eprosima::fastrtps::rtps::octet>(data.begin(), data.end()));
      if (participant_->set_qos(qos) != ReturnCode_t::RETCODE_OK)
        spdlog::error("could not ask the peers back after a loss to announce themselves again");
    }
    // Peers asking this one: a request is part of the user data, so only a change can hold
    // a new one. Each is answered with a re-announcement of its own. One would serve every
    // peer, but a peer that holds this process's GUID prefix from an earlier process (seen
    // with a restarted agent under ThreadSanitizer) ignores announcements whose sequence
    // numbers the earlier one had passed: answering fewer left it deaf.
    for (const auto& [peer, entry] : user_data) {
      if (!fresh) break;
      const auto& [name, data] = entry;
      if (data.rfind(kResyncTag, 0) != 0) continue;
      const std::size_t at = data.find(";" + own_prefix + "=");
      if (at == std::string::npos) continue;
      const int n = std::atoi(data.c_str() + at + own_prefix.size() + 2);
      int& seen = answered[peer];
      if (n <= seen) continue;
      seen = n;
      ++resyncs_answered_;
      Reannounce("participant '" + name + "' lost this process and found it again");
    }
    lock.lock();
    last = Clock::now();
  }
}

void Participant::Reannounce(const std::string& why) {
  const int n = ++reannouncements_;
  std::vector<eprosima::fastrtps::rtps::octet> mark = {
      static_cast<eprosima::fastrtps::rtps::octet>(n & 0xff),
      static_cast<eprosima::fastrtps::rtps::octet>((n >> 8) & 0xff)};
  std::lock_guard<std::mutex> lock(entities_mutex_);
  spdlog::warn(
      "{}: announcing this process's endpoints again, so that peers that dropped it "
      "match it again",
      why);
  for (fdds::DataWriter* w : local_writers_) {
    fdds::DataWriterQos qos = w->get_qos();
    qos.user_data().data_vec(mark);
    if (w->set_qos(qos) != ReturnCode_t::RETCODE_OK)
      spdlog::error("could not announce the writer of {} again", w->get_topic()->get_name());
  }
  for (fdds::DataReader* r : local_readers_) {
    fdds::DataReaderQos qos = r->get_qos();
    qos.user_data().data_vec(mark);
    if (r->set_qos(qos) != ReturnCode_t::RETCODE_OK)
      spdlog::error("could not announce the reader of {} again",
                    r->get_topicdescription()->get_name());
  }
}

namespace detail {

std::vector<std::string> ScopedPartitions(const std::string& sender,
                                          const std::vector<std::string>& scopes) {
  if (scopes.empty()) return {sender};
  std::vector<std::string> out;
  for (const auto& scope : scopes) out.push_back(sender + "/" + scope);
  return out;
}

fdds::DataWriter* CreateWriter(Participant& participant, fdds::Topic* topic,
                               const std::string& profile,
                               const std::vector<std::string>& partitions) {
  fdds::DataWriterQos qos;
  if (participant.publisher()->get_datawriter_qos_from_profile(profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw ConfigError(participant.options().topic_profiles_file, "data_writer profile_name",
                      profile, "missing: every topic needs its data_writer profile");
  }
  fdds::DataWriter* writer = participant.PublisherFor(partitions)->create_datawriter(topic, qos);
  if (!writer) EndpointRefused(participant.options(), true, profile, partitions);
  return writer;
}

fdds::DataReader* CreateReader(Participant& participant, fdds::Subscriber* subscriber,
                               fdds::Topic* topic, const std::string& profile,
                               fdds::DataReaderListener* listener) {
  fdds::DataReaderQos qos;
  if (subscriber->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw ConfigError(participant.options().topic_profiles_file, "data_reader profile_name",
                      profile, "missing: every topic needs its data_reader profile");
  }
  fdds::DataReader* reader = subscriber->create_datareader(
      topic, qos, listener,
      fdds::StatusMask::data_available()
          << fdds::StatusMask::liveliness_changed() << fdds::StatusMask::subscription_matched());
  if (!reader) EndpointRefused(participant.options(), false, profile);
  return reader;
}

Check CheckSender(const Participant& participant, const std::string& sender,
                  const fdds::InstanceHandle_t& writer) {
  const std::vector<std::string> partitions = participant.WriterPartitions(writer);
  if (partitions.empty()) return Fails("written by an unknown writer (not an mrtmp one)");
  // One partition, the sender's, or only scopes of it.
  const auto own = [&](const std::string& p) { return p.rfind(sender + "/", 0) == 0; };
  if ((partitions.size() == 1 && partitions.front() == sender) ||
      std::all_of(partitions.begin(), partitions.end(), own))
    return Ok{};
  for (const auto& p : partitions) {
    if (p != sender && !own(p)) {
      return Fails("sender '" + sender + "' is not its writer's partition '" + p +
                   "' (written in another's name)");
    }
  }
  return Fails("sender '" + sender + "' writes in its own partition and in scopes of it at once");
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
