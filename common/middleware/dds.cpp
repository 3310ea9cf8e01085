#include "middleware/dds.hpp"
#include "middleware/fastdds_log.hpp"
#include "middleware/identity_check.hpp"

#include <arpa/inet.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/attributes/PropertyPolicy.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/config.hpp"
#include "core/data_files.hpp"

#if defined(__SANITIZE_ADDRESS__)
// Debian's libfastrtps 2.9.1 deletes an RTPSReader with a mismatched size inside the library
// (~RTPSReader, allocated as StatisticsReaderImpl), which AddressSanitizer reports as
// new-delete-type-mismatch. That one check is off in every program that links the middleware;
// all other ASan and UBSan checks stay on.
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
// Its security plugins also leak OpenSSL objects after a failed authentication (a participant of
// another CA, or without a certificate: the intruders of tests/dds/security_test.cpp), which
// LeakSanitizer reports at exit inside libcrypto. The project calls OpenSSL only through Fast DDS.
extern "C" const char* __lsan_default_suppressions() { return "leak:libcrypto.so\n"; }
#endif

namespace hov::mw {

using namespace eprosima::fastdds::dds;

std::int64_t wall_time_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::string default_profiles_file() {
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env != nullptr && *env != '\0') return env;
  return (data_dir() / "qos/hov_profiles.xml").string();
}

namespace {

namespace fs = std::filesystem;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;

constexpr const char* kLoopback = "127.0.0.1";
constexpr const char* kDataSharingProperty = "hov.data_sharing";

void load_profiles(const std::string& profiles_file) {
  if (const char* why = why_not_a_regular_file(profiles_file)) {
    throw MiddlewareError(profiles_file + ": the QoS profiles: " + why + " (give --profiles FILE or set FASTRTPS_DEFAULT_PROFILES_FILE; the default is qos/hov_profiles.xml in the data directory " + data_dir().string() + ", " + data_dir_origin() + ")");
  }
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw MiddlewareError(profiles_file + ": cannot parse the QoS profiles (see the XMLPARSER errors above)");
  }
}

bool valid_ipv4(const std::string& text) {
  in_addr address{};
  return ::inet_pton(AF_INET, text.c_str(), &address) == 1;
}

/// Applies `change` to a copy of every UDPv4 user transport (the descriptors of a loaded profile
/// are shared with every participant made from it). Returns whether there was one.
template <class Change>
bool modify_udp_transports(DomainParticipantQos& qos, Change change) {
  bool any = false;
  for (auto& transport : qos.transport().user_transports) {
    const auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(transport);
    if (!udp) continue;
    auto copy = std::make_shared<UDPv4TransportDescriptor>(*udp);
    change(*copy);
    transport = copy;
    any = true;
  }
  return any;
}

/// Every UDPv4 transport of the profile may use only `interfaces`.
void apply_interfaces(DomainParticipantQos& qos, const ParticipantOptions& o) {
  for (const auto& address : o.interfaces) {
    if (!valid_ipv4(address)) {
      throw MiddlewareError("--interface " + address + ": not an IPv4 address (e.g. 10.77.0.1)");
    }
  }
  const bool any_udp = modify_udp_transports(qos, [&](UDPv4TransportDescriptor& udp) {
    auto& allowed = udp.interfaceWhiteList;
    allowed.insert(allowed.end(), o.interfaces.begin(), o.interfaces.end());
    // Loopback stays allowed: Fast DDS reaches participants of the same host (a discovery server
    // next to its clients, a tool) through it; without it they never discover each other.
    if (std::find(allowed.begin(), allowed.end(), kLoopback) == allowed.end()) allowed.push_back(kLoopback);
  });
  if (!any_udp) {
    throw MiddlewareError(o.profiles_file + ": participant profile '" + o.profile +
                          "' has no UDPv4 user transport, so --interface cannot restrict it (use hov_participant)");
  }
}

