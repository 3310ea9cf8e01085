#pragma once
// A process's real-time requests, one type for the three places that handle them: the node applies
// them (middleware/node_app.hpp: apply_realtime, raise_control_thread), the launcher reads them from
// a stack file's `realtime:` and writes them into units (tools/launch), and the latency tool
// passes them to what it starts (tools/latency). realtime_flags() is how they travel on a command
// line: the node options --cpu N, --fifo P, --mlockall.
#include <string>
#include <vector>

namespace hov {

struct RealtimeOptions {
  int cpu = -1;              ///< pin the process to this CPU (-1: no pinning)
  int fifo_priority = 0;     ///< SCHED_FIFO priority 1..99 (0: normal scheduling)
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
};

/// The node options that ask for `options` (empty when it asks for nothing).
inline std::vector<std::string> realtime_flags(const RealtimeOptions& options) {
  std::vector<std::string> flags;
  if (options.cpu >= 0) flags.insert(flags.end(), {"--cpu", std::to_string(options.cpu)});
  if (options.fifo_priority > 0) flags.insert(flags.end(), {"--fifo", std::to_string(options.fifo_priority)});
  if (options.lock_memory) flags.push_back("--mlockall");
  return flags;
}

}  // namespace hov
