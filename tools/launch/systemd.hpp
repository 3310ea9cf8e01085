#pragma once
// hov_launch --emit-systemd DIR: instead of running the stack, writes systemd units that run it,
// one directory per host (deploy/stacks/README.md, "systemd units"):
//   DIR/HOST/hov-STACK-COMPONENT.service   every selected component and every discovery server
//   DIR/HOST/hov-STACK.target              Wants= every unit of that host's computer
// HOST is the host's name in the stack file ("local" for components without `host`). The local
// host and the netns hosts are one computer: their targets are the same file, which Wants= the
// units of all of them (so their directories can be installed together); an ssh host is a
// computer of its own.
#include <filesystem>
#include <string>
#include <vector>

#include "stack.hpp"

namespace hov::launch {

struct HostUnits {
  std::string host;
  std::string computer;                      ///< "this computer" or "ssh USER@HOST"
  std::filesystem::path dir;                 ///< DIR/HOST
  std::string target;                        ///< hov-STACK.target
  std::vector<std::filesystem::path> files;  ///< the services, then the target
};

/// Writes the units (programs resolved first: ExecStart needs absolute paths). Throws
/// hov::ConfigError when the stack name cannot be part of a unit name, std::runtime_error when
/// a file cannot be written.
std::vector<HostUnits> emit_systemd(const Stack& stack, const std::filesystem::path& dir);

/// What the launcher prints after writing the units: "wrote FILE" for every file, then one
/// install command per computer (the directories of the hosts on this computer go together).
std::string emitted_text(const std::vector<HostUnits>& written);

/// One ExecStart= word, quoted for systemd when it needs it (% and $ escaped as %% and $$).
std::string systemd_exec_quote(const std::string& word);

}  // namespace hov::launch
