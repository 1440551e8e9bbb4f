#pragma once

/// @file
/// Fast DDS helpers: one participant per process built from our XML profile (never from
/// Fast DDS's built-in defaults, which multicast out of every interface), and typed
/// writers and readers whose QoS is the XML profile named after their topic.
///
/// The typed helpers are templates over fastddsgen's generated PubSubType classes; they
/// rely only on the contract every mrtmp message keeps (a `header()` member of type
/// mrtmp::msg::Header), so this library does not depend on the generated code.
///
/// Who wrote a sample: every Writer publishes in the DDS partition named after its sender
/// (the header's `sender`), or in scopes of it ("<sender>/<scope>", so that readers may
/// narrow to one scope: the world writes each work cell's states in "world/<cell>", and
/// the states of cells simulated together in every one of their scopes), and every Reader
/// rejects a sample whose header names another sender than its writer's partitions. With
/// DDS-Security (deploy/security) the permissions bind each partition to one certificate, so a
/// process cannot speak for another: an agent's certificate may publish only in its robot's
/// partition.
///
/// Thread safety: Writer::Write may be called from any thread. Reader callbacks run on
/// Fast DDS's threads, one at a time per reader (the Reader serialises them), never after
/// the Reader's destructor has returned; they must lock what they share with other
/// threads. Objects a callback uses must outlive the Reader.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "mrtmp/common/domain_lock.h"
#include "mrtmp/common/error.h"
#include "mrtmp/common/logging.h"
#include "mrtmp/common/process.h"

namespace mrtmp::dds {

namespace fdds = eprosima::fastdds::dds;

/// Who writes: stamped into the header of every message a Writer sends.
struct Identity {
  std::uint16_t schema_version = 0;  ///< mrtmp::msg::SCHEMA_VERSION of this build
  int role = 0;                      ///< an mrtmp::msg::Role value
  std::string sender;                ///< "world", "allocator", or the robot id
  std::uint64_t incarnation = 0;     ///< changes with every start of the process
};

/// A participant another one discovered.
struct PeerInfo {
  std::string name;
  std::string guid_prefix;
  std::vector<std::string> metatraffic_unicast;
  std::vector<std::string> metatraffic_multicast;
  std::vector<std::string> default_unicast;
  std::vector<std::string> default_multicast;
  bool alive = true;
  std::string last_change;  ///< discovered, removed, dropped, changed
  int discoveries = 0;      ///< times it was discovered (again after a drop or removal)
  int losses = 0;           ///< times it was dropped (lease expired) or removed (left)
};

/// A process's DDS participant (one per process, but for the agent's brief first one, see
/// AgentNode).
class Participant {
 public:
  struct Options {
    int domain_id = 0;
    std::string profiles_file;                  ///< XML file with the participant profile
    std::string topic_profiles_file;            ///< XML file with the topic profiles
    std::string profile = "mrtmp.participant";  ///< participant profile inside it
    std::string name;                           ///< participant name others see
    /// DDS-Security: the directory deploy/security/make-security.sh filled (CA
    /// certificates, signed governance, one certificate, key and signed permissions per
    /// identity). Empty: no security.
    std::string security_dir;
    /// The identity in security_dir this participant authenticates as, e.g. "world",
    /// "allocator", "agent-r1", "tool" (SecurityIdentity).
    std::string security_identity;
    /// False: the participant stays off the network until Enable(), so that its process
    /// makes every reader and writer first. Fast DDS 2.9 walks a participant's readers
    /// without a lock whenever a writer's liveliness changes (WLP::sub_liveliness_changed)
    /// while adding a reader appends to that list: a reader made while samples flow can
    /// crash the process (a SIGSEGV there, in about one four-agent run in twenty when an
    /// agent makes its cell's readers after the scene came).
    bool start_enabled = true;
    /// s: a participant lease instead of the profile's (0: the profile's). Only for a
    /// participant that lives briefly and leaves: a peer whose lease timer of it fires
    /// while it processes the leave aborts in Fast DDS 2.9 (an assertion in
    /// PDP::check_remote_participant_liveliness); a long lease keeps that timer away.
    double lease_s = 0;
  };