/// Fast DDS's Discovery Server protocol. Server i has the GUID prefix that
/// `fast-discovery-server -i i` uses, at the given unicast locator.
void apply_discovery_servers(DomainParticipantQos& qos, const ParticipantOptions& o) {
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol =
      o.role == ParticipantOptions::Role::super_client ? DiscoveryProtocol_t::SUPER_CLIENT : DiscoveryProtocol_t::CLIENT;
  discovery.m_DiscoveryServers.clear();
  for (std::size_t id = 0; id < o.discovery_servers.size(); ++id) {
    const std::string& server = o.discovery_servers[id];
    const std::size_t colon = server.rfind(':');
    const std::string ip = colon == std::string::npos ? server : server.substr(0, colon);
    long port = 11811;
    if (colon != std::string::npos) {
      char* end = nullptr;
      port = std::strtol(server.c_str() + colon + 1, &end, 10);
      if (end == server.c_str() + colon + 1 || *end != '\0' || port < 1 || port > 65535) port = -1;
    }
    if (!valid_ipv4(ip) || port < 0) {
      throw MiddlewareError("--discovery-server " + server + ": expected IPv4:PORT, e.g. 10.77.0.1:11811");
    }
    eprosima::fastdds::rtps::RemoteServerAttributes attributes;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(static_cast<int>(id), attributes.guidPrefix)) {
      throw MiddlewareError("--discovery-server: at most 256 servers");
    }
    eprosima::fastrtps::rtps::Locator_t locator;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, ip);
    locator.port = static_cast<std::uint32_t>(port);
    attributes.metatrafficUnicastLocatorList.push_back(locator);
    discovery.m_DiscoveryServers.push_back(attributes);
  }
}

