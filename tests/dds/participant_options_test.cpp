// ParticipantOptions → DomainParticipantQos: the allow-list, the Discovery Server client roles and
// the DDS Security properties that every program's network options produce, and the errors that
// name the option, file or value at fault. No participant is created here (no network).
#include <gtest/gtest.h>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "middleware/dds.hpp"

namespace hov::mw {
namespace {

namespace fs = std::filesystem;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::DiscoveryProtocol_t;

std::string error_of(const ParticipantOptions& o) {
  try {
    (void)participant_qos(o);
  } catch (const MiddlewareError& e) {
    return e.what();
  }
  return "";
}

std::string property(const eprosima::fastdds::dds::DomainParticipantQos& qos, const std::string& name) {
  for (const auto& p : qos.properties().properties()) {
    if (p.name() == name) return p.value();
  }
  return "<absent>";
}

TEST(ParticipantOptions, DefaultProfileIsUdpOnlyWithSimpleDiscoveryAndNoSecurity) {
  const auto qos = participant_qos(ParticipantOptions{});
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  const auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(qos.transport().user_transports[0]);
  ASSERT_TRUE(udp);
  EXPECT_TRUE(udp->interfaceWhiteList.empty());
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.discoveryProtocol, DiscoveryProtocol_t::SIMPLE);
  EXPECT_EQ(property(qos, "dds.sec.auth.plugin"), "<absent>");
}

TEST(ParticipantOptions, InterfacesNarrowACopyOfTheUdpTransport) {
  ParticipantOptions o;
  o.interfaces = {"10.77.0.2", "10.77.5.2"};
  const auto qos = participant_qos(o);
  const auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(qos.transport().user_transports.at(0));
  ASSERT_TRUE(udp);
  // Loopback stays allowed (a discovery server or a tool on the same host is reached through it).
  EXPECT_EQ(udp->interfaceWhiteList, (std::vector<std::string>{"10.77.0.2", "10.77.5.2", "127.0.0.1"}));
  // The profile's own descriptor is shared by later participants: it must stay unrestricted.
  const auto again = participant_qos(ParticipantOptions{});
  EXPECT_TRUE(std::dynamic_pointer_cast<UDPv4TransportDescriptor>(again.transport().user_transports.at(0))
                  ->interfaceWhiteList.empty());
}

TEST(ParticipantOptions, DiscoveryServersInIdOrderWithTheServersGuidPrefixes) {
  ParticipantOptions o;
  o.discovery_servers = {"10.77.0.1:11811", "10.77.0.2:11888"};
  const auto client = participant_qos(o);
  const auto& d = client.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(d.discoveryProtocol, DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(d.m_DiscoveryServers.size(), 2u);
  std::ostringstream prefixes;
  for (const auto& server : d.m_DiscoveryServers) prefixes << server.guidPrefix << " ";
  // fast-discovery-server -i 0 and -i 1 (printed by the server at start-up).
  EXPECT_EQ(prefixes.str(), "44.53.00.5f.45.50.52.4f.53.49.4d.41 44.53.01.5f.45.50.52.4f.53.49.4d.41 ");
  const auto& second = d.m_DiscoveryServers.back().metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(*second), "10.77.0.2");
  EXPECT_EQ(second->port, 11888u);

  o.role = ParticipantOptions::Role::super_client;
  EXPECT_EQ(participant_qos(o).wire_protocol().builtin.discovery_config.discoveryProtocol,
            DiscoveryProtocol_t::SUPER_CLIENT);
}

TEST(ParticipantOptions, TheXmlDiscoveryClientVariantNamesServerZero) {
  ParticipantOptions o;
  o.profile = "hov_participant_discovery_client";
  const auto qos = participant_qos(o);
  const auto& d = qos.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(d.discoveryProtocol, DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(d.m_DiscoveryServers.size(), 1u);
  const auto& locator = *d.m_DiscoveryServers.front().metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "127.0.0.1");
  EXPECT_EQ(locator.port, 11811u);
}

/// A real identity directory at `dir` (hov_pki's topic_tool): the participant checks its files
/// (identity_check.hpp) before Fast DDS would read them.
void make_identity(const fs::path& dir) {
  const fs::path pki = dir.string() + "_pki";
  ASSERT_EQ(std::system((std::string(HOV_BIN_DIR) + "/hov_pki init " + pki.string() + " >/dev/null 2>&1").c_str()), 0);
  fs::copy(pki / "identities" / "topic_tool", dir);
  fs::remove_all(pki);
}

TEST(ParticipantOptions, SecurityDirectoryGivesTheBuiltinPluginsWithItsFiles) {
  const fs::path dir = fs::temp_directory_path() / ("hov_identity_" + std::to_string(::getpid()));
  make_identity(dir);
  ParticipantOptions o;
  o.security_dir = dir.string();
  const auto qos = participant_qos(o);
  EXPECT_EQ(property(qos, "dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(property(qos, "dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(property(qos, "dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(property(qos, "dds.sec.auth.builtin.PKI-DH.identity_certificate"), "file://" + (dir / "cert.pem").string());
  EXPECT_EQ(property(qos, "dds.sec.access.builtin.Access-Permissions.permissions"),
            "file://" + (dir / "permissions.p7s").string());
  // Without --interface a secured participant uses loopback only (issue 21: it bound 0.0.0.0).
  EXPECT_EQ(std::dynamic_pointer_cast<UDPv4TransportDescriptor>(qos.transport().user_transports.at(0))->interfaceWhiteList,
            std::vector<std::string>{"127.0.0.1"});

  fs::remove(dir / "permissions.p7s");
  EXPECT_NE(error_of(o).find("missing " + (dir / "permissions.p7s").string()), std::string::npos) << error_of(o);
  fs::remove_all(dir);
  EXPECT_NE(error_of(o).find("no such identity directory"), std::string::npos) << error_of(o);
}

TEST(ParticipantOptions, SecurityMakesDiscoveryUnicastToTheOwnAddressesAndThePeers) {
  const fs::path dir = fs::temp_directory_path() / ("hov_identity_peers_" + std::to_string(::getpid()));
  make_identity(dir);
  auto addresses = [](const eprosima::fastrtps::rtps::LocatorList_t& list) {
    std::string out;
    for (const auto& l : list) out += eprosima::fastrtps::rtps::IPLocator::toIPv4string(l) + " ";
    return out;
  };
  ParticipantOptions o;
  o.security_dir = dir.string();
  auto qos = participant_qos(o);
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_EQ(addresses(builtin.metatrafficUnicastLocatorList), "127.0.0.1 ");
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_EQ(addresses(builtin.initialPeersList), "127.0.0.1 ");
  EXPECT_GE(std::dynamic_pointer_cast<UDPv4TransportDescriptor>(qos.transport().user_transports.at(0))
                ->maxInitialPeersRange,
            32u);

  o.interfaces = {"10.77.0.2"};
  o.peers = {"10.77.0.1", "10.77.0.2", "10.77.0.3"};
  qos = participant_qos(o);
  EXPECT_EQ(addresses(qos.wire_protocol().builtin.metatrafficUnicastLocatorList), "10.77.0.2 ");
  EXPECT_EQ(addresses(qos.wire_protocol().builtin.initialPeersList), "10.77.0.2 10.77.0.1 10.77.0.3 ");

  // Peers alone (no security) also make discovery unicast; without either it stays multicast.
  ParticipantOptions plain;
  plain.peers = {"127.0.0.1"};
  EXPECT_EQ(addresses(participant_qos(plain).wire_protocol().builtin.initialPeersList), "127.0.0.1 ");
  EXPECT_TRUE(participant_qos(ParticipantOptions{}).wire_protocol().builtin.initialPeersList.empty());
  fs::remove_all(dir);
}

TEST(ParticipantOptions, SecuredParticipantsAreBoundedInParticipantsEndpointsAndRemoteLocators) {
  const fs::path dir = fs::temp_directory_path() / ("hov_identity_limits_" + std::to_string(::getpid()));
  make_identity(dir);
  constexpr std::size_t unbounded = std::numeric_limits<std::size_t>::max();
  // Without security and without a bound: Fast DDS's default, no bound on participants.
  EXPECT_EQ(participant_qos(ParticipantOptions{}).allocation().participants.maximum, unbounded);
  EXPECT_FALSE(participant_qos(ParticipantOptions{}).wire_protocol().ignore_non_matching_locators);
  // The XML profile bounds what one participant may announce: 64 readers, 64 writers.
  EXPECT_EQ(participant_qos(ParticipantOptions{}).allocation().readers.maximum, 64u);
  EXPECT_EQ(participant_qos(ParticipantOptions{}).allocation().writers.maximum, 64u);

  ParticipantOptions o;
  o.security_dir = dir.string();
  auto qos = participant_qos(o);
  EXPECT_EQ(qos.allocation().participants.maximum, 16u);  // one host
  EXPECT_TRUE(qos.wire_protocol().ignore_non_matching_locators);
  o.interfaces = {"10.77.0.2"};
  o.peers = {"10.77.0.1", "10.77.0.3"};
  qos = participant_qos(o);
  EXPECT_EQ(qos.allocation().participants.maximum, 48u);  // three hosts
  EXPECT_TRUE(qos.wire_protocol().ignore_non_matching_locators);  // every peer in 10.77.0.0/24
  o.peers = {"10.77.0.1", "10.78.0.3"};
  // A routed peer (outside every /24 this participant binds) would lose its locators: Fast DDS's
  // default then, and the host firewall stands in.
  EXPECT_FALSE(participant_qos(o).wire_protocol().ignore_non_matching_locators);
  o.max_participants = 11;  // as hov_launch sizes it
  EXPECT_EQ(participant_qos(o).allocation().participants.maximum, 11u);
  // Given without security, the bound applies too.
  ParticipantOptions plain;
  plain.max_participants = 5;
  EXPECT_EQ(participant_qos(plain).allocation().participants.maximum, 5u);
  for (int bad : {1, 91, -3}) {
    plain.max_participants = bad;
    EXPECT_NE(error_of(plain).find("--max-participants " + std::to_string(bad) + ": expected 2..90"), std::string::npos)
        << error_of(plain);
  }
  fs::remove_all(dir);
}

TEST(ParticipantOptions, BadValuesAreErrorsNamingTheOption) {
  ParticipantOptions o;
  o.interfaces = {"eth0"};
  EXPECT_NE(error_of(o).find("--interface eth0: not an IPv4 address"), std::string::npos) << error_of(o);
  o = {};
  o.discovery_servers = {"10.77.0.1:99999"};
  EXPECT_NE(error_of(o).find("--discovery-server 10.77.0.1:99999: expected IPv4:PORT"), std::string::npos);
  o = {};
  o.discovery_servers = {"server:11811"};
  EXPECT_NE(error_of(o).find("--discovery-server server:11811"), std::string::npos);
  o = {};
  o.profile = "hov_participant_shm";
  o.interfaces = {"10.77.0.1"};
  EXPECT_NE(error_of(o).find("has no UDPv4 user transport"), std::string::npos) << error_of(o);
  o = {};
  o.peers = {"vehicle-pc"};
  EXPECT_NE(error_of(o).find("--peer vehicle-pc: not an IPv4 address"), std::string::npos) << error_of(o);
  o = {};
  o.profile = "no_such_profile";
  EXPECT_NE(error_of(o).find("no participant profile 'no_such_profile'"), std::string::npos) << error_of(o);
}

}  // namespace
}  // namespace hov::mw