  /// Loads the profile file and creates the participant. Throws ConfigError naming the
  /// file and the profile when either is missing or invalid, or the security file that
  /// is missing or was refused; never falls back to the built-in defaults.
  explicit Participant(const Options& options);
  /// Starts a participant made with start_enabled false: its readers and writers made so
  /// far go on the network together. Throws ConfigError as the constructor does (security
  /// is checked here then). Does nothing when it is started already.
  void Enable();
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  fdds::DomainParticipant* get() const { return participant_; }
  fdds::Publisher* publisher() const { return publisher_; }
  /// The publisher of these partitions (a sender, or "<sender>/<scope>" for each scope),
  /// created on first use. Throws std::logic_error for a partition pattern.
  fdds::Publisher* PublisherFor(const std::vector<std::string>& partitions);
  /// True when the participant authenticates with DDS-Security.
  bool secure() const { return !options_.security_dir.empty(); }
  fdds::Subscriber* subscriber() const { return subscriber_; }
  /// The subscriber whose readers match only writers of these partitions (senders or
  /// their scopes, see the file comment; patterns allowed), created on first use; empty:
  /// the shared subscriber, which reads every partition. Writers of other partitions never
  /// match its readers, and so never wait for their acknowledgements.
  ///
  /// A subscriber's partitions are fixed when it is made. Changing them later unmatches
  /// writers under Fast DDS 2.9's discovery lock, which can deadlock with its liveliness
  /// timer (eProsima/Fast-DDS#6502): a reader that learns late what to read is created
  /// late, on the subscriber of its partitions.
  fdds::Subscriber* SubscriberFor(const std::vector<std::string>& partitions);
  const Options& options() const { return options_; }

  /// The topic `name` of the given type, created on first use.
  fdds::Topic* GetTopic(const std::string& name, fdds::TypeSupport type);

  /// Participants discovered so far (alive or not), as their announcements describe them.
  std::vector<PeerInfo> Peers() const;

  /// The partitions of the writer of a sample (SampleInfo::publication_handle), local or
  /// discovered (Fast DDS reports a remote writer before it matches it); empty when the
  /// writer is unknown.
  std::vector<std::string> WriterPartitions(const fdds::InstanceHandle_t& writer) const;
  /// Records a writer of this participant and its partitions.
  void AddLocalWriter(fdds::DataWriter* writer, const std::vector<std::string>& partitions);
  void RemoveLocalWriter(fdds::DataWriter* writer);
  void ForgetWriterPartitions(const eprosima::fastrtps::rtps::GUID_t& writer);
  /// The GUID the samples of a writer of this participant carry (Fast DDS's DataWriter
  /// keeps the participant's GUID of its making, which DDS-Security changes at Enable).
  eprosima::fastrtps::rtps::GUID_t WriterGuid(const fdds::DataWriter* writer) const;
  void AddLocalReader(fdds::DataReader* reader);
  void RemoveLocalReader(fdds::DataReader* reader);

  /// Times this participant re-announced its endpoints: after its process had been stopped
  /// or starved for longer than a lease, or when a peer that had lost it asked (see Watch
  /// in dds.cpp).
  int reannouncements() const { return reannouncements_.load(); }
  /// Of those, the ones a peer asked for.
  int resyncs_answered() const { return resyncs_answered_.load(); }

  /// Runs `job` soon on a thread of the participant's own, jobs in the order given; jobs
  /// still queued when the participant goes are dropped. For what a Fast DDS callback must
  /// not do itself: Fast DDS may call it holding a lock of its own (a reader's, while it
  /// unmatches a writer), so a callback that waits for a lock another thread holds while
  /// calling into Fast DDS deadlocks. Thread-safe.
  void Defer(std::function<void()> job);

 private:
  class Listener;
  Options options_;
  std::unique_ptr<Listener> listener_;
  std::optional<ParticipantIdLock> id_lock_;  // empty: Fast DDS picks the id
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::mutex topics_mutex_;  // guards topics_ and publishers_
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::Publisher*> publishers_;
  std::map<std::vector<std::string>, fdds::Subscriber*> subscribers_;  // guarded likewise