/// The builtin DDS Security plugins (PKI-DH authentication, Access-Permissions, AES-GCM-GMAC),
/// configured from one identity directory made by hov_pki.
void apply_security(DomainParticipantQos& qos, const ParticipantOptions& o) {
  const fs::path dir = o.security_dir;
  if (!fs::is_directory(dir)) {
    throw MiddlewareError("--security " + o.security_dir + ": no such identity directory (make one with hov_pki init)");
  }
  auto file = [&](const char* name) {
    const fs::path p = fs::absolute(dir / name);
    if (!fs::is_regular_file(p)) {
      throw MiddlewareError("--security " + o.security_dir + ": missing " + p.string() +
                            " (an identity directory from hov_pki has identity_ca.pem, cert.pem, key.pem, "
                            "permissions_ca.pem, governance.p7s, permissions.p7s)");
    }
    return "file://" + p.string();  // Fast DDS 2.9 accepts only the file:// form
  };
  auto& properties = qos.properties().properties();
  const std::pair<const char*, std::string> settings[] = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", file("identity_ca.pem")},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file("cert.pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", file("key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", file("permissions_ca.pem")},
      {"dds.sec.access.builtin.Access-Permissions.governance", file("governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions", file("permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  for (const auto& [name, value] : settings) properties.emplace_back(name, value);
  check_identity(o.security_dir, o.domain);  // what Fast DDS would refuse (or not check), named by file and check
}

/// Unicast-only discovery for secured participants (see participant_qos() in dds.hpp).
void apply_unicast_discovery(DomainParticipantQos& qos, const ParticipantOptions& o) {
  for (const auto& peer : o.peers) {
    if (!valid_ipv4(peer)) throw MiddlewareError("--peer " + peer + ": not an IPv4 address (e.g. 10.77.0.2)");
  }
  std::vector<std::string> own = o.interfaces;
  if (own.empty()) own.push_back(kLoopback);
  auto& builtin = qos.wire_protocol().builtin;
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.initialPeersList.clear();
  auto locator = [](const std::string& address) {
    eprosima::fastrtps::rtps::Locator_t l;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(l, address);
    return l;
  };
  for (const auto& address : own) builtin.metatrafficUnicastLocatorList.push_back(locator(address));
  std::vector<std::string> peers = own;
  for (const auto& peer : o.peers) {
    if (std::find(peers.begin(), peers.end(), peer) == peers.end()) peers.push_back(peer);
  }
  for (const auto& peer : peers) builtin.initialPeersList.push_back(locator(peer));
  // A peer address is tried at the ports of participant ids 0..maxInitialPeersRange-1: room for
  // every process of a stack and its tools on one host.
  modify_udp_transports(qos, [](UDPv4TransportDescriptor& udp) {
    udp.maxInitialPeersRange = std::max<std::uint32_t>(udp.maxInitialPeersRange, static_cast<std::uint32_t>(kPeersPerHost));
  });
}

/// Whether `address` is in the /24 of one of `own` (Fast DDS 2.9 gives every listening UDPv4
/// locator a mask of 24 bits: ExternalLocatorsProcessor::set_listening_locators).
bool in_own_subnet(const std::string& address, const std::vector<std::string>& own) {
  in_addr a{};
  ::inet_pton(AF_INET, address.c_str(), &a);
  return std::any_of(own.begin(), own.end(), [&](const std::string& mine) {
    in_addr m{};
    ::inet_pton(AF_INET, mine.c_str(), &m);
    return (ntohl(a.s_addr) >> 8) == (ntohl(m.s_addr) >> 8);
  });
}

/// What an announcement can make a participant keep or send (issue 21: a flood of copies of one
/// secured announcement, each with a new GUID and its locators pointed at a third address, made
/// every process keep a proxy, resend a handshake every 0.5 s and announce itself to each copy):
///   - at most max_participants participants (see ParticipantOptions): PDP::add_participant_proxy_data
///     drops the announcement of one more before it is authenticated or answered;
///   - with security, remote locators outside the /24 of every address this participant binds
///     (its --interface addresses or loopback; 127.0.0.1 always passes) are dropped as the
///     announcement is read (wire_protocol.ignore_non_matching_locators), so nothing is sent to
///     them. Only when every --peer is in one of those subnets: routed hosts keep Fast DDS's
///     default, and the host firewall (deploy/firewall) stands in.
/// The number of endpoints a participant may announce is bounded in the XML profiles
/// (allocation total_readers / total_writers).
void apply_resource_limits(DomainParticipantQos& qos, const ParticipantOptions& o) {
  std::vector<std::string> own = o.interfaces;
  if (own.empty()) own.push_back(kLoopback);
  int maximum = o.max_participants;
  if (maximum == 0 && !o.security_dir.empty()) {
    std::size_t hosts = 1;
    for (const auto& peer : o.peers) hosts += std::find(own.begin(), own.end(), peer) == own.end() ? 1 : 0;
    maximum = std::min<int>(kMaxParticipants, kSecuredParticipantsPerHost * static_cast<int>(hosts));
  }
  if (maximum != 0) {
    if (maximum < kMinParticipants || maximum > kMaxParticipants) {
      throw MiddlewareError("--max-participants " + std::to_string(maximum) + ": expected " +
                            std::to_string(kMinParticipants) + ".." + std::to_string(kMaxParticipants) +
                            " (this participant and the others of the domain it may know)");
    }
    qos.allocation().participants = eprosima::fastrtps::ResourceLimitedContainerConfig(
        0, static_cast<std::size_t>(maximum), 1);
  }
  if (!o.security_dir.empty()) {
    qos.wire_protocol().ignore_non_matching_locators =
        std::all_of(o.peers.begin(), o.peers.end(), [&](const std::string& peer) { return in_own_subnet(peer, own); });
  }
}

}  // namespace

int data_sharing_writers(const std::vector<eprosima::fastrtps::rtps::GUID_t>& writers,
                         const eprosima::fastrtps::rtps::GUID_t& reader) {
  std::ifstream maps("/proc/self/maps");
  std::ostringstream text;
  text << maps.rdbuf();
  const std::string mapped = text.str();
  // Fast DDS 2.9's GuidUtils: octets 0-7 of a prefix are the vendor, the host, the process id and a
  // random number drawn once per process.
  auto same_process = [&](const eprosima::fastrtps::rtps::GUID_t& writer) {
    return std::equal(writer.guidPrefix.value, writer.guidPrefix.value + 8, reader.guidPrefix.value);
  };
  return static_cast<int>(std::count_if(writers.begin(), writers.end(), [&](const auto& writer) {
    // The segment's name as Fast DDS makes it (DataSharingPayloadPool::generate_segment_name).
    std::ostringstream name;
    name << "/fast_datasharing_" << writer.guidPrefix << "_" << writer.entityId << "\n";
    return !same_process(writer) && mapped.find(name.str()) != std::string::npos;
  }));
}

namespace {

/// Checks the participant profile's hov.data_sharing property: "on" or "off" (absent: off).
void check_data_sharing(DomainParticipantQos& qos, const ParticipantOptions& o) {
  const std::string* value = eprosima::fastrtps::rtps::PropertyPolicyHelper::find_property(qos.properties(), kDataSharingProperty);
  if (value == nullptr || *value == "off") return;
  if (*value != "on") {
    throw MiddlewareError(o.profiles_file + ": participant profile '" + o.profile + "': property " + kDataSharingProperty +
                          " is '" + *value + "', expected on or off");
  }
  if (!o.security_dir.empty()) {
    throw MiddlewareError(o.profiles_file + ": participant profile '" + o.profile + "' has " + kDataSharingProperty +
                          " on, which Fast DDS refuses with DDS Security (--security " + o.security_dir +
                          "): use a profile without it, e.g. hov_participant");
  }
}

}  // namespace

DomainParticipantQos participant_qos(const ParticipantOptions& o) {
  load_profiles(o.profiles_file);
  DomainParticipantQos qos;
  if (DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(o.profile, qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw MiddlewareError(o.profiles_file + ": no participant profile '" + o.profile + "'");
  }
  check_data_sharing(qos, o);  // checked first: a bad value or security with it is an error
  if (!o.interfaces.empty()) {
    apply_interfaces(qos, o);
  } else if (!o.security_dir.empty()) {
    // A secured participant binds only what it needs: without --interface, loopback (the
    // addresses it announces and listens on; other hosts need --interface ADDR and --peer). Issue
    // 21: secured programs bound 0.0.0.0, open to the LAN.
    ParticipantOptions loopback = o;
    loopback.interfaces = {kLoopback};
    apply_interfaces(qos, loopback);
  }
  if (!o.discovery_servers.empty()) apply_discovery_servers(qos, o);
  if (!o.security_dir.empty()) apply_security(qos, o);
  if (o.discovery_servers.empty() && (!o.security_dir.empty() || !o.peers.empty())) apply_unicast_discovery(qos, o);
  apply_resource_limits(qos, o);
  return qos;
}

Participant::Participant(int domain, const std::string& profiles_file, const std::string& participant_profile,
                         DomainParticipantListener* listener)
    : Participant(ParticipantOptions{domain, profiles_file, participant_profile, {}, {}, {}, {}, {}, 0}, listener) {}

Participant::Participant(const ParticipantOptions& o, DomainParticipantListener* listener) : domain_(o.domain) {
  route_fastdds_log();  // Fast DDS's errors on stderr, named by program, from the profiles on
  DomainParticipantQos qos = participant_qos(o);  // the property is validated there
  const std::string* sharing = eprosima::fastrtps::rtps::PropertyPolicyHelper::find_property(qos.properties(), kDataSharingProperty);
  data_sharing_ = sharing != nullptr && *sharing == "on";
  auto* factory = DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant(o.domain, qos, listener, StatusMask::none());
  if (participant_ == nullptr) {
    throw MiddlewareError(o.profiles_file + ": cannot create a participant on domain " + std::to_string(o.domain) +
                          " with profile '" + o.profile + "'" +
                          (o.security_dir.empty() ? std::string() : " and security identity " + o.security_dir) +
                          " (see the Fast DDS errors above)");
  }
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) throw MiddlewareError("cannot create publisher/subscriber");
  if (qos.allocation().participants.maximum != std::numeric_limits<std::size_t>::max()) {
    reannouncer_ = std::thread([this] { reannounce_periodically(); });
  }
}

void Participant::reannounce_periodically() {
  std::uint32_t count = 0;
  std::unique_lock<std::mutex> lock(reannounce_mutex_);
  while (!reannounce_wake_.wait_for(lock, std::chrono::seconds(kReannouncePeriodSeconds), [this] { return stopping_; })) {
    DomainParticipantQos qos = participant_->get_qos();
    ++count;
    // "hov" and a counter: nothing reads it, it only makes the announcement a new sample.
    qos.user_data().data_vec({'h', 'o', 'v', static_cast<unsigned char>(count >> 24), static_cast<unsigned char>(count >> 16),
                              static_cast<unsigned char>(count >> 8), static_cast<unsigned char>(count)});
    participant_->set_qos(qos);
  }
}

Participant::~Participant() {
  if (reannouncer_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(reannounce_mutex_);
      stopping_ = true;
    }
    reannounce_wake_.notify_all();
    reannouncer_.join();
  }
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

}  // namespace hov::mw
