#include "stack.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <system_error>

#include "core/config.hpp"
#include "discovery.hpp"
#include "placement.hpp"
#include "reading.hpp"
#include "security.hpp"

namespace hov::launch {

namespace fs = std::filesystem;

const char* to_string(Restart restart) {
  switch (restart) {
    case Restart::never: return "never";
    case Restart::on_failure: return "on-failure";
    case Restart::always: return "always";
  }
  return "?";
}

namespace {

fs::path existing_file(const ConfigNode& node, const std::string& key) {
  const fs::path p = absolute_normal(node.get_path(key));
  std::error_code ec;
  if (!fs::exists(p, ec)) node.fail(key, "no such file: " + p.string());
  if (fs::is_directory(p, ec)) node.fail(key, "is a directory, expected a file: " + p.string());
  return p;
}

/// A number of seconds on a command line, as short as it is exact to 6 digits ("10", "2.5").
std::string format_seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", s);
  return text;
}

RealtimeOptions read_realtime(const ConfigNode& component) {
  RealtimeOptions rt;
  const auto node = component.optional_child("realtime");
  if (!node) return rt;
  if (!node->is_map()) node->fail("", "expected a mapping such as {cpu: 1, fifo: 50, mlockall: true}");
  // Absent keys give the fallbacks (-1: no pinning, 0: normal scheduling); present ones are checked.
  rt.cpu = node->get_int("cpu", -1, 0, 1023);
  // The node runs its control thread one priority above the middleware's threads: at most 98 + 1.
  rt.fifo_priority = node->get_int("fifo", 0, 1, 98);
  rt.lock_memory = node->get_bool("mlockall", false);
  node->finish();
  return rt;
}

ComponentSpec read_component(const ConfigNode& node, const YAML::Node& raw, const std::vector<Host>& hosts) {
  ComponentSpec c;
  c.where = node.where();
  if (!node.is_map()) node.fail("", "expected a mapping with at least name and program");
  c.name = node.get_string("name");
  if (!valid_name(c.name)) node.fail("name", "invalid name '" + c.name + "'; use lower-case letters, digits and '_'");
  if (c.name == "launch") node.fail("name", "'launch' is reserved for the launcher's own log lines");
  c.program = node.get_string("program");
  c.program_where = node.where("program");
  if (c.program.empty()) node.fail("program", "empty program");
  if (node.optional_child("config")) c.config = existing_file(node, "config");  // "config:" alone is an error
  c.args = read_strings(node, raw, "args", "[\"--csv\", \"out.csv\"]");
  c.realtime = read_realtime(node);
  const std::string restart = node.get_choice("restart", "never", {"never", "on-failure", "always"});
  c.restart = restart == "always" ? Restart::always : restart == "on-failure" ? Restart::on_failure : Restart::never;
  c.max_restarts = node.get_int("max_restarts", 3, 0, 1000000);
  // The keep-alive comes from the node's loop, which iterates at least every kStopCheck (0.1 s) in
  // real time; a watchdog under 0.5 s would catch scheduling noise, not a freeze.
  c.watchdog = node.get_double("watchdog", 0.0, 0.5, 3600.0);
  c.starved_exit = node.get_double("starved_exit", 0.0, 0.1, 86400.0);
  c.restart_delay = node.get_double("restart_delay", 1.0, 0.0, 3600.0);
  c.ends_stack = node.get_bool("ends_stack", false);
  c.finish = node.get_choice("finish", "stop", {"stop", "wait"}) == "wait" ? Finish::wait : Finish::stop;
  c.enabled = node.get_bool("enabled", true);
  c.selected = c.enabled;
  read_host_key(node, hosts, c.host, c.host_where);
  if (c.watchdog > 0.0) {
    const Host* host = find_host(hosts, c.host);
    if (host != nullptr && host->kind == HostKind::ssh) {
      node.fail("watchdog", "not available on ssh host '" + c.host +
                                "': the keep-alive socket is on this computer (on the remote computer, use the systemd "
                                "units of --emit-systemd: their WatchdogSec= is this value)");
    }
  }
  c.identity = node.get_string("identity", c.name);
  c.identity_where = node.where("identity");
  if (!valid_file_name(c.identity)) {
    node.fail("identity", "invalid identity '" + c.identity + "'; use letters, digits, '_', '.' and '-'");
  }
  node.finish();
  return c;
}

}  // namespace