  void Watch();
  // Throws the ConfigError of a participant Fast DDS would not create or start.
  [[noreturn]] void Refused() const;
  void Reannounce(const std::string& why);
  std::mutex entities_mutex_;  // guards the two lists; held while one is changed
  std::vector<fdds::DataWriter*> local_writers_;
  std::vector<fdds::DataReader*> local_readers_;
  std::atomic<int> reannouncements_{0};
  std::atomic<int> resyncs_answered_{0};
  bool reannounce_ = true;  // false with a discovery server (see the constructor)
  std::mutex watch_mutex_;
  std::condition_variable watch_cv_;
  bool closing_ = false;  // guarded by watch_mutex_
  std::thread watchdog_;
  std::mutex deferred_mutex_;  // guards the queue and its flag
  std::condition_variable deferred_cv_;
  std::deque<std::function<void()>> deferred_;
  bool deferred_closing_ = false;
  std::thread deferred_thread_;  // started by the first Defer
};

/// Participant options from a process's common options (domain, QoS profile file,
/// security directory); `identity` is the certificate it uses when security is on.
Participant::Options ParticipantOptionsFor(const CommonOptions& common, const std::string& name,
                                           const std::string& identity);

/// The DDS-Security identity of a process: "world", "allocator", "tool", or
/// "agent-<robot id>" (deploy/security/make-security.sh makes these).
std::string SecurityIdentity(const std::string& role, const std::string& robot_id = "");

/// Loads an XML profile file once per process. Throws ConfigError naming it.
void LoadProfiles(const std::string& file);

/// Loads the files and checks that the first holds the participant profile and that
/// every topic of `topics` has its data_writer and data_reader profile, without creating
/// anything. Throws ConfigError naming the file and the profile missing.
void CheckProfiles(const std::string& participant_file, const std::string& topic_file,
                   const std::vector<std::string>& topics = {},
                   const std::string& profile = "mrtmp.participant");

/// The textual form of a Fast DDS locator, e.g. "UDPv4:[127.0.0.1]:7411".
std::string LocatorString(const eprosima::fastrtps::rtps::Locator_t& locator);

/// True when a textual locator stays on this host: shared memory or UDP/TCP on 127.0.0.0/8.
bool IsLoopbackOrShm(const std::string& locator);

/// Helpers with no template parameter (dds.cpp).
/// Samples this process dropped because they could not be decoded (see HardenedType).
std::uint64_t UndecodableSamples();

namespace detail {
void CountUndecodable();
}  // namespace detail

/// A generated type support hardened for samples from the network: a payload its
/// deserializer throws on (a bad encapsulation, a member past its end) is dropped and
/// counted (UndecodableSamples) instead of throwing into Fast DDS's receive path, where
/// it would end the process. Every Reader and Writer registers its type through this.
template <class PubSubType>
class HardenedType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      if (PubSubType::deserialize(payload, data)) return true;
    } catch (...) {
    }
    detail::CountUndecodable();
    return false;
  }
};

namespace detail {
fdds::DataWriter* CreateWriter(Participant& participant, fdds::Topic* topic,
                               const std::string& profile,
                               const std::vector<std::string>& partitions);
/// {sender} without scopes, else "<sender>/<scope>" for each.
std::vector<std::string> ScopedPartitions(const std::string& sender,
                                          const std::vector<std::string>& scopes);
/// Passes when a sample's header names its writer's partition (or every partition of the
/// writer is a scope of it), else says why not.
Check CheckSender(const Participant& participant, const std::string& sender,
                        const fdds::InstanceHandle_t& writer);
fdds::DataReader* CreateReader(Participant& participant, fdds::Subscriber* subscriber,
                               fdds::Topic* topic, const std::string& profile,
                               fdds::DataReaderListener* listener);
std::uint64_t NowNs();
}  // namespace detail

/// A typed writer for one topic; its QoS is the data_writer profile named after the topic.
template <class PubSubType>
class Writer {
 public:
  using Msg = typename PubSubType::type;

