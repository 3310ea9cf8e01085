#include "stack.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <map>
#include <system_error>

#include "core/config.hpp"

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

fs::path absolute_normal(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  return a.lexically_normal();
}

fs::path existing_file(const ConfigNode& node, const std::string& key) {
  const fs::path p = absolute_normal(node.get_path(key));
  std::error_code ec;
  if (!fs::exists(p, ec)) node.fail(key, "no such file: " + p.string());
  if (fs::is_directory(p, ec)) node.fail(key, "is a directory, expected a file: " + p.string());
  return p;
}

bool valid_name(const std::string& name) {
  if (name.empty()) return false;
  for (const char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::vector<std::string> read_args(const ConfigNode& component, const YAML::Node& raw) {
  std::vector<std::string> out;
  const auto args = component.optional_child("args");
  if (!args) return out;
  if (!args->is_sequence()) component.fail("args", "expected a list of strings, e.g. [\"--csv\", \"out.csv\"]");
  for (std::size_t i = 0; i < args->size(); ++i) {
    const ConfigNode element = args->at(i);
    if (!element.is_scalar()) element.fail("", "expected a string, got a list or mapping");
    // ConfigNode has no scalar accessor for sequence elements of strings: the checked element's
    // text comes from the same file parsed directly.
    out.push_back(raw["args"][i].Scalar());
  }
  return out;
}

ComponentSpec read_component(const ConfigNode& node, const YAML::Node& raw) {
  ComponentSpec c;
  c.where = node.where();
  if (!node.is_map()) node.fail("", "expected a mapping with at least name and program");
  c.name = node.get_string("name");
  if (!valid_name(c.name)) node.fail("name", "invalid name '" + c.name + "'; use lower-case letters, digits and '_'");
  if (c.name == "launch") node.fail("name", "'launch' is reserved for the launcher's own log lines");
  c.program = node.get_string("program");
  // Not node.where("program"): ConfigNode::where(key) assigns through a YAML::Node handle and so
  // rewrites the document (harmless only right before a throw); where() of the child is safe.
  c.program_where = node.child("program").where();
  if (c.program.empty()) node.fail("program", "empty program");
  if (node.optional_child("config")) c.config = existing_file(node, "config");  // "config:" alone is an error
  c.args = read_args(node, raw);
  const std::string restart = node.get_choice("restart", "never", {"never", "on-failure", "always"});
  c.restart = restart == "always" ? Restart::always : restart == "on-failure" ? Restart::on_failure : Restart::never;
  c.max_restarts = node.get_int("max_restarts", 3, 0, 1000000);
  c.restart_delay = node.get_double("restart_delay", 1.0, 0.0, 3600.0);
  c.ends_stack = node.get_bool("ends_stack", false);
  c.finish = node.get_choice("finish", "stop", {"stop", "wait"}) == "wait" ? Finish::wait : Finish::stop;
  c.enabled = node.get_bool("enabled", true);
  c.selected = c.enabled;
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

std::vector<std::string> Stack::command(const ComponentSpec& c) const {
  std::vector<std::string> argv;
  argv.push_back(c.program_path.empty() ? c.program : c.program_path.string());
  argv.insert(argv.end(), {"--scenario", scenario.string()});
  if (c.config) argv.insert(argv.end(), {"--config", c.config->string()});
  argv.insert(argv.end(), {"--domain", std::to_string(domain), "--vehicle-id", std::to_string(vehicle_id), "--mode",
                           mode, "--log-level", log_level});
  argv.insert(argv.end(), c.args.begin(), c.args.end());
  return argv;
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
  if (s.name.empty()) root.fail("name", "empty name");
  s.domain = root.get_int("domain", 0, 0, 232);
  s.mode = root.get_choice("mode", "lockstep", {"lockstep", "realtime"});
  s.vehicle_id = root.get_int("vehicle_id", 1, 0, 1 << 30);
  s.scenario = existing_file(root, "scenario");
  s.log_level = root.get_choice("log_level", "info", {"trace", "debug", "info", "warn", "error"});
  s.stop_timeout = root.get_double("stop_timeout", 5.0, 0.0, 3600.0);
  s.finish_timeout = root.get_double("finish_timeout", 30.0, 0.0, 86400.0);

  const ConfigNode components = root.child("components");
  if (!components.is_sequence()) root.fail("components", "expected a list of components");
  s.components_where = components.where();
  if (components.size() == 0) root.fail("components", "expected at least one component");
  std::map<std::string, std::string> first_use;
  for (std::size_t i = 0; i < components.size(); ++i) {
    const ConfigNode element = components.at(i);
    ComponentSpec c = read_component(element, raw["components"][i]);
    const auto [it, inserted] = first_use.emplace(c.name, element.key_path());
    if (!inserted) element.fail("name", "duplicate component name '" + c.name + "' (also " + it->second + ")");
    s.components.push_back(std::move(c));
  }
  root.finish();
  return s;
}

namespace {

bool executable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

}  // namespace

std::vector<ProgramError> resolve_programs(Stack& stack, const fs::path& own_dir) {
  std::vector<ProgramError> errors;
  const fs::path stack_dir = stack.file.parent_path();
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
    std::vector<fs::path> dirs;
    if (!own_dir.empty()) dirs.push_back(own_dir);
    std::string searched = own_dir.empty() ? std::string() : own_dir.string();
    if (const char* path = std::getenv("PATH")) {
      std::string all = path;
      std::size_t start = 0;
      while (start <= all.size()) {
        const std::size_t end = std::min(all.find(':', start), all.size());
        const std::string dir = all.substr(start, end - start);
        dirs.emplace_back(dir.empty() ? "." : dir);
        start = end + 1;
      }
    }
    for (const auto& d : dirs) {
      const fs::path candidate = d / c.program;
      if (executable_file(candidate)) {
        c.program_path = absolute_normal(candidate);
        break;
      }
    }
    if (c.program_path.empty()) {
      errors.push_back({c.program_where + ": program '" + c.program + "' not found in " +
                        (searched.empty() ? std::string() : searched + " or ") + "$PATH"});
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
