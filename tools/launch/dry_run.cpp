#include "dry_run.hpp"

#include <sstream>

#include "placement.hpp"

namespace hov::launch {

std::string describe_policy(const ComponentSpec& c) {
  std::ostringstream out;
  out << "restart " << to_string(c.restart);
  if (c.restart != Restart::never) {
    out << ", max_restarts " << c.max_restarts << ", restart_delay " << c.restart_delay << " s";
  }
  if (c.watchdog > 0.0) out << ", watchdog " << c.watchdog << " s";
  if (c.ends_stack) out << ", ends_stack";
  if (c.finish == Finish::wait) out << ", finish wait";
  return out.str();
}

std::string dry_run_text(const Stack& stack, bool only) {
  std::ostringstream out;
  out << "# stack " << stack.name << " (" << stack.file.string() << "): domain " << stack.domain << ", mode "
      << stack.mode << ", vehicle_id " << stack.vehicle_id << ", log_level " << stack.log_level << "\n";
  if (stack.has_hosts()) {
    for (const auto& h : stack.hosts) out << "# host " << h.name << ": " << describe_host(h) << "\n";
  }
  for (const auto& c : stack.components) {
    if (!c.selected) {
      out << "# " << c.name << ": not started (" << (only ? "not in --only" : "enabled: false") << ")\n";
      continue;
    }
    if (stack.has_hosts()) out << "# " << c.name << " on " << c.host << "\n";
    out << "# " << c.name << ": " << describe_policy(c) << "\n" << shell_join(stack.command(c)) << "\n";
  }
  return out.str();
}

}  // namespace hov::launch