  /// `scope` non-empty: the writer publishes in partition "<sender>/<scope>" (see the file
  /// comment); it must not be a partition pattern.
  Writer(Participant& participant, const std::string& topic, Identity identity,
         const std::string& scope = {})
      : Writer(participant, topic, std::move(identity),
               scope.empty() ? std::vector<std::string>{} : std::vector<std::string>{scope}) {}
  /// Publishes in "<sender>/<scope>" for every scope (in the sender's partition when there
  /// are none): readers of any one of them match it.
  Writer(Participant& participant, const std::string& topic, Identity identity,
         const std::vector<std::string>& scopes)
      : participant_(participant),
        topic_name_(topic),
        identity_(std::move(identity)),
        partitions_(detail::ScopedPartitions(identity_.sender, scopes)) {
    fdds::Topic* t = participant.GetTopic(topic, fdds::TypeSupport(new HardenedType<PubSubType>()));
    writer_ = detail::CreateWriter(participant, t, topic, partitions_);
    participant.AddLocalWriter(writer_, partitions_);
  }
  ~Writer() {
    participant_.RemoveLocalWriter(writer_);  // no longer re-announced (Participant::Watch)
    const auto guid = participant_.WriterGuid(writer_);
    participant_.PublisherFor(partitions_)->delete_datawriter(writer_);
    // Its samples still queued in readers of this process keep their sender until now.
    participant_.ForgetWriterPartitions(guid);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Stamps the header (schema, role, sender, incarnation, sequence, time) and writes.
  /// Returns false when DDS refused the sample.
  bool Write(Msg& msg) {
    Stamp(msg);
    return writer_->write(&msg);
  }
  /// A message made for this write alone (e.g. by mrtmp::wire).
  bool Write(Msg&& msg) { return Write(msg); }

  /// Disposes the instance whose key `msg` holds (keyed topics).
  bool Dispose(Msg& msg) {
    Stamp(msg);
    return writer_->dispose(&msg, fdds::HANDLE_NIL) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  /// Number of matched readers.
  int matched() const {
    fdds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }

  /// Waits until every sample written so far is acknowledged by the matched reliable
  /// readers, at most `timeout`. Returns true when they are.
  bool WaitForAcknowledgments(std::chrono::duration<double> timeout) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1000000000),
                                     static_cast<uint32_t>(ns % 1000000000));
    return writer_->wait_for_acknowledgments(d) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  std::uint64_t written() const { return seq_.load(); }
  const std::string& topic() const { return topic_name_; }
  fdds::DataWriter* get() const { return writer_; }

 private:
  void Stamp(Msg& msg) {
    auto& h = msg.header();
    h.schema_version(identity_.schema_version);
    h.role(static_cast<std::remove_reference_t<decltype(h.role())>>(identity_.role));
    h.sender(identity_.sender);
    h.incarnation(identity_.incarnation);
    h.seq(++seq_);
    h.stamp_ns(detail::NowNs());
  }

  Participant& participant_;
  std::string topic_name_;
  Identity identity_;
  std::vector<std::string> partitions_;
  fdds::DataWriter* writer_ = nullptr;
  std::atomic<std::uint64_t> seq_{0};
};

/// What a Reader checks before it hands a sample on.
struct ReaderChecks {
  std::uint16_t schema_version = 0;  ///< samples of another schema are rejected
  std::vector<int> allowed_roles;    ///< empty: any role
};

/// A typed reader for one topic; its QoS is the data_reader profile named after the topic.
/// Samples written in another sender's name (see the file comment), from another schema version
/// or an unexpected role, and samples the validator
/// refuses, are rejected: logged (rate-limited), counted, never handed on.
template <class PubSubType>
class Reader {
 public:
  using Msg = typename PubSubType::type;
  /// Called for every accepted sample.
  using OnSample = std::function<void(const Msg&, const fdds::SampleInfo&)>;
  /// Called when an instance stops being alive: its writer disposed it (`disposed`), lost
  /// its liveliness (crashed or cut off: after the profile's lease) or left. `last` is
  /// the last accepted sample of it. An instance that is written again comes back
  /// through OnSample.
  using OnGone = std::function<void(const Msg& last, bool disposed)>;
  /// Passes a valid sample, else says why it is invalid.
  using Validator = std::function<Check(const Msg&)>;

