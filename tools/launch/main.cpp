// hov_launch: starts the component programs of one stack file (deploy/stacks/*.yaml), relays
// their output and supervises them (restarts, end of run, orderly stop). The stack-file format
// and the run rules are in deploy/stacks/README.md. Components may run on other hosts (network
// namespaces, or computers reached by ssh), with Fast DDS discovery servers and DDS Security
// (placement.hpp, discovery.hpp, security.hpp); --emit-systemd writes systemd units instead of
// running the stack (systemd.hpp).
// Exit status: 0 normal end; 1 bad command line or stack file; 2 a component failed and was not
// recovered, or a program (also ip, ssh) could not be started, or a network namespace is missing;
// 128 + signal (130, 143, 129) when stopped by
// SIGINT, SIGTERM or SIGHUP with no component failure.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "core/config.hpp"
#include "dry_run.hpp"
#include "placement.hpp"
#include "reading.hpp"
#include "security.hpp"
#include "stack.hpp"
#include "supervisor.hpp"
#include "systemd.hpp"

namespace {

namespace fs = std::filesystem;
using hov::launch::Stack;

/// The dry run checks what a real launch would read: every selected component that is one of the
/// project's programs taking --check (accepts_check) runs with its command line plus --check (the scenario, its config
/// and every file they name, read and range-checked by the program itself, no DDS). Components
/// on an ssh host are checked on that host at launch, not here. Returns the number of failures;
/// each is printed with the program's own error.
/// The project's programs that take --check: the nodes (mw::NodeApp) and the recorder.
bool accepts_check(const std::string& program) {
  static const char* const kChecked[] = {"hov_vehicle",  "hov_reference", "hov_observer", "hov_kinematics",
                                         "hov_dynamics", "hov_allocator", "hov_nmpc",     "hov_monitor",
                                         "hov_latency_probe", "hov_record"};
  return std::find(std::begin(kChecked), std::end(kChecked), program) != std::end(kChecked);
}

int check_components(const Stack& stack) {
  int failures = 0;
  for (const auto& c : stack.components) {
    if (!c.selected || c.server) continue;
    if (!accepts_check(c.program_path.filename().string())) continue;  // not ours, or a tool without --check
    if (stack.host_of(c).kind == hov::launch::HostKind::ssh) {
      std::cerr << "# " << c.name << ": not checked here (on ssh host " << c.host << ")\n";
      continue;
    }
    std::vector<std::string> argv = stack.program_command(c);
    argv.push_back("--check");
    const std::string command = hov::launch::shell_join(argv) + " 2>&1";
    std::string output;
    int status = -1;
    if (FILE* pipe = ::popen(command.c_str(), "r")) {
      char buffer[4096];
      std::size_t got = 0;
      while ((got = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, got);
      status = ::pclose(pipe);
    }
    if (status != 0) {
      ++failures;
      std::cerr << "error: " << c.where << ": " << c.name << " would not start:\n" << output;
    } else {
      std::cerr << "# checked " << c.name << ": " << output;
    }
  }
  return failures;
}

int write_units(const Stack& stack, const fs::path& dir) {
  std::vector<hov::launch::HostUnits> written;
  try {
    written = hov::launch::emit_systemd(stack, hov::launch::absolute_normal(dir));
  } catch (const hov::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::runtime_error& e) {
    std::cerr << "error: --emit-systemd: " << e.what() << "\n";
    return 1;
  }
  std::cout << hov::launch::emitted_text(written);
  return 0;
}

fs::path own_directory() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

// Children get their stdio from pipes, but the launcher's own 0, 1, 2 must be open so that no
// pipe is ever created on one of them.
void ensure_standard_fds() {
  for (int fd = 0; fd < 3; ++fd) {
    if (::fcntl(fd, F_GETFD) < 0) {
      const int null_fd = ::open("/dev/null", O_RDWR);
      if (null_fd >= 0 && null_fd != fd) {
        ::dup2(null_fd, fd);
        ::close(null_fd);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  ensure_standard_fds();
  CLI::App app{"Start and supervise the component programs of an HOV stack file (deploy/stacks/*.yaml),\n"
               "on this computer or on the stack's hosts (network namespaces: ip netns exec; other computers:\n"
               "ssh), with Fast DDS discovery servers and DDS Security when the file asks for them\n"
               "(deploy/stacks/README.md). --emit-systemd writes systemd units instead of running.\n"
               "Exit status: 0 normal end, 1 bad command line or stack file, 2 a component failed\n"
               "(not recovered) or could not be started (program or network namespace missing),\n"
               "130/143/129 stopped by SIGINT/SIGTERM/SIGHUP."};
  std::string stack_path, mode, log_level, log_file, scenario, security, systemd_dir;
  std::optional<int> domain, vehicle_id;
  std::vector<std::string> extra_args, only;
  bool dry_run = false;
  app.add_option("STACK_FILE", stack_path, "Stack file (YAML), e.g. deploy/stacks/paper_a_lockstep.yaml")->required();
  app.add_option("--domain", domain, "DDS domain id (overrides the stack file)")->check(CLI::Range(0, 232));
  app.add_option("--mode", mode, "lockstep or realtime (overrides the stack file)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--vehicle-id", vehicle_id, "Vehicle id (overrides the stack file)")->check(CLI::Range(0, 1 << 30));
  app.add_option("--log-level", log_level, "trace, debug, info, warn or error (overrides the stack file)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--arg", extra_args, "NAME=ARG: append one argument to component NAME (repeatable)")
      ->allow_extra_args(false)
      ->type_name("NAME=ARG");
  app.add_option("--scenario", scenario, "Scenario file (overrides the stack file's), e.g. deploy/scenarios/f_qp_mpc_exact.yaml")
      ->check(CLI::ExistingFile);
  app.add_option("--log-file", log_file, "Also append every line (prefixed) to this file");
  app.add_option("--security", security,
                 "DDS Security directory SECDIR (made by hov_pki init SECDIR; overrides the stack file's): every "
                 "component runs with --security SECDIR/identities/IDENTITY")
      ->type_name("SECDIR");
  auto* dry = app.add_flag("--dry-run", dry_run,
                           "Print the command lines (with their ip netns / ssh wrappers) and where each runs, and exit");
  app.add_option("--emit-systemd", systemd_dir,
                 "Write systemd units instead of running: DIR/HOST/hov-STACK-COMPONENT.service and "
                 "DIR/HOST/hov-STACK.target for every host")
      ->type_name("DIR")
      ->excludes(dry);
  app.add_option("--only", only, "Start only these components (comma-separated; overrides enabled: false)")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->type_name("NAME,...");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 1;
  }

  Stack stack;
  try {
    stack = hov::launch::load_stack(stack_path);
    if (domain) stack.domain = *domain;
    if (!mode.empty()) stack.mode = mode;
    if (vehicle_id) stack.vehicle_id = *vehicle_id;
    if (!log_level.empty()) stack.log_level = log_level;
    if (!scenario.empty()) stack.scenario = std::filesystem::absolute(scenario);
    if (!only.empty()) hov::launch::select_only(stack, only);
    hov::launch::append_args(stack, extra_args);
    hov::launch::require_selected(stack);
    hov::launch::apply_security(stack, security.empty() ? std::nullopt : std::optional<fs::path>(security));
  } catch (const hov::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }

  const bool emit = !systemd_dir.empty();
  auto program_errors = hov::launch::resolve_programs(stack, own_directory());
  if (!emit) {  // units run the programs themselves: no ip netns / ssh wrapper, no namespace yet
    for (auto& e : hov::launch::resolve_host_programs(stack)) program_errors.push_back(std::move(e));
  }
  if (!emit && !dry_run) {
    for (auto& e : hov::launch::check_namespaces(stack)) program_errors.push_back(std::move(e));
  }
  if (!program_errors.empty()) {
    for (const auto& e : program_errors) std::cerr << "error: " << e.message << "\n";
    return 2;
  }

  if (dry_run) {
    std::cout << hov::launch::dry_run_text(stack, !only.empty());
    return check_components(stack) == 0 ? 0 : 1;
  }
  if (emit) return write_units(stack, systemd_dir);

  int log_fd = -1;
  if (!log_file.empty()) {
    log_fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) {
      std::cerr << "error: --log-file " << log_file << ": " << std::strerror(errno) << "\n";
      return 1;
    }
  }
  const int signal_fd = hov::launch::Supervisor::install_signal_handling();
  if (signal_fd < 0) {
    std::cerr << "error: cannot set up signal handling: " << std::strerror(errno) << "\n";
    return 2;
  }
  std::cout.flush();
  int status = 0;
  {
    hov::launch::Supervisor supervisor(stack, log_fd, signal_fd);
    status = supervisor.run();
  }
  ::close(signal_fd);
  if (log_fd >= 0) ::close(log_fd);
  return status;
}
