#pragma once
// A small layer over Fast DDS 2.9 for the nodes: one participant per process created from a named
// participant profile of the XML file (deploy/qos/hov_profiles.xml, or the file named by
// FASTRTPS_DEFAULT_PROFILES_FILE), typed writers and readers created from named QoS profiles.
//
// Delivery on one host (Fast DDS data sharing): a participant profile with the property
// hov.data_sharing = on (deploy/qos/hov_profiles.xml: hov_participant_shm) makes every writer and
// reader of a non-keyed bounded type (the per-period control topics) use data sharing, kind ON: a
// writer or reader that cannot is an error at creation, never a silent fall back to the transport.
// Such a reader takes the _data_sharing twin of its profile (best effort; the writers stay reliable).
// Everything else (keyed types; any participant without the property, e.g. hov_participant for UDP
// and several hosts) has data sharing OFF, stated, since Fast DDS's default (AUTOMATIC) would switch
// it on by itself between processes of one host, bypassing the transport the profile chose.
// Reader::data_sharing_writers() says how many matched writers deliver through it (the proof).
//
// Readers never block the control step: Fast DDS's listener thread takes every sample into a
// small mutex-protected mailbox (the latest sample plus counters, and when it was received), and the
// node's loop swaps the latest one out with try_take_latest() or wait_take_until() (no copy). Missed deadlines reach the node as a counter it polls
// (deadline_misses()) and, optionally, a callback run on the listener thread.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "middleware/participant_limits.hpp"
#include "safety/source_guard.hpp"

namespace hov::mw {

template <class PubSub>
struct TopicSpec;  // middleware/topics.hpp: the table of the system's topics

class MiddlewareError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Wall-clock time for the publish_time_ns header field (CLOCK_REALTIME, ns).
std::int64_t wall_time_ns();

/// The default profiles file: $FASTRTPS_DEFAULT_PROFILES_FILE, else qos/hov_profiles.xml in the
/// data directory (core/data_files.hpp: $HOV_DATA_DIR, else ../share/hov_ftc from the program).
std::string default_profiles_file();

/// How a process joins the DDS network (every program's --profiles, --participant-profile,
/// --interface, --discovery-server and --security options; add_participant_options() in participant_cli.hpp).
/// The profile gives the transports and QoS; the other fields adapt it to one host of one
/// deployment without a per-host XML file.
struct ParticipantOptions {
  enum class Role { client, super_client };

  int domain = 0;
  std::string profiles_file = default_profiles_file();
  std::string profile = "hov_participant";
  /// IPv4 addresses the UDPv4 transports may use (Fast DDS interfaceWhiteList), plus loopback for
  /// participants of the same host; empty = all, or with security loopback only.
  std::vector<std::string> interfaces;
  /// Discovery servers "IP:PORT", in server-id order (id 0 first, as `fast-discovery-server -i 0`).
  /// Empty: simple (multicast) discovery, unless ROS_DISCOVERY_SERVER is set (Fast DDS's own rule).
  std::vector<std::string> discovery_servers;
  /// With discovery servers: a client learns only the endpoints that match its own; a super
  /// client (monitor, recorder, topic tool) learns every endpoint of the domain.
  Role role = Role::client;
  /// DDS Security identity directory (made by hov_pki: identity_ca.pem, cert.pem, key.pem,
  /// permissions_ca.pem, governance.p7s, permissions.p7s); empty = security off.
  std::string security_dir;
  /// The IPv4 addresses of the other hosts of the deployment for unicast discovery (see
  /// participant_qos()), which is also on without peers when security is; this host's own
  /// addresses are always peers.
  std::vector<std::string> peers;
  /// The most participants of the domain this one keeps, itself included (Fast DDS
  /// allocation.participants.maximum): the announcement of one more is dropped before it costs a
  /// proxy, a handshake or any traffic. 0: with security kSecuredParticipantsPerHost per host (this
  /// one and each --peer), without it Fast DDS's default (no bound). hov_launch sizes it from the
  /// stack file.
  int max_participants = 0;
};


/// The DomainParticipantQos that `options` describes: the profile's QoS with the allow-list, the
/// discovery servers and the security properties applied. Throws MiddlewareError naming the
/// option, file or value at fault. Loads the profiles file.
///
/// With security or peers (and no discovery servers) discovery is unicast: the participant listens for
/// metatraffic on one unicast locator per address (its --interface addresses, else 127.0.0.1) and
/// announces itself to the initial peers (those addresses and --peer). Fast DDS 2.9.1 matches the
/// secure builtin endpoints of a remote participant through temporary proxies shared by its
/// receive threads (fixed in 2.9.2, eProsima/Fast-DDS#3373); with multicast and unicast
/// metatraffic on two threads, about one secured start in three left a pair of participants whose
/// endpoints never matched (2 of 4 runs here), with unicast only none did (8 of 8).
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const ParticipantOptions& options);

