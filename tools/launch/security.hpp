#pragma once
// DDS Security: the stack file's `security: SECDIR` (or the launcher's --security DIR, which
// overrides it). SECDIR is made by `hov_pki init SECDIR`; every component except the discovery
// servers then runs with
//   --security SECDIR/identities/IDENTITY          (IDENTITY: the component's `identity`, default its name)
//   --peer ADDRESS ...                             (every host's address: secured discovery is unicast)
// and binds only the address it needs: --interface its host's address, or 127.0.0.1 in a stack
// without hosts (everything on this computer); in a stack with hosts, every secured component's
// host must have an address (issue 21: secured programs bound 0.0.0.0, open to the LAN).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stack.hpp"

namespace hov::launch {

/// Applies --security (when given: overrides the file's `security` and switches security on),
/// then checks that SECDIR is a directory and that SECDIR/identities/IDENTITY exists for every
/// selected component, and that in a stack with `hosts:` its host has an address. Throws
/// hov::ConfigError naming `security` (or --security), the component's `identity` key (with the
/// hint `hov_pki init SECDIR`) or its host.
void apply_security(Stack& stack, const std::optional<std::filesystem::path>& option);

/// --security SECDIR/identities/IDENTITY, then --peer ADDRESS for every host with an address, when
/// security is on (nothing for a discovery server).
std::vector<std::string> security_args(const Stack& stack, const ComponentSpec& component);

/// `--interface ADDRESS` of the component's host when it has one; with security and no hosts,
/// `--interface 127.0.0.1`; else nothing (then Fast DDS binds every interface).
std::vector<std::string> interface_args(const Stack& stack, const ComponentSpec& component);

}  // namespace hov::launch
