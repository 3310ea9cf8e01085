#include "placement.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cstdlib>
#include <string_view>
#include <system_error>

#include "reading.hpp"

namespace hov::launch {

namespace fs = std::filesystem;

namespace {

bool valid_ipv4(const std::string& text) {
  in_addr address{};
  return ::inet_pton(AF_INET, text.c_str(), &address) == 1;
}

bool valid_ssh_destination(const std::string& text) {
  if (text.empty() || text.front() == '-') return false;
  for (const char c : text) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') return false;
  }
  return true;
}

std::string without_trailing_slash(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

std::vector<std::pair<std::string, std::string>> read_paths(const ConfigNode& host, const YAML::Node& raw) {
  std::vector<std::pair<std::string, std::string>> out;
  const auto paths = host.optional_child("paths");
  if (!paths) return out;
  if (!paths->is_map()) host.fail("paths", "expected a mapping of local path prefixes to remote ones, e.g. {/home/hov/hov: /opt/hov}");
  for (const auto& local : map_keys(raw["paths"])) {
    const std::string remote = paths->get_string(local);
    if (local.empty() || local.front() != '/') paths->fail(local, "expected an absolute local path prefix, got '" + local + "'");
    if (remote.empty() || remote.front() != '/') paths->fail(local, "expected an absolute remote path, got '" + remote + "'");
    out.emplace_back(without_trailing_slash(local), without_trailing_slash(remote));
  }
  paths->finish();
  return out;
}

Host read_host(const ConfigNode& node, const YAML::Node& raw, const std::string& name) {
  Host h;
  h.name = name;
  h.where = node.where();
  if (!valid_name(name, "_-")) node.fail("", "invalid host name '" + name + "'; use lower-case letters, digits, '_' and '-'");
  if (name == "local") {
    node.fail("", "'local' is the launcher's own computer (the host of a component without `host`); give this host another name");
  }
  if (!node.is_map()) {
    node.fail("", "expected a mapping, e.g. {netns: hovh1, address: 10.77.0.1} or {ssh: hov@192.168.10.2, address: 192.168.10.2}");
  }
  const auto netns = node.optional_child("netns");
  const auto ssh = node.optional_child("ssh");
  if (netns && ssh) {
    node.fail("", "has both netns and ssh; a host is either a network namespace on this computer (netns) or another computer (ssh)");
  }
  if (netns) {
    h.kind = HostKind::netns;
    h.netns = node.get_string("netns");
    h.kind_where = netns->where();
    if (!valid_file_name(h.netns)) {
      node.fail("netns", "invalid network namespace name '" + h.netns + "'; use letters, digits, '_', '.' and '-'");
    }
  }
  if (ssh) {
    h.kind = HostKind::ssh;
    h.ssh = node.get_string("ssh");
    h.kind_where = ssh->where();
    if (!valid_ssh_destination(h.ssh)) node.fail("ssh", "invalid ssh destination '" + h.ssh + "'; expected USER@HOST or HOST");
  }
  const std::string address = node.get_string("address", "");
  if (node.has("address")) {
    if (!valid_ipv4(address)) node.fail("address", "expected an IPv4 address (e.g. 10.77.0.1), got '" + address + "'");
    h.address = address;
  }
  h.ssh_options = read_strings(node, raw, "ssh_options", "[\"-p\", \"2222\"]");
  if (!h.ssh_options.empty() && h.kind != HostKind::ssh) node.fail("ssh_options", "only for a host reached by ssh");
  if (node.has("paths") && h.kind != HostKind::ssh) node.fail("paths", "only for a host reached by ssh");
  h.paths = read_paths(node, raw);
  node.finish();
  return h;
}

}  // namespace

std::vector<Host> read_hosts(const ConfigNode& root, const YAML::Node& raw) {
  std::vector<Host> hosts(1);
  hosts[0].name = "local";
  const auto node = root.optional_child("hosts");
  if (!node) return hosts;
  if (!node->is_map()) {
    root.fail("hosts", "expected a mapping of host names, e.g. {vehicle_pc: {netns: hovh1, address: 10.77.0.1}}");
  }
  const YAML::Node raw_hosts = raw["hosts"];
  for (const auto& name : map_keys(raw_hosts)) hosts.push_back(read_host(node->child(name), raw_hosts[name], name));
  node->finish();
  if (hosts.size() == 1) root.fail("hosts", "expected at least one host (or no `hosts` key)");
  return hosts;
}

const Host* find_host(const std::vector<Host>& hosts, const std::string& name) {
  for (const auto& h : hosts) {
    if (h.name == name) return &h;
  }
  return nullptr;
}

std::string host_names(const std::vector<Host>& hosts) {
  std::string out;
  for (const auto& h : hosts) out += (out.empty() ? "" : ", ") + h.name;
  return out;
}

const Host& read_host_key(const ConfigNode& node, const std::vector<Host>& hosts, std::string& name, std::string& where) {
  name = node.get_string("host", "local");
  where = node.where("host");
  const Host* host = find_host(hosts, name);
  if (!host) {
    node.fail("host", "unknown host '" + name + "'; hosts: " + host_names(hosts) +
                          (hosts.size() == 1 ? " (define others in the stack's `hosts` mapping)" : ""));
  }
  return *host;
}

std::string describe_host(const Host& host) {
  std::string out;
  switch (host.kind) {
    case HostKind::local: out = "this computer"; break;
    case HostKind::netns: out = "netns " + host.netns; break;
    case HostKind::ssh: out = "ssh " + host.ssh; break;
  }
  if (host.address) out += ", address " + *host.address;
  for (const auto& [local, remote] : host.paths) out += ", path " + local + " -> " + remote;
  return out;
}

std::vector<std::string> interface_args(const Host& host) {
  if (!host.address) return {};
  return {"--interface", *host.address};
}

std::string rewrite_path(const Host& host, const std::string& arg) {
  if (host.paths.empty() || arg.empty()) return arg;
  std::size_t start = 0;  // where the path begins: 0, or after the '=' of "--opt=/path"
  if (arg.front() != '/') {
    const std::size_t eq = arg.find('=');
    if (arg.front() != '-' || eq == std::string::npos || eq + 1 >= arg.size() || arg[eq + 1] != '/') return arg;
    start = eq + 1;
  }
  const std::string_view path = std::string_view(arg).substr(start);
  const std::pair<std::string, std::string>* best = nullptr;
  for (const auto& p : host.paths) {
    const std::string& from = p.first;
    const bool match = from == "/" || (path.substr(0, from.size()) == from &&
                                       (path.size() == from.size() || path[from.size()] == '/'));
    if (match && (!best || from.size() > best->first.size())) best = &p;
  }
  if (!best) return arg;
  const std::string_view rest = best->first == "/" ? path : path.substr(best->first.size());
  std::string rewritten = (best->second == "/" ? std::string() : best->second) + std::string(rest);
  if (rewritten.empty()) rewritten = "/";
  return arg.substr(0, start) + rewritten;
}

std::vector<std::string> rewrite_paths(const Host& host, std::vector<std::string> argv) {
  for (auto& a : argv) a = rewrite_path(host, a);
  return argv;
}

std::vector<std::string> forwarded_environment(const Host& host) {
  std::vector<std::string> out;
  for (const char* name : {"FASTRTPS_DEFAULT_PROFILES_FILE", "HOV_DATA_DIR"}) {
    const char* value = std::getenv(name);
    if (value == nullptr || *value == '\0') continue;
    out.push_back(std::string(name) + "=" + rewrite_path(host, absolute_normal(value).string()));
  }
  return out;
}

std::vector<std::string> host_command(const Host& host, const std::vector<std::string>& argv, const std::string& ip,
                                      const std::string& ssh) {
  switch (host.kind) {
    case HostKind::local: return argv;
    case HostKind::netns: {
      std::vector<std::string> out{ip, "netns", "exec", host.netns};
      out.insert(out.end(), argv.begin(), argv.end());
      return out;
    }
    case HostKind::ssh: {
      std::vector<std::string> remote = forwarded_environment(host);
      if (!remote.empty()) remote.insert(remote.begin(), "env");
      const std::vector<std::string> rewritten = rewrite_paths(host, argv);
      remote.insert(remote.end(), rewritten.begin(), rewritten.end());
      std::vector<std::string> out{ssh, "-o", "BatchMode=yes", "-tt"};
      out.insert(out.end(), host.ssh_options.begin(), host.ssh_options.end());
      out.insert(out.end(), {host.ssh, "--", "exec " + shell_join(remote)});
      return out;
    }
  }
  return argv;
}

namespace {

/// The first host of each kind among the selected components' hosts (nullptr: none).
const Host* first_host_of_kind(const Stack& stack, HostKind kind) {
  for (const auto& c : stack.components) {
    if (c.selected && stack.host_of(c).kind == kind) return &stack.host_of(c);
  }
  return nullptr;
}

}  // namespace

std::vector<ProgramError> resolve_host_programs(Stack& stack) {
  std::vector<ProgramError> errors;
  const auto dirs = path_directories();
  struct Need {
    HostKind kind;
    const char* program;
    std::string* resolved;
    const char* why;
  };
  for (const Need& need : {Need{HostKind::netns, "ip", &stack.ip_program, "Debian package iproute2; runs `ip netns exec`"},
                           Need{HostKind::ssh, "ssh", &stack.ssh_program, "Debian package openssh-client"}}) {
    const Host* host = first_host_of_kind(stack, need.kind);
    if (!host) continue;
    const fs::path p = find_executable(need.program, dirs);
    if (p.empty()) {
      errors.push_back({host->kind_where + ": program '" + need.program + "' not found in $PATH (" + need.why + ")"});
    } else {
      *need.resolved = p.string();
    }
  }
  return errors;
}

std::vector<ProgramError> check_namespaces(const Stack& stack) {
  std::vector<ProgramError> errors;
  std::vector<std::string> checked;
  for (const auto& c : stack.components) {
    const Host& host = stack.host_of(c);
    if (!c.selected || host.kind != HostKind::netns) continue;
    if (std::find(checked.begin(), checked.end(), host.name) != checked.end()) continue;
    checked.push_back(host.name);
    std::error_code ec;
    const fs::path ns = fs::path("/run/netns") / host.netns;
    if (!fs::exists(ns, ec)) {
      errors.push_back({host.kind_where + ": network namespace '" + host.netns + "' does not exist (no " + ns.string() +
                        "); create it first (ip netns add NAME; test hosts: deploy/netns/test_hosts.sh up N)"});
    }
  }
  return errors;
}

}  // namespace hov::launch