class Participant {
 public:
  /// Loads `profiles_file` (throws MiddlewareError naming it if it cannot be parsed) and creates a
  /// participant on `domain` from `participant_profile`.
  /// `listener` (optional, e.g. a tool's discovery listener) must outlive the participant.
  Participant(int domain, const std::string& profiles_file = default_profiles_file(),
              const std::string& participant_profile = "hov_participant",
              eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);
  /// The participant that `options` describes (see participant_qos()).
  explicit Participant(const ParticipantOptions& options,
                       eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  /// The profile's hov.data_sharing property is on: endpoints of eligible types use data sharing.
  bool data_sharing() const { return data_sharing_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain() const { return domain_; }

  /// The topic `name` of type PubSubType (registered once per participant).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    auto* data_type = new PubSubType();
    // Fast DDS 2.9.1 crashes (TypeObjectFactory::build_dynamic_type -> DynamicType::get_all_members,
    // on a discovery thread) when it builds dynamic types from the TypeObject of keyed types that
    // remote endpoints announce, about once in ten starts of two nodes. Type objects are neither
    // generated (idl/CMakeLists.txt) nor announced in discovery.
    data_type->auto_fill_type_object(false);
    data_type->auto_fill_type_information(false);
    eprosima::fastdds::dds::TypeSupport type(data_type);
    type.register_type(participant_);
    auto* t = participant_->create_topic(name, type.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw MiddlewareError("cannot create topic " + name);
    topics_.emplace(name, t);
    return t;
  }

 private:
  int domain_;
  bool data_sharing_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;

  /// With a bound on participants (ParticipantOptions::max_participants): a new announcement every
  /// kReannouncePeriod. Fast DDS 2.9 reads a participant's announcement once per sequence number:
  /// one that arrives while the receiver is full is dropped, and its periodic repeats (the same
  /// sequence number) are ignored as duplicates, so a participant that joined during a flood was
  /// never discovered by the flooded side (issue 21). A changed user data makes the next
  /// announcement a new sample (RTPSParticipantImpl::update_attributes), read again everywhere.
  void reannounce_periodically();
  std::thread reannouncer_;
  std::mutex reannounce_mutex_;
  std::condition_variable reannounce_wake_;
  bool stopping_ = false;
};

/// Fast DDS 2.9 can deliver samples of PubSubType by data sharing: bounded and not keyed.
template <class PubSubType>
bool data_sharing_eligible() {
  const PubSubType type;
  return type.is_bounded() && !type.m_isGetKeyDefined;
}

/// The data_reader profile a reader of PubSubType uses on `participant`: `profile`, or on a
/// participant with data sharing its twin `profile`_data_sharing for an eligible type, whose XML
/// says how it reads (control_reader_data_sharing: by data sharing, best effort;
/// monitor_reader_data_sharing: by the transport, reliable; deploy/qos/hov_profiles.xml says why).
template <class PubSubType>
std::string reader_profile(const Participant& participant, const std::string& profile) {
  return participant.data_sharing() && data_sharing_eligible<PubSubType>() ? profile + "_data_sharing" : profile;
}

/// The data-sharing policy of an endpoint of PubSubType on `participant` (see the top of this file).
template <class PubSubType>
void set_data_sharing(eprosima::fastdds::dds::DataSharingQosPolicy& policy, const Participant& participant) {
  if (participant.data_sharing() && data_sharing_eligible<PubSubType>()) {
    policy.on("");  // the default shared directory (/dev/shm) and data-sharing domain (this host)
  } else {
    policy.off();
  }
}

/// How many of `writers` deliver to this process by data sharing: writers of another process
/// (`reader` is one of this process's GUIDs) whose payload pool this process has mapped (Fast DDS's
/// segment fast_datasharing_<guid prefix>_<entity id>, which a data-sharing reader opens when it
/// matches the writer). A writer of this process is delivered in-process (Fast DDS's intraprocess
/// path) although its pool is in this process's maps. Reads /proc/self/maps once: not for the
/// control step.
int data_sharing_writers(const std::vector<eprosima::fastrtps::rtps::GUID_t>& writers,
                         const eprosima::fastrtps::rtps::GUID_t& reader);

/// Wakes a node that waits on several readers at once: every reader given this object notifies it
/// when data arrives, and the node sleeps in wait_until() rather than polling.
class Wakeup {
 public:
  void notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }
  /// Returns true if notify() was called since the generation `seen` (updated), false at `deadline`.
  bool wait_until(std::uint64_t& seen, std::chrono::steady_clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    const bool woke = cv_.wait_until(lock, deadline, [&] { return generation_ != seen; });
    seen = generation_;
    return woke;
  }
  std::uint64_t generation() {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

/// Counts offered-deadline misses of a writer.
class WriterStatus : public eprosima::fastdds::dds::DataWriterListener {
 public:
  void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                  const eprosima::fastdds::dds::OfferedDeadlineMissedStatus& status) override {
    deadline_misses_ = status.total_count;
  }
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
    matched_ = status.current_count;
  }
  std::uint64_t deadline_misses() const { return deadline_misses_; }
  int matched() const { return matched_; }

 private:
  std::atomic<std::uint64_t> deadline_misses_{0};
  std::atomic<int> matched_{0};
};

template <class PubSubType>
class Writer {
 public:
  using Sample = typename PubSubType::type;
  /// deadline_seconds > 0 replaces the profile's deadline (nodes derive it from the control period).
  Writer(Participant& participant, const std::string& topic, const std::string& profile, double deadline_seconds = 0.0) {
    auto* t = participant.topic<PubSubType>(topic);
    eprosima::fastdds::dds::DataWriterQos qos;
    if (participant.publisher()->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw MiddlewareError("no data_writer profile '" + profile + "' in the QoS profiles (topic " + topic + ")");
    }
    if (deadline_seconds > 0.0) qos.deadline().period = eprosima::fastrtps::Duration_t(static_cast<long double>(deadline_seconds));
    set_data_sharing<PubSubType>(qos.data_sharing(), participant);
    writer_ = participant.publisher()->create_datawriter(t, qos, &status_, eprosima::fastdds::dds::StatusMask::all());
    if (writer_ == nullptr) {
      throw MiddlewareError("cannot create writer on " + topic + " with profile " + profile +
                            (participant.data_sharing() ? " and data sharing on (see the Fast DDS errors above)" : "") +
                            " (with DDS Security: this identity's permissions may not allow publishing it)");
    }
    publisher_ = participant.publisher();
  }
  ~Writer() {
    if (writer_ != nullptr) publisher_->delete_datawriter(writer_);
  }
  /// A writer of `topic` with the table's writer profile (middleware/topics.hpp).
  Writer(Participant& participant, const TopicSpec<PubSubType>& topic, double deadline_seconds = 0.0)
      : Writer(participant, topic.name, topic.writer_profile, deadline_seconds) {}
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Stamps header().publish_time_ns and writes. Returns false if Fast DDS refused the sample.
  bool write(Sample& sample) {
    sample.header().publish_time_ns(wall_time_ns());
    const bool ok = writer_->write(&sample);
    if (ok) ++written_;
    return ok;
  }
  std::uint64_t written() const { return written_; }
  /// This writer's identity, as readers see it in SampleOrigin::writer.
  safety::WriterId id() const {
    safety::WriterId id{};
    const auto& guid = writer_->guid();
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), id.begin());
    std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), id.begin() + 12);
    return id;
  }
  std::uint64_t deadline_misses() const { return status_.deadline_misses(); }
  int matched() const { return status_.matched(); }
  eprosima::fastdds::dds::DataWriter* get() const { return writer_; }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  WriterStatus status_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::uint64_t written_ = 0;
};