const ComponentSpec* Stack::find(const std::string& component) const {
  for (const auto& c : components) {
    if (c.name == component) return &c;
  }
  return nullptr;
}

ComponentSpec* Stack::find(const std::string& component) {
  for (auto& c : components) {
    if (c.name == component) return &c;
  }
  return nullptr;
}

const Host& Stack::host_of(const ComponentSpec& c) const {
  const Host* host = find_host(hosts, c.host);
  return host ? *host : hosts.front();  // load_stack() admits only known hosts
}

int Stack::max_participants() const {
  const auto participants = std::count_if(components.begin(), components.end(), [](const ComponentSpec& c) { return !c.server; });
  return static_cast<int>(participants) + spare_participants;
}

std::vector<std::string> Stack::program_command(const ComponentSpec& c) const {
  std::vector<std::string> argv;
  auto append = [&argv](const std::vector<std::string>& more) { argv.insert(argv.end(), more.begin(), more.end()); };
  argv.push_back(c.program_path.empty() ? c.program : c.program_path.string());
  if (c.server) {
    append(discovery_server_args(*c.server));
  } else {
    argv.insert(argv.end(), {"--scenario", scenario.string()});
    if (c.config) argv.insert(argv.end(), {"--config", c.config->string()});
    argv.insert(argv.end(), {"--domain", std::to_string(domain), "--vehicle-id", std::to_string(vehicle_id), "--mode",
                             mode, "--log-level", log_level});
    append(interface_args(*this, c));
    append(discovery_client_args(*this));
    append(security_args(*this, c));
    append(realtime_flags(c.realtime));
    if (c.starved_exit > 0.0) argv.insert(argv.end(), {"--starved-exit", format_seconds(c.starved_exit)});
  }
  append(c.args);
  return argv;
}

std::vector<std::string> Stack::command(const ComponentSpec& c) const {
  return host_command(host_of(c), program_command(c), ip_program, ssh_program);
}

Stack load_stack(const fs::path& file) {
  const ConfigNode root = ConfigNode::load_file(file);
  if (!root.is_map()) root.fail("", "expected a mapping (name, scenario, components, ...)");
  YAML::Node raw;
  try {
    raw = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string() + ": " + e.what());
  }

  Stack s;
  s.file = file;
  s.name = root.get_string("name");
  s.name_where = root.where("name");
  if (s.name.empty()) root.fail("name", "empty name");
  s.domain = root.get_int("domain", 0, 0, 232);
  s.mode = root.get_choice("mode", "lockstep", {"lockstep", "realtime"});
  s.vehicle_id = root.get_int("vehicle_id", 1, 0, 1 << 30);
  s.scenario = existing_file(root, "scenario");
  s.log_level = root.get_choice("log_level", "info", {"trace", "debug", "info", "warn", "error"});
  s.stop_timeout = root.get_double("stop_timeout", 5.0, 0.0, 3600.0);
  s.finish_timeout = root.get_double("finish_timeout", 30.0, 0.0, 86400.0);
  s.startup_timeout = root.get_double("startup_timeout", 60.0, 1.0, 86400.0);
  s.spare_participants = root.get_int("spare_participants", 4, 0, 80);
  s.hosts = read_hosts(root, raw);
  if (root.optional_child("security")) {  // "security:" alone is an error
    s.security = absolute_normal(root.get_path("security"));
    s.security_where = root.where("security");
  }

  const ConfigNode components = root.child("components");
  if (!components.is_sequence()) root.fail("components", "expected a list of components");
  s.components_where = components.where();
  if (components.size() == 0) root.fail("components", "expected at least one component");
  std::map<std::string, std::string> first_use;
  for (std::size_t i = 0; i < components.size(); ++i) {
    const ConfigNode element = components.at(i);
    ComponentSpec c = read_component(element, raw["components"][i], s.hosts);
    const auto [it, inserted] = first_use.emplace(c.name, element.key_path());
    if (!inserted) element.fail("name", "duplicate component name '" + c.name + "' (also " + it->second + ")");
    s.components.push_back(std::move(c));
  }
  read_discovery(root, s);
  root.finish();
  return s;
}