  /// `partitions`: read only the writers of these senders or scopes
  /// (Participant::SubscriberFor); empty: every writer.
  Reader(Participant& participant, const std::string& topic, ReaderChecks checks,
         OnSample on_sample, OnGone on_gone = {}, Validator validator = {},
         const std::vector<std::string>& partitions = {})
      : participant_(participant),
        subscriber_(participant.SubscriberFor(partitions)),
        topic_name_(topic),
        checks_(std::move(checks)),
        on_sample_(std::move(on_sample)),
        on_gone_(std::move(on_gone)),
        validator_(std::move(validator)),
        listener_(this) {
    fdds::Topic* t = participant.GetTopic(topic, fdds::TypeSupport(new HardenedType<PubSubType>()));
    reader_ = detail::CreateReader(participant, subscriber_, t, topic, &listener_);
    participant.AddLocalReader(reader_);
  }
  ~Reader() {
    participant_.RemoveLocalReader(reader_);
    reader_->set_listener(nullptr);
    {
      // Waits for a callback in progress; later ones, and deferred ones, see `closing`
      // and return.
      std::lock_guard<std::mutex> lock(core_->mutex);
      core_->closing = true;
    }
    subscriber_->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  std::uint64_t accepted() const { return accepted_.load(); }
  std::uint64_t rejected() const { return rejected_.load(); }
  const std::string& topic() const { return topic_name_; }

  /// Number of matched writers.
  int matched() const {
    fdds::SubscriptionMatchedStatus status;
    reader_->get_subscription_matched_status(status);
    return status.current_count;
  }
  /// Writers matched now and since the reader was created (rematches counted), as the
  /// listener last heard; unlike matched(), these take no lock of Fast DDS, so they may be
  /// read while holding a lock that a callback takes.
  int writers() const { return writers_now_.load(); }
  int writers_matched() const { return writers_total_.load(); }

 private:
  class Listener : public fdds::DataReaderListener {
   public:
    explicit Listener(Reader* owner) : owner_(owner) {}
    void on_data_available(fdds::DataReader* reader) override {
      std::lock_guard<std::mutex> lock(owner_->core_->mutex);
      if (!owner_->core_->closing) owner_->Drain(reader);
    }
    // Fast DDS calls these two holding the reader's lock when it unmatches a writer (a
    // writer gone or its partitions changed), while on_data_available holds the core's lock
    // and waits for the reader's in take: the writer's instances end on the participant's
    // thread instead.
    void on_liveliness_changed(fdds::DataReader*,
                               const fdds::LivelinessChangedStatus& status) override {
      if (status.not_alive_count_change <= 0) return;
      owner_->DeferWriterLost(status.last_publication_handle);
    }
    void on_subscription_matched(fdds::DataReader*,
                                 const fdds::SubscriptionMatchedStatus& status) override {
      owner_->writers_now_ = status.current_count;
      owner_->writers_total_ = status.total_count;
      if (status.current_count_change >= 0) return;
      owner_->DeferWriterLost(status.last_publication_handle);
    }

   private:
    Reader* owner_;
  };

  void Drain(fdds::DataReader* reader) {
    Msg msg;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        Accept(msg, info);
      } else {
        Gone(info);
      }
    }
  }

  void Accept(const Msg& msg, const fdds::SampleInfo& info) {
    const auto& h = msg.header();
    std::string problem;
    if (const Check sender =
            detail::CheckSender(participant_, h.sender().c_str(), info.publication_handle);
        !sender) {
      problem = sender.error();  // written in another's name: nothing else about it matters
    } else if (h.schema_version() != checks_.schema_version) {
      problem = "schema version " + std::to_string(h.schema_version()) + ", this build speaks " +
                std::to_string(checks_.schema_version) + " (mismatched mrtmp builds)";
    } else if (!checks_.allowed_roles.empty()) {
      const int role = static_cast<int>(h.role());
      bool ok = false;
      for (int r : checks_.allowed_roles) ok = ok || r == role;
      if (!ok) problem = "written by role " + std::to_string(role) + ", which may not write here";
    }
    if (problem.empty() && validator_) {
      try {
        if (const Check valid = validator_(msg); !valid)
          problem = valid.error().empty() ? "invalid sample" : valid.error();
      } catch (const std::exception& e) {
        problem = std::string("validator failed: ") + e.what();
      }
    }
    if (!problem.empty()) {
      Reject("a sample", " from '" + std::string(h.sender()) + "'", problem);
      return;
    }
    const std::uint64_t order = ++accepted_;
    if (on_gone_) last_[info.instance_handle] = {msg, info.publication_handle, order};
    try {
      on_sample_(msg, info);
    } catch (const std::exception& e) {
      spdlog::error("handling a sample on {} failed: {}", topic_name_, e.what());
    }
  }

  // Counts a refused sample or disposal and logs it (rate-limited).
  void Reject(const char* what, const std::string& from, const std::string& why) {
    ++rejected_;
    if (reject_log_.ShouldLog()) {
      spdlog::warn("rejected {} on {}{}: {} ({} rejected so far)", what, topic_name_, from, why,
                   rejected_.load());
    }
  }

  void Gone(const fdds::SampleInfo& info) {
    if (!on_gone_) return;
    auto it = last_.find(info.instance_handle);
    if (it == last_.end()) return;
    // Only the writer of an instance's last sample may end it: a disposal from another
    // writer (another robot's agent disposing r2's key) is refused like a forged sample.
    if (info.publication_handle != it->second.writer) {
      Reject("a disposal", "", "not from the writer of the instance");
      return;
    }
    const Msg last = it->second.msg;
    last_.erase(it);
    Notify(last, info.instance_state == fdds::NOT_ALIVE_DISPOSED_INSTANCE_STATE);
  }

  void DeferWriterLost(const fdds::InstanceHandle_t& writer) {
    if (!on_gone_) return;
    // Samples accepted after this (the writer came back before the job ran) keep their
    // instances.
    const std::uint64_t upto = accepted_.load();
    participant_.Defer([core = core_, writer, upto] {
      std::lock_guard<std::mutex> lock(core->mutex);
      if (!core->closing) core->owner->WriterLost(writer, upto);
    });
  }

  // Every instance last written by `writer`, in a sample accepted up to `upto`, is gone.
  void WriterLost(const fdds::InstanceHandle_t& writer, std::uint64_t upto) {
    if (!on_gone_) return;
    for (auto it = last_.begin(); it != last_.end();) {
      if (it->second.writer == writer && it->second.order <= upto) {
        Notify(it->second.msg, false);
        it = last_.erase(it);
      } else {
        ++it;
      }
    }
  }

  void Notify(const Msg& last, bool disposed) {
    try {
      on_gone_(last, disposed);
    } catch (const std::exception& e) {
      spdlog::error("handling a lost instance on {} failed: {}", topic_name_, e.what());
    }
  }

  struct Last {
    Msg msg;
    fdds::InstanceHandle_t writer;
    std::uint64_t order = 0;  // accepted() when it was accepted
  };

  Participant& participant_;
  fdds::Subscriber* subscriber_;
  std::string topic_name_;
  ReaderChecks checks_;
  OnSample on_sample_;
  OnGone on_gone_;
  Validator validator_;
  Listener listener_;
  fdds::DataReader* reader_ = nullptr;
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<int> writers_now_{0};
  std::atomic<int> writers_total_{0};
  RateLimitedLog reject_log_;
  // What the listener's callbacks and the deferred jobs share, kept alive by the jobs.
  struct Core {
    explicit Core(Reader* r) : owner(r) {}
    std::mutex mutex;  // serialises the callbacks and the deferred jobs
    bool closing = false;
    Reader* owner;
  };
  std::shared_ptr<Core> core_ = std::make_shared<Core>(this);
  std::map<fdds::InstanceHandle_t, Last> last_;  // guarded by core_->mutex
};

}  // namespace mrtmp::dds