/// Where a sample came from, handed to a reader's admission check with the sample.
struct SampleOrigin {
  safety::WriterId writer{};     ///< the DDS GUID of the writer that sent it
  std::int64_t received_ns = 0;  ///< steady clock (ns since its epoch) when the listener took it
};

/// Monotonic time for SampleOrigin.received_ns and the SourceGuard (steady clock, ns).
inline std::int64_t steady_time_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// How a Reader is built: everything the listener uses is fixed before the DDS reader exists, so no
/// sample can arrive before its admission check and vehicle filter are in place.
template <class Sample>
struct ReaderOptions {
  std::string profile = "control_reader";  ///< data_reader profile of the QoS XML
  /// true: the listener keeps the latest sample (control inputs); false: samples stay in the DDS
  /// history and the node takes each with take_next() (keyed topics such as thruster health, where
  /// every instance's sample matters).
  bool mailbox = true;
  double deadline_seconds = 0.0;  ///< > 0 replaces the profile's requested deadline
  /// >= 0: only samples of this vehicle enter the mailbox or are returned by take_next(); the
  /// others (another vehicle's stack on the same domain) are counted in other_vehicle().
  long vehicle_id = -1;
  /// Run on every sample of this vehicle before it enters the mailbox (listener thread) or is
  /// returned by take_next(): nullptr admits, else the reason it is rejected. So an invalid sample
  /// never pushes a valid one out of the mailbox.
  std::function<const char*(const Sample&, const SampleOrigin&)> admission;
  std::function<void(std::uint64_t total_misses)> on_deadline_missed;
  /// Notified whenever a sample enters the mailbox (nodes waiting on several inputs).
  Wakeup* wakeup = nullptr;
  /// Mailbox mode: if set, every admitted sample is handed to this on the listener thread instead
  /// of the mailbox (no wake-up of a node thread; what hov_pingpong --answer-in listener measures).
  std::function<void(const Sample&, const SampleOrigin&)> deliver;
};

