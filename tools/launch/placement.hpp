#pragma once
// Host placement: the stack file's `hosts:` (deploy/stacks/README.md), the --interface option of a
// component on a host with an address, and how a command runs on its host:
//   local  PROGRAM ARGS...
//   netns  ip netns exec NAME PROGRAM ARGS...          (ip execs: the pid and signals stay the program's)
//   ssh    ssh -o BatchMode=yes -tt SSH_OPTIONS... [USER@]HOST -- 'exec [env VAR=...] PROGRAM ARGS...'
// with every absolute path of an ssh host's command rewritten by its `paths`.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "core/config.hpp"
#include "stack.hpp"

namespace hov::launch {

/// The implicit local host followed by the file's `hosts:` mapping (absent: only the local host).
/// `raw` is the whole file parsed directly (reading.hpp). Throws hov::ConfigError.
std::vector<Host> read_hosts(const ConfigNode& root, const YAML::Node& raw);

const Host* find_host(const std::vector<Host>& hosts, const std::string& name);
/// "local, vehicle_pc, ..." for error messages.
std::string host_names(const std::vector<Host>& hosts);
/// The optional `host` key of a component or discovery server (default "local"): sets `name` and
/// `where` ("file: ...host (line N)") and returns the host; an unknown name is an error naming
/// the key and listing the hosts.
const Host& read_host_key(const ConfigNode& node, const std::vector<Host>& hosts, std::string& name, std::string& where);
/// "netns hovh1, address 10.77.0.1" and the like (dry run, unit comments).
std::string describe_host(const Host& host);

/// `--interface ADDRESS` for a node on a host with an address; nothing otherwise.
std::vector<std::string> interface_args(const Host& host);

/// One path (or `--opt=PATH`) as the host sees it: an absolute path under one of the host's
/// `paths` prefixes gets the remote prefix instead (the longest matching prefix); anything else
/// is returned unchanged.
std::string rewrite_path(const Host& host, const std::string& arg);
std::vector<std::string> rewrite_paths(const Host& host, std::vector<std::string> argv);

/// The environment a component gets from the launcher that must be passed on explicitly where it
/// is not inherited (over ssh, in a systemd unit): FASTRTPS_DEFAULT_PROFILES_FILE and HOV_DATA_DIR when set, made
/// absolute and rewritten for the host. "NAME=VALUE" strings.
std::vector<std::string> forwarded_environment(const Host& host);

/// `argv` (program_command(), local paths) wrapped so that it runs on `host`; `ip` and `ssh` are
/// the programs to use for the wrappers.
std::vector<std::string> host_command(const Host& host, const std::vector<std::string>& argv, const std::string& ip,
                                      const std::string& ssh);

/// Resolves `ip` (netns hosts) and `ssh` (ssh hosts) in $PATH when a selected component needs
/// them. Errors name the host's key.
std::vector<ProgramError> resolve_host_programs(Stack& stack);

/// Every network namespace a selected component runs in exists (/run/netns/NAME). For a real
/// run only: a dry run or systemd units need no namespace yet.
std::vector<ProgramError> check_namespaces(const Stack& stack);

}  // namespace hov::launch
