#pragma once
// Fast DDS Discovery Server instead of multicast discovery: the stack file's `discovery:`
// (deploy/stacks/README.md). Server i becomes the launcher's own component discovery_server_i,
//   fast-discovery-server -i i -l ADDRESS -p PORT      (ADDRESS: its host's; 127.0.0.1 on the local host)
// started before the others, on its host; every other component gets
//   --discovery-server ADDRESS:PORT                    (once per server, in id order).
#include "core/config.hpp"
#include "stack.hpp"

namespace hov::launch {

/// Reads the optional `discovery` mapping of `root` into `stack` (after its hosts and components):
/// puts one discovery_server_ID component per server before the file's components and sets
/// stack.discovery_servers. Throws hov::ConfigError.
void read_discovery(const ConfigNode& root, Stack& stack);

/// -i ID -l ADDRESS -p PORT
std::vector<std::string> discovery_server_args(const DiscoveryServer& server);
/// --discovery-server ADDRESS:PORT for every server of the stack, in id order (none: nothing).
std::vector<std::string> discovery_client_args(const Stack& stack);

}  // namespace hov::launch