/// The common ways to build a reader, so a call site says which it is:
///   Reader<T> r(participant, topic, mw::mailbox("control_reader"))  the latest sample (try_take_latest, wait_take)
///   Reader<T> r(participant, topic, mw::queue("health_reader"))     every sample (take_next)
/// (ReaderOptions for the rest: an admission check, a vehicle filter, a deadline callback.)
struct ReaderMode {
  std::string profile;
  bool mailbox = true;
  double deadline_seconds = 0.0;  ///< > 0 replaces the profile's requested deadline
};
/// (An empty profile, with a TopicSpec: the table's reader profile of that topic.)
inline ReaderMode mailbox(std::string profile = "", double deadline_seconds = 0.0) {
  return ReaderMode{std::move(profile), true, deadline_seconds};
}
inline ReaderMode queue(std::string profile = "", double deadline_seconds = 0.0) {
  return ReaderMode{std::move(profile), false, deadline_seconds};
}

/// A reader: in mailbox mode its listener keeps the latest sample and the node takes it without
/// blocking; in queue mode samples stay in the DDS history for take_next().
template <class PubSubType>
class Reader : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Sample = typename PubSubType::type;
  using DeadlineCallback = std::function<void(std::uint64_t total_misses)>;
  using Options = ReaderOptions<Sample>;

  Reader(Participant& participant, const std::string& topic, Options options)
      : admission_(std::move(options.admission)),
        deliver_(std::move(options.deliver)),
        on_deadline_missed_(std::move(options.on_deadline_missed)),
        wakeup_(options.wakeup),
        mailbox_(options.mailbox) {
    if (options.vehicle_id >= 0) {
      filter_vehicle_ = true;
      vehicle_id_ = static_cast<unsigned>(options.vehicle_id);
    }
    auto* t = participant.topic<PubSubType>(topic);
    eprosima::fastdds::dds::DataReaderQos qos;
    const std::string profile = reader_profile<PubSubType>(participant, options.profile);
    if (participant.subscriber()->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
      throw MiddlewareError("no data_reader profile '" + profile + "' in the QoS profiles (topic " + topic +
                            (profile == options.profile ? std::string(")")
                                                        : "; a participant with hov.data_sharing on reads the control topics "
                                                          "with the _data_sharing twin of each reader profile)"));
    }
    if (options.deadline_seconds > 0.0) {
      qos.deadline().period = eprosima::fastrtps::Duration_t(static_cast<long double>(options.deadline_seconds));
    }
    // A twin profile's data-sharing kind is the XML's; every other reader's is set here.
    if (profile == options.profile) set_data_sharing<PubSubType>(qos.data_sharing(), participant);
    data_sharing_ = qos.data_sharing().kind() == eprosima::fastdds::dds::ON;
    reader_ = participant.subscriber()->create_datareader(t, qos, this, eprosima::fastdds::dds::StatusMask::all());
    if (reader_ == nullptr) {
      throw MiddlewareError("cannot create reader on " + topic + " with profile " + profile +
                            (participant.data_sharing() ? " and data sharing on (see the Fast DDS errors above)" : "") +
                            " (with DDS Security: this identity's permissions may not allow subscribing to it)");
    }
    subscriber_ = participant.subscriber();
  }
  Reader(Participant& participant, const std::string& topic, const ReaderMode& mode)
      : Reader(participant, topic, options_of(mode)) {}
  /// A reader of `topic` (middleware/topics.hpp); mode.profile empty: the table's reader profile.
  Reader(Participant& participant, const TopicSpec<PubSubType>& topic, ReaderMode mode)
      : Reader(participant, topic.name, with_profile(std::move(mode), topic.reader_profile)) {}
  ~Reader() override {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Moves the newest sample not yet taken into `out` (a swap: no copy, and no allocation once the
  /// samples' sequences have their capacity); false if none arrived since the last take.
  /// `received_ns` (optional): when the listener received it (wall clock, ns; the latency trace).
  /// `received_steady_ns` (optional): the same on the steady clock (steady_time_ns(); ages).
  bool try_take_latest(Sample& out, std::int64_t* received_ns = nullptr, std::int64_t* received_steady_ns = nullptr) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fresh_) return false;
    hand_over(out, received_ns, received_steady_ns);
    return true;
  }
  /// Waits up to `timeout` for a fresh sample (for lockstep mode and tests).
  bool wait_take(Sample& out, std::chrono::nanoseconds timeout) {
    return wait_take_until(out, std::chrono::steady_clock::now() + timeout);
  }
  /// Waits until the absolute monotonic time `deadline` for a fresh sample (woken by the listener).
  bool wait_take_until(Sample& out, std::chrono::steady_clock::time_point deadline, std::int64_t* received_ns = nullptr,
                       std::int64_t* received_steady_ns = nullptr) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!arrived_.wait_until(lock, deadline, [this] { return fresh_; })) return false;
    hand_over(out, received_ns, received_steady_ns);
    return true;
  }
  /// Only samples of this vehicle enter the mailbox or are returned by take_next(); the others
  /// (another vehicle's stack on the same domain) are counted in other_vehicle().
  void accept_only_vehicle(unsigned vehicle_id) {
    filter_vehicle_ = true;
    vehicle_id_ = vehicle_id;
  }

  /// Queue mode: takes the next valid sample from the DDS history (never blocks).
  bool take_next(Sample& out) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (filter_vehicle_ && out.vehicle_id() != vehicle_id_) {
        ++other_vehicle_;
        continue;
      }
      if (!admit(out, origin_of(info))) continue;
      ++received_;
      return true;
    }
    return false;
  }
  /// Mailbox mode: samples replaced by a newer one before the node took them.
  std::uint64_t superseded() const { return superseded_; }
  std::uint64_t other_vehicle() const { return other_vehicle_; }
  std::uint64_t received() const { return received_; }
  std::uint64_t deadline_misses() const { return deadline_misses_; }
  /// Samples DDS reported lost to this reader (a reliable writer dropped them from its history
  /// before this reader acknowledged them, or a best-effort gap): they will never arrive.
  std::uint64_t lost() const { return lost_; }
  eprosima::fastdds::dds::DataReader* get() const { return reader_; }

  /// Data arriving on this reader also notifies `wakeup` (set before data flows).
  void set_wakeup(Wakeup* wakeup) { wakeup_ = wakeup; }

  /// Admission check run on every sample of this vehicle before it enters the mailbox (listener
  /// thread) or is returned by take_next(): nullptr admits, else the reason it is rejected. So an
  /// invalid sample never pushes a valid one out of the mailbox. Given only through
  /// ReaderOptions::admission, so it is in place before the listener is attached (a setter
  /// called afterwards let a sample through unchecked and raced with the listener thread).
  using Admission = std::function<const char*(const Sample&, const SampleOrigin&)>;
  /// Samples the admission check rejected, and the reason and sequence of the last one.
  std::uint64_t rejected() const { return rejected_; }
  const char* last_reject_reason() const { return last_reject_reason_; }
  std::uint64_t last_reject_sequence() const { return last_reject_sequence_; }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    if (!mailbox_) {
      if (Wakeup* w = wakeup_.load()) w->notify();
      return;
    }
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&incoming_, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t received_ns = wall_time_ns();
      if (!info.valid_data) continue;
      if (filter_vehicle_ && incoming_.vehicle_id() != vehicle_id_) {
        ++other_vehicle_;
        continue;
      }
      const SampleOrigin origin = origin_of(info);
      if (!admit(incoming_, origin)) continue;
      if (deliver_) {
        ++received_;
        deliver_(incoming_, origin);
        continue;
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (fresh_) ++superseded_;
        std::swap(latest_, incoming_);  // incoming_'s buffers are reused by the next take
        latest_received_ns_ = received_ns;
        latest_received_steady_ns_ = origin.received_ns;
        fresh_ = true;
      }
      ++received_;
      arrived_.notify_one();
      if (Wakeup* w = wakeup_.load()) w->notify();
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader* reader,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    matched_ = status.current_count;
    if (!data_sharing_) return;
    // Fast DDS 2.9's get_matched_publications() is unsupported: the matched writers are tracked
    // from the match events, and each is checked for the pool a data-sharing reader maps (Fast DDS
    // opens it before it reports the match, StatefulReader::matched_writer_add).
    std::lock_guard<std::mutex> lock(matched_writers_mutex_);
    const auto writer = eprosima::fastrtps::rtps::iHandle2GUID(status.last_publication_handle);
    if (status.current_count_change > 0) {
      matched_writers_.push_back(writer);
    } else if (status.current_count_change < 0) {
      matched_writers_.erase(std::remove(matched_writers_.begin(), matched_writers_.end(), writer), matched_writers_.end());
    }
    data_sharing_writers_ = ::hov::mw::data_sharing_writers(matched_writers_, reader->guid());
  }
  /// Writers currently matched with this reader.
  int matched() const { return matched_; }
  /// Of those, the writers that deliver by data sharing (0 unless the participant's profile has it on).
  int data_sharing_writers() const { return data_sharing_writers_; }
  /// The topic's type can be delivered by data sharing (bounded, not keyed: the control topics).
  bool data_sharing_eligible() const { return ::hov::mw::data_sharing_eligible<PubSubType>(); }

  void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                    const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override {
    deadline_misses_ = status.total_count;
    if (on_deadline_missed_) on_deadline_missed_(static_cast<std::uint64_t>(status.total_count));
  }
  void on_sample_lost(eprosima::fastdds::dds::DataReader*, const eprosima::fastdds::dds::SampleLostStatus& status) override {
    lost_ = static_cast<std::uint64_t>(status.total_count);
  }

 private:
  void hand_over(Sample& out, std::int64_t* received_ns, std::int64_t* received_steady_ns) {  // mutex_ held
    std::swap(out, latest_);
    if (received_ns != nullptr) *received_ns = latest_received_ns_;
    if (received_steady_ns != nullptr) *received_steady_ns = latest_received_steady_ns_;
    fresh_ = false;
  }
  static ReaderMode with_profile(ReaderMode mode, const char* fallback) {
    if (mode.profile.empty()) mode.profile = fallback;
    return mode;
  }
  static Options options_of(const ReaderMode& mode) {
    Options options;
    options.profile = mode.profile;
    options.mailbox = mode.mailbox;
    options.deadline_seconds = mode.deadline_seconds;
    return options;
  }
  static SampleOrigin origin_of(const eprosima::fastdds::dds::SampleInfo& info) {
    SampleOrigin origin;
    const auto& guid = info.sample_identity.writer_guid();
    std::copy(std::begin(guid.guidPrefix.value), std::end(guid.guidPrefix.value), origin.writer.begin());
    std::copy(std::begin(guid.entityId.value), std::end(guid.entityId.value), origin.writer.begin() + 12);
    origin.received_ns = steady_time_ns();
    return origin;
  }
  bool admit(const Sample& sample, const SampleOrigin& origin) {
    if (!admission_) return true;
    const char* reason = admission_(sample, origin);
    if (reason == nullptr) return true;
    last_reject_reason_ = reason;
    last_reject_sequence_ = sample.header().source_sequence();
    ++rejected_;
    return false;
  }

  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  Admission admission_;
  std::function<void(const Sample&, const SampleOrigin&)> deliver_;
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<const char*> last_reject_reason_{""};
  std::atomic<std::uint64_t> last_reject_sequence_{0};
  DeadlineCallback on_deadline_missed_;
  std::atomic<Wakeup*> wakeup_{nullptr};
  std::atomic<int> matched_{0};
  bool data_sharing_ = false;
  std::mutex matched_writers_mutex_;
  std::vector<eprosima::fastrtps::rtps::GUID_t> matched_writers_;  // only with data sharing
  std::atomic<int> data_sharing_writers_{0};
  bool mailbox_ = true;
  std::atomic<bool> filter_vehicle_{false};
  std::atomic<unsigned> vehicle_id_{0};
  std::atomic<std::uint64_t> superseded_{0};
  std::atomic<std::uint64_t> other_vehicle_{0};
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable arrived_;
  Sample incoming_{};  // only touched by the listener thread
  Sample latest_{};
  std::int64_t latest_received_ns_ = 0, latest_received_steady_ns_ = 0;
  bool fresh_ = false;
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> deadline_misses_{0};
  std::atomic<std::uint64_t> lost_{0};
};

}  // namespace hov::mw
