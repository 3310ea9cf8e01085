#include "discovery.hpp"

#include <string>

#include "placement.hpp"

namespace hov::launch {

namespace {

constexpr const char* kServerExample = "{host: vehicle_pc, port: 11811}";

ComponentSpec read_server(const ConfigNode& node, int id, const std::vector<Host>& hosts) {
  if (!node.is_map()) node.fail("", std::string("expected a mapping, e.g. ") + kServerExample);
  ComponentSpec c;
  c.name = "discovery_server_" + std::to_string(id);
  c.program = "fast-discovery-server";
  c.where = node.where();
  c.program_where = node.where();
  const Host& host = read_host_key(node, hosts, c.host, c.host_where);
  DiscoveryServer server;
  server.id = id;
  server.port = node.get_int("port", 11811, 1, 65535);
  if (host.address) {
    server.address = *host.address;
  } else if (host.kind == HostKind::local) {
    server.address = "127.0.0.1";
  } else {
    node.fail("host", "host '" + host.name +
                          "' has no address; a discovery server listens on its host's address: add `address` to hosts." +
                          host.name);
  }
  const std::string restart = node.get_choice("restart", "on-failure", {"never", "on-failure", "always"});
  c.restart = restart == "always" ? Restart::always : restart == "on-failure" ? Restart::on_failure : Restart::never;
  c.max_restarts = node.get_int("max_restarts", 3, 0, 1000000);
  c.restart_delay = node.get_double("restart_delay", 1.0, 0.0, 3600.0);
  c.server = server;
  node.finish();
  return c;
}

std::string locator(const DiscoveryServer& server) { return server.address + ":" + std::to_string(server.port); }

}  // namespace

void read_discovery(const ConfigNode& root, Stack& stack) {
  const auto node = root.optional_child("discovery");
  if (!node) return;
  if (!node->is_map()) root.fail("discovery", std::string("expected a mapping, e.g. {servers: [") + kServerExample + "]}");
  const ConfigNode servers = node->child("servers");
  if (!servers.is_sequence()) node->fail("servers", std::string("expected a list of servers, e.g. [") + kServerExample + "]");
  if (servers.size() == 0) node->fail("servers", "expected at least one server");
  std::vector<ComponentSpec> made;
  for (std::size_t i = 0; i < servers.size(); ++i) {
    const ConfigNode element = servers.at(i);
    ComponentSpec c = read_server(element, static_cast<int>(i), stack.hosts);
    for (const auto& other : made) {
      if (locator(*other.server) == locator(*c.server)) {
        element.fail("port", "discovery server " + std::to_string(other.server->id) + " already listens on " +
                                 locator(*c.server));
      }
    }
    made.push_back(std::move(c));
  }
  node->finish();
  for (const auto& server : made) {
    if (const ComponentSpec* clash = stack.find(server.name)) {
      throw ConfigError(clash->where + ": the name '" + server.name + "' belongs to the launcher's discovery server " +
                        std::to_string(server.server->id) + " (discovery.servers[" + std::to_string(server.server->id) +
                        "]); rename the component");
    }
    stack.discovery_servers.push_back(locator(*server.server));
  }
  stack.components.insert(stack.components.begin(), made.begin(), made.end());
}

std::vector<std::string> discovery_server_args(const DiscoveryServer& server) {
  return {"-i", std::to_string(server.id), "-l", server.address, "-p", std::to_string(server.port)};
}

std::vector<std::string> discovery_client_args(const Stack& stack) {
  std::vector<std::string> out;
  for (const auto& l : stack.discovery_servers) out.insert(out.end(), {"--discovery-server", l});
  return out;
}

}  // namespace hov::launch
