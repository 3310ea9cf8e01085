// hov_spdp_flood: the flood of issue 21, as a test program (not installed). It captures one real
// participant announcement (an RTPS DATA(p) of the SPDP writer, entity 0x000100c2) that a stack's
// participant sends to a participant port, and sends copies of it, each with a new GUID prefix
// and its unicast locators pointed at a "victim" address, to participant ports on this machine,
// bounded in count and rate. It can listen at the victim address and count what the stack sends
// there (the amplification).
//
//   hov_spdp_flood capture --domain D --address A [--id N] [--timeout S] --out FILE
//       bind A at the metatraffic unicast port of participant id N (default 31, the last one the
//       stack's participants announce to) and save the first announcement received
//   hov_spdp_flood flood --in FILE --domain D --target A [--ports bound|all] --victim V:PORT
//                        [--rate R] [--count N] [--listen S] [--seed K]
//       send N copies at R per second to each participant port of A (bound: those bound on A in this
//       network namespace, from /proc/net/udp; all: participant ids 0..31), while counting, at V:PORT,
//       what arrives there from the start of the flood until S seconds after its end.
// Output (stdout, one line each): "captured BYTES bytes from PORT", "flood COPIES copies DATAGRAMS
// datagrams BYTES bytes to P ports", "victim PACKETS packets BYTES bytes".
//
// Port mapping: Fast DDS's default (RTPS 2.3, 9.6.1.1): metatraffic unicast = 7400 + 250 domain
// + 10 + 2 id.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "middleware/participant_limits.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;
using hov::mw::kPeersPerHost;  // the participant ids a stack's participants announce themselves to

int metatraffic_port(int domain, int id) { return 7400 + 250 * domain + 10 + 2 * id; }

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Where the fields a copy changes lie in a captured announcement.
struct Layout {
  std::vector<std::size_t> prefixes;  ///< offsets of 12-byte GUID prefixes (header, GUID, key hash)
  std::vector<std::size_t> locators;  ///< offsets of 24-byte unicast locators (kind, port, address)
  bool little_endian = true;          ///< the parameter list's encoding
};

std::uint16_t read16(const Bytes& b, std::size_t at, bool little) {
  return little ? static_cast<std::uint16_t>(b[at] | b[at + 1] << 8) : static_cast<std::uint16_t>(b[at] << 8 | b[at + 1]);
}

void write32(Bytes& b, std::size_t at, std::uint32_t v, bool little) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(little ? v >> (8 * i) : v >> (8 * (3 - i)));
}

/// Walks a parameter list from `at` to its sentinel, calling on(pid, value offset, length).
/// Returns the offset after the sentinel.
template <class On>
std::size_t walk_parameters(const Bytes& b, std::size_t at, std::size_t end, bool little, On on) {
  while (at + 4 <= end) {
    const std::uint16_t pid = read16(b, at, little), length = read16(b, at + 2, little);
    if (pid == 0x0001) return at + 4;  // PID_SENTINEL
    if (at + 4 + length > end) throw Error("a parameter runs past its submessage");
    on(pid & 0x3fff, at + 4, length);
    at += 4 + length;
  }
  throw Error("a parameter list without its sentinel");
}

/// The layout of `b` if it is an SPDP announcement (DATA of writer 0x000100c2 with a participant
/// GUID), else nothing.
std::optional<Layout> parse(const Bytes& b) {
  if (b.size() < 20 || std::memcmp(b.data(), "RTPS", 4) != 0) return std::nullopt;
  Layout layout;
  layout.prefixes.push_back(8);
  std::size_t at = 20;
  bool announcement = false;
  while (at + 4 <= b.size()) {
    const std::uint8_t id = b[at], flags = b[at + 1];
    const bool little = flags & 0x01;
    std::size_t length = read16(b, at + 2, little);
    const std::size_t body = at + 4;
    if (length == 0) length = b.size() - body;  // the last submessage may say 0
    if (body + length > b.size()) return std::nullopt;
    const std::uint8_t spdp_writer[4] = {0x00, 0x01, 0x00, 0xc2};
    if (id == 0x15 && length >= 20 && std::memcmp(&b[body + 8], spdp_writer, 4) == 0) {  // DATA
      std::size_t p = body + 4 + read16(b, body + 2, little);  // after octetsToInlineQos
      const std::size_t end = body + length;
      if (flags & 0x02) {  // inline QoS: the key hash is the participant GUID
        p = walk_parameters(b, p, end, little, [&](std::uint16_t pid, std::size_t value, std::size_t len) {
          if (pid == 0x0070 && len == 16) layout.prefixes.push_back(value);
        });
      }
      if ((flags & 0x04) && p + 4 <= end) {  // serialized payload: PL_CDR_BE (0x0002) or _LE (0x0003)
        layout.little_endian = b[p + 1] == 0x03;
        walk_parameters(b, p + 4, end, layout.little_endian, [&](std::uint16_t pid, std::size_t value, std::size_t len) {
          if (pid == 0x0050 && len == 16) {  // PID_PARTICIPANT_GUID
            layout.prefixes.push_back(value);
            announcement = true;
          }
          if ((pid == 0x0032 || pid == 0x0031) && len == 24) layout.locators.push_back(value);  // unicast locators
        });
      }
    }
    at = body + length;
  }
  if (!announcement) return std::nullopt;
  return layout;
}