namespace {

std::string known_names(const Stack& stack) {
  std::string out;
  for (const auto& c : stack.components) out += (out.empty() ? "" : ", ") + c.name;
  return out;
}

[[noreturn]] void unknown_component(const Stack& stack, const std::string& option, const std::string& name) {
  throw ConfigError(stack.components_where + ": " + option + " names '" + name +
                    "', which is not a component of this stack (components: " + known_names(stack) + ")");
}

}  // namespace

void select_only(Stack& stack, const std::vector<std::string>& names) {
  for (auto& c : stack.components) c.selected = c.server.has_value();  // discovery servers always run
  for (const auto& name : names) {
    ComponentSpec* c = stack.find(name);
    if (!c) unknown_component(stack, "--only", name);
    c->selected = true;
  }
}

void append_args(Stack& stack, const std::vector<std::string>& name_args) {
  for (const auto& a : name_args) {
    const std::size_t eq = a.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError("--arg " + a + ": expected NAME=ARG, e.g. --arg monitor=--csv=out.csv");
    }
    ComponentSpec* c = stack.find(a.substr(0, eq));
    if (!c) unknown_component(stack, "--arg", a.substr(0, eq));
    c->args.push_back(a.substr(eq + 1));
  }
}

void require_selected(const Stack& stack) {
  bool any = false;
  for (const auto& c : stack.components) any = any || (c.selected && !c.server);
  if (!any) throw ConfigError(stack.components_where + ": no component is enabled");
}

namespace {

bool executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

std::vector<fs::path> path_directories() {
  std::vector<fs::path> dirs;
  if (const char* path = std::getenv("PATH")) {
    const std::string all = path;
    std::size_t start = 0;
    while (start <= all.size()) {
      const std::size_t end = std::min(all.find(':', start), all.size());
      const std::string dir = all.substr(start, end - start);
      dirs.emplace_back(dir.empty() ? "." : dir);
      start = end + 1;
    }
  }
  return dirs;
}

fs::path find_executable(const std::string& name, const std::vector<fs::path>& dirs) {
  for (const auto& d : dirs) {
    const fs::path candidate = d / name;
    if (executable_file(candidate)) return absolute_normal(candidate);
  }
  return {};
}

std::vector<ProgramError> resolve_programs(Stack& stack, const fs::path& own_dir) {
  std::vector<ProgramError> errors;
  const fs::path stack_dir = stack.file.parent_path();
  std::vector<fs::path> dirs;
  if (!own_dir.empty()) dirs.push_back(own_dir);
  const auto path_dirs = path_directories();
  dirs.insert(dirs.end(), path_dirs.begin(), path_dirs.end());
  for (auto& c : stack.components) {
    if (!c.selected) continue;
    if (c.program.find('/') != std::string::npos) {
      const fs::path p = absolute_normal(fs::path(c.program).is_absolute() ? fs::path(c.program) : stack_dir / c.program);
      std::error_code ec;
      if (!fs::exists(p, ec)) {
        errors.push_back({c.program_where + ": program not found: " + p.string()});
      } else if (!executable_file(p)) {
        errors.push_back({c.program_where + ": not an executable file: " + p.string()});
      } else {
        c.program_path = p;
      }
      continue;
    }
    c.program_path = find_executable(c.program, dirs);
    if (c.program_path.empty()) {
      errors.push_back({c.program_where + ": program '" + c.program + "' not found in " +
                        (own_dir.empty() ? std::string() : own_dir.string() + " or ") + "$PATH" +
                        (c.server ? " (Debian package fastdds-tools)" : "")});
    }
  }
  return errors;
}

std::string shell_quote(const std::string& arg) {
  if (arg.empty()) return "''";
  bool plain = true;
  for (const char c : arg) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("_@%+=:,./-").find(c) != std::string_view::npos;
    if (!ok) {
      plain = false;
      break;
    }
  }
  if (plain) return arg;
  std::string out = "'";
  for (const char c : arg) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  out += '\'';
  return out;
}

std::string shell_join(const std::vector<std::string>& args) {
  std::string out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (i) out += ' ';
    out += shell_quote(args[i]);
  }
  return out;
}

}  // namespace hov::launch
