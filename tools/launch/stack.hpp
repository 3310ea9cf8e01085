#pragma once
// A stack file (deploy/stacks/*.yaml, format in deploy/stacks/README.md): which component programs
// make one run, with which arguments, and how the launcher supervises them. Reading is strict
// (core/config.hpp): every error is a hov::ConfigError naming the file, the key and the line.
// Multi-host additions (hosts, discovery servers, security): placement.hpp, discovery.hpp,
// security.hpp; systemd units: systemd.hpp; the dry run's text: dry_run.hpp. All of tools/launch but
// main.cpp is the library hov_launch_lib (tests/unit/launch_test.cpp).
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/realtime_options.hpp"

namespace hov::launch {

enum class Restart { never, on_failure, always };
enum class Finish { stop, wait };

const char* to_string(Restart restart);

/// Where components run: the launcher's own computer, a Linux network namespace on it (a test
/// host, entered with `ip netns exec`) or another computer reached by ssh.
enum class HostKind { local, netns, ssh };

struct Host {
  std::string name;  ///< key in `hosts:`; "local" for the implicit local host
  HostKind kind = HostKind::local;
  std::string netns;                     ///< kind netns: the namespace name
  std::string ssh;                       ///< kind ssh: [USER@]HOST
  std::vector<std::string> ssh_options;  ///< kind ssh: extra ssh arguments
  std::optional<std::string> address;    ///< IPv4 address of the host (--interface, discovery servers)
  /// kind ssh: local path prefix -> remote path prefix (longest local prefix wins)
  std::vector<std::pair<std::string, std::string>> paths;
  std::string where;       ///< "file: hosts.NAME (line N)"; empty for the implicit local host
  std::string kind_where;  ///< "file: hosts.NAME.netns (line N)" (or .ssh)
};

/// One Fast DDS discovery server (discovery.servers[id]).
struct DiscoveryServer {
  int id = 0;
  std::string address;  ///< the address it listens on (its host's)
  int port = 11811;
};

struct ComponentSpec {
  std::string name;
  std::string program;                         ///< as written in the file
  std::filesystem::path program_path;          ///< absolute; set by resolve_programs()
  std::optional<std::filesystem::path> config; ///< absolute
  std::vector<std::string> args;               ///< from the file, then the --arg values
  /// `realtime:` {cpu 0-1023, fifo 1-98 (the node's control thread runs one above), mlockall}:
  /// the node's --cpu, --fifo, --mlockall, given once so that a systemd unit can also set them
  /// (CPUAffinity=, CPUSchedulingPolicy=fifo and CPUSchedulingPriority=, LimitMEMLOCK=infinity).
  /// Not for discovery servers.
  RealtimeOptions realtime;
  Restart restart = Restart::never;
  /// `watchdog:` (s, 0: none): the component must send a keep-alive (sd_notify "WATCHDOG=1": the
  /// nodes and the tools built on NodeStatus do, from their loops) at least this often; it gets
  /// NOTIFY_SOCKET and WATCHDOG_USEC, and one that falls silent is frozen or stuck: SIGABRT (its
  /// backtrace), SIGKILL after stop_timeout, then restarted as a failure. Before its first
  /// keep-alive (READY=1) it has the stack's startup_timeout. Not on ssh hosts.
  double watchdog = 0.0;
  /// `starved_exit:` (s, 0: none): passed to the node as --starved-exit (middleware/node_app.hpp):
  /// a node starved of its inputs that long exits with status 3, a failure to restart.
  double starved_exit = 0.0;
  int max_restarts = 3;
  double restart_delay = 1.0;
  bool ends_stack = false;
  Finish finish = Finish::stop;
  bool enabled = true;
  bool selected = true;  ///< enabled, or named by --only
  std::string host = "local";  ///< a Host::name of the stack
  std::string identity;        ///< security identity (SECDIR/identities/IDENTITY); default: the name
  /// Set for the launcher's own discovery_server_ID components (made from `discovery:`): they
  /// run fast-discovery-server, start first, stop last and do not keep the run going.
  std::optional<DiscoveryServer> server;