/// Copy `copy` of the announcement: a new GUID prefix (the vendor's two octets kept, the other ten
/// from `seed` and `copy`), and every unicast locator at `victim`.
Bytes make_copy(const Bytes& original, const Layout& layout, std::uint64_t seed, std::uint64_t copy,
                const sockaddr_in& victim) {
  Bytes b = original;
  std::uint64_t x = seed * 0x9e3779b97f4a7c15ULL + copy + 1;
  std::uint8_t fresh[10];
  for (int i = 0; i < 10; ++i) {  // splitmix64
    x += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    fresh[i] = static_cast<std::uint8_t>(z ^ (z >> 31));
  }
  for (std::size_t at : layout.prefixes) std::memcpy(&b[at + 2], fresh, 10);
  for (std::size_t at : layout.locators) {
    write32(b, at, 1, layout.little_endian);                          // LOCATOR_KIND_UDPv4
    write32(b, at + 4, ntohs(victim.sin_port), layout.little_endian);  // port
    std::memset(&b[at + 8], 0, 12);
    std::memcpy(&b[at + 20], &victim.sin_addr, 4);  // network order, as RTPS
  }
  return b;
}

sockaddr_in address(const std::string& ip, int port, const std::string& what) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, ip.c_str(), &a.sin_addr) != 1) throw Error(what + ": not an IPv4 address: " + ip);
  return a;
}

int bound_socket(const sockaddr_in& at, const std::string& what) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&at), sizeof at) != 0) {
    throw Error(what + ": cannot bind " + std::string(inet_ntoa(at.sin_addr)) + ":" + std::to_string(ntohs(at.sin_port)) +
                ": " + std::strerror(errno));
  }
  return fd;
}

/// The UDP ports bound on `ip` (or on 0.0.0.0) in this network namespace (/proc/net/udp).
std::set<int> bound_ports(const std::string& ip) {
  const sockaddr_in a = address(ip, 0, "--target");
  char wanted[9], any[9] = "00000000";
  std::snprintf(wanted, sizeof wanted, "%08X", a.sin_addr.s_addr);  // /proc prints the raw word
  std::set<int> ports;
  std::ifstream udp("/proc/net/udp");
  std::string line;
  std::getline(udp, line);
  while (std::getline(udp, line)) {
    std::istringstream fields(line);
    std::string slot, local;
    fields >> slot >> local;
    const std::string host = local.substr(0, 8);
    if (host == wanted || host == any) ports.insert(std::stoi(local.substr(9), nullptr, 16));
  }
  return ports;
}

int capture(int domain, const std::string& ip, int id, double timeout, const std::string& out) {
  const int port = metatraffic_port(domain, id);
  const int fd = bound_socket(address(ip, port, "--address"), "capture");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  Bytes buffer(65536);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
    if (n <= 0) continue;
    Bytes message(buffer.begin(), buffer.begin() + n);
    if (!parse(message)) continue;
    std::ofstream file(out, std::ios::binary);
    file.write(reinterpret_cast<const char*>(message.data()), static_cast<std::streamsize>(message.size()));
    if (!file) throw Error(out + ": cannot write the announcement");
    std::printf("captured %zu bytes from %d\n", message.size(), port);
    ::close(fd);
    return 0;
  }
  std::fprintf(stderr, "hov_spdp_flood: no announcement reached %s:%d within %g s\n", ip.c_str(), port, timeout);
  return 1;
}

