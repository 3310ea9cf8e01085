#include "security.hpp"

#include <algorithm>
#include <system_error>

#include "core/config.hpp"
#include "middleware/participant_limits.hpp"
#include "placement.hpp"
#include "reading.hpp"

namespace hov::launch {

namespace fs = std::filesystem;

namespace {

fs::path identity_dir(const fs::path& secdir, const ComponentSpec& c) { return secdir / "identities" / c.identity; }

}  // namespace

void apply_security(Stack& stack, const std::optional<fs::path>& option) {
  if (option) {
    stack.security = absolute_normal(*option);
    stack.security_where = "--security";
  }
  if (!stack.security) return;
  if (stack.max_participants() > mw::kMaxParticipants) {
    throw ConfigError(stack.file.string() + ": with security each component keeps at most " +
                      std::to_string(mw::kMaxParticipants) + " participants, and this stack needs " +
                      std::to_string(stack.max_participants()) + " (its components plus spare_participants: "
                      "lower spare_participants or split the stack across domains)");
  }
  const fs::path& secdir = *stack.security;
  const std::string hint = "make it with: hov_pki init " + secdir.string();
  std::error_code ec;
  if (!fs::is_directory(secdir, ec)) {
    throw ConfigError(stack.security_where + ": " +
                      (fs::exists(secdir, ec) ? "not a directory: " : "no such directory: ") + secdir.string() + " (" +
                      hint + ")");
  }
  for (const auto& c : stack.components) {
    if (!c.selected || c.server) continue;
    if (stack.has_hosts() && !stack.host_of(c).address) {
      throw ConfigError((c.host_where.empty() ? c.where : c.host_where) + ": with security every component binds only its host's "
                        "address, and host '" + c.host + "' has none (give it an `address`" +
                        (c.host == "local" ? std::string(", or put the component on a host of this computer that has one") : "") +
                        ")");
    }
    const fs::path dir = identity_dir(secdir, c);
    if (!fs::is_directory(dir, ec)) {
      throw ConfigError(c.identity_where + ": no identity '" + c.identity + "' in " + secdir.string() + " (no directory " +
                        dir.string() + "; make the identities with: hov_pki init " + secdir.string() + ")");
    }
  }
}

std::vector<std::string> interface_args(const Stack& stack, const ComponentSpec& c) {
  std::vector<std::string> args = interface_args(stack.host_of(c));
  if (args.empty() && stack.security && !c.server && !stack.has_hosts()) args = {"--interface", "127.0.0.1"};
  return args;
}

std::vector<std::string> security_args(const Stack& stack, const ComponentSpec& c) {
  if (!stack.security || c.server) return {};
  std::vector<std::string> args{"--security", identity_dir(*stack.security, c).string()};
  // Secured participants discover each other by unicast (mw::participant_qos): every host's
  // address is a peer (the component's own host is one already).
  std::vector<std::string> peers;
  for (const Host& h : stack.hosts) {
    if (h.address && std::find(peers.begin(), peers.end(), *h.address) == peers.end()) peers.push_back(*h.address);
  }
  for (const auto& peer : peers) args.insert(args.end(), {"--peer", peer});
  // A flood of announcements costs each process at most this many proxies (mw::ParticipantOptions).
  args.insert(args.end(), {"--max-participants", std::to_string(stack.max_participants())});
  return args;
}

}  // namespace hov::launch