  std::string where;          ///< "file: components[i] (line N)"
  std::string program_where;  ///< "file: components[i].program (line N)"
  std::string host_where;      ///< "file: components[i].host (line N)"
  std::string identity_where;  ///< "file: components[i].identity (line N)"
};

struct Stack {
  std::filesystem::path file;  ///< as given on the command line
  std::string name;
  std::string name_where;  ///< "file: name (line N)"
  int domain = 0;
  std::string mode = "lockstep";
  int vehicle_id = 1;
  std::filesystem::path scenario;  ///< absolute
  std::string log_level = "info";
  double stop_timeout = 5.0;
  double finish_timeout = 30.0;
  /// s from the start of a component with a `watchdog:` to its first keep-alive (READY=1).
  double startup_timeout = 60.0;
  /// With security: participants of the domain beyond the stack's own that each component keeps
  /// (tools, and restarted components whose old proxy has not expired). See max_participants().
  int spare_participants = 4;
  std::vector<ComponentSpec> components;  ///< the discovery servers first, then the file's list
  std::string components_where;           ///< "file: components (line N)"
  std::vector<Host> hosts;                ///< hosts[0] is the implicit "local"; then the file's `hosts:`
  /// "ADDRESS:PORT" of every discovery server, in id order (empty: multicast discovery).
  std::vector<std::string> discovery_servers;
  std::optional<std::filesystem::path> security;  ///< SECDIR (absolute); set: security on
  std::string security_where;                     ///< "file: security (line N)" or "--security"
  std::string ip_program = "ip", ssh_program = "ssh";  ///< resolved by resolve_host_programs()

  const ComponentSpec* find(const std::string& component) const;
  ComponentSpec* find(const std::string& component);
  const Host& host_of(const ComponentSpec& component) const;
  /// True when the file has a `hosts:` mapping (the dry run then says where each component runs).
  bool has_hosts() const { return hosts.size() > 1; }
  /// With security, each component's --max-participants: the stack's components plus
  /// spare_participants (tools; a restarted component is a new participant while its old proxy
  /// lives out its lease). Each place left free is one a flood of forged announcements can take.
  int max_participants() const;
  /// What runs on the component's host, with local paths and no ip netns / ssh wrapper (argv[0]
  /// is the resolved program path): the program, the node options (--scenario ... --log-level),
  /// --interface, --discovery-server..., --security, the `realtime:` options (--cpu, --fifo,
  /// --mlockall), --starved-exit, then the file's args and the --arg values.
  /// A discovery server: fast-discovery-server -i ID -l ADDRESS -p PORT, then its --arg values.
  std::vector<std::string> program_command(const ComponentSpec& component) const;
  /// The argument vector the launcher executes: program_command() wrapped for the host
  /// (placement.hpp host_command()).
  std::vector<std::string> command(const ComponentSpec& component) const;
};

/// Reads and checks a stack file. Throws hov::ConfigError.
Stack load_stack(const std::filesystem::path& file);

/// The launcher's --only NAME,...: only the named components are selected (enabled: false or
/// not), and the discovery servers, which always run. Throws hov::ConfigError naming
/// `components` for a name that is not a component of the stack.
void select_only(Stack& stack, const std::vector<std::string>& names);
/// The launcher's --arg NAME=ARG, in order: ARG appended to component NAME's args. Throws
/// hov::ConfigError for an argument without NAME= or naming no component.
void append_args(Stack& stack, const std::vector<std::string>& name_args);
/// Throws hov::ConfigError naming `components` when no component other than a discovery server
/// is selected.
void require_selected(const Stack& stack);

/// A program that cannot be found or executed, or a host that is not there (a missing network
/// namespace); the launcher exits 2 on it.
struct ProgramError {
  std::string message;
};

/// Resolves the program of every selected component: a bare name is looked up in `own_dir`
/// (the launcher's directory), then in $PATH; a name with a '/' is a path relative to the stack
/// file. Returns the errors (empty when every program is an executable file).
std::vector<ProgramError> resolve_programs(Stack& stack, const std::filesystem::path& own_dir);

/// The directories of $PATH, in order (an empty entry is ".").
std::vector<std::filesystem::path> path_directories();
/// The first executable regular file `name` in `dirs`, absolute and normalised; empty when none.
std::filesystem::path find_executable(const std::string& name, const std::vector<std::filesystem::path>& dirs);

/// Shell-quotes one argument when it needs it (for logs and --dry-run).
std::string shell_quote(const std::string& arg);
std::string shell_join(const std::vector<std::string>& args);

}  // namespace hov::launch