int flood(const std::string& in, int domain, const std::string& target, const std::string& ports_choice,
          const std::string& victim_text, double rate, long count, double listen, std::uint64_t seed) {
  std::ifstream file(in, std::ios::binary);
  if (!file) throw Error(in + ": cannot read the announcement");
  const Bytes original((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const auto layout = parse(original);
  if (!layout) throw Error(in + ": not an SPDP announcement");
  const std::size_t colon = victim_text.rfind(':');
  if (colon == std::string::npos) throw Error("--victim: expected ADDR:PORT, got " + victim_text);
  const sockaddr_in victim = address(victim_text.substr(0, colon), std::stoi(victim_text.substr(colon + 1)), "--victim");

  std::vector<sockaddr_in> targets;
  const std::set<int> bound = ports_choice == "bound" ? bound_ports(target) : std::set<int>{};
  for (int id = 0; id < kPeersPerHost; ++id) {
    const int port = metatraffic_port(domain, id);
    if (ports_choice == "all" || bound.count(port)) targets.push_back(address(target, port, "--target"));
  }
  if (targets.empty()) throw Error("--target " + target + ": no participant port is bound there (domain " + std::to_string(domain) + ")");

  // The victim: counts every datagram that arrives, from now until `listen` s after the flood.
  std::atomic<long> packets{0}, bytes{0};
  std::atomic<bool> stop{false};
  std::thread counter;
  if (listen > 0) {
    const int fd = bound_socket(victim, "--victim");
    counter = std::thread([&, fd] {
      Bytes buffer(65536);
      while (!stop) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), 0);
        if (n > 0) {
          ++packets;
          bytes += n;
        }
      }
      ::close(fd);
    });
  }
  const int out = ::socket(AF_INET, SOCK_DGRAM, 0);
  long datagrams = 0, sent_bytes = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long copy = 0; copy < count; ++copy) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              std::chrono::duration<double>(static_cast<double>(copy) / rate)));
    const Bytes message = make_copy(original, *layout, seed, static_cast<std::uint64_t>(copy), victim);
    for (const auto& t : targets) {
      if (::sendto(out, message.data(), message.size(), 0, reinterpret_cast<const sockaddr*>(&t), sizeof t) > 0) {
        ++datagrams;
        sent_bytes += static_cast<long>(message.size());
      }
    }
  }
  ::close(out);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("flood %ld copies %ld datagrams %ld bytes to %zu ports in %.1f s\n", count, datagrams, sent_bytes, targets.size(),
              took);
  std::fflush(stdout);
  if (listen > 0) {
    // Per second after the flood, on stderr: how long the stack keeps sending.
    long before = packets.load();
    for (int second = 1; second <= static_cast<int>(listen); ++second) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      const long now = packets.load();
      std::fprintf(stderr, "+%d s: %ld packets\n", second, now - before);
      before = now;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(listen - static_cast<int>(listen)));
    stop = true;
    counter.join();
    std::printf("victim %ld packets %ld bytes\n", packets.load(), bytes.load());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Captures a participant announcement and floods copies of it with new GUIDs (issue 21; a test program)"};
  app.require_subcommand(1);
  int domain = 0, id = kPeersPerHost - 1;
  double timeout = 30, rate = 200, listen = 0;
  long count = 2000;
  std::uint64_t seed = 1;
  std::string ip, out, in, target, ports = "bound", victim;
  auto* cap = app.add_subcommand("capture", "Save the first announcement that reaches ADDRESS at participant id N's port");
  cap->add_option("--domain", domain, "DDS domain")->required()->check(CLI::Range(0, 232));
  cap->add_option("--address", ip, "Local IPv4 address to listen on")->required();
  cap->add_option("--id", id, "Participant id whose metatraffic port to bind")->check(CLI::Range(0, kPeersPerHost - 1));
  cap->add_option("--timeout", timeout, "s to wait")->check(CLI::Range(0.1, 3600.0));
  cap->add_option("--out", out, "File to save the announcement to")->required();
  auto* fl = app.add_subcommand("flood", "Send copies with new GUIDs and locators at the victim");
  fl->add_option("--in", in, "A captured announcement")->required();
  fl->add_option("--domain", domain, "DDS domain")->required()->check(CLI::Range(0, 232));
  fl->add_option("--target", target, "IPv4 address of the participants to flood")->required();
  fl->add_option("--ports", ports, "bound (the participant ports bound at the target here) or all (ids 0..31)")
      ->check(CLI::IsMember({"bound", "all"}));
  fl->add_option("--victim", victim, "ADDR:PORT the copies' locators point at")->required();
  fl->add_option("--rate", rate, "Copies per second")->check(CLI::Range(1.0, 100000.0));
  fl->add_option("--count", count, "Copies")->check(CLI::Range(1L, 10000000L));
  fl->add_option("--listen", listen, "Count what reaches the victim until this many s after the flood (0: do not listen)")
      ->check(CLI::Range(0.0, 3600.0));
  fl->add_option("--seed", seed, "Seed of the new GUID prefixes");
  CLI11_PARSE(app, argc, argv);
  try {
    if (*cap) return capture(domain, ip, id, timeout, out);
    return flood(in, domain, target, ports, victim, rate, count, listen, seed);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hov_spdp_flood: %s\n", e.what());
    return 2;
  }
}
