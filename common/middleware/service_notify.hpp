#pragma once
// The keep-alive a node sends to whatever supervises it: hov_launch (a stack component's
// `watchdog:`, deploy/stacks/README.md) or systemd (WatchdogSec= in the emitted unit). Both speak
// the sd_notify(3) protocol: the supervisor sets NOTIFY_SOCKET (a unix datagram socket) and
// WATCHDOG_USEC (its timeout) in the node's environment; the node sends "READY=1" once its loop
// runs and "WATCHDOG=1" at least every WATCHDOG_USEC / 2 while its loop makes progress. A node
// frozen (SIGSTOP) or stuck (a deadlock in the middleware) sends nothing, and the supervisor kills
// and restarts it. Without the variables every call is a no-op.
#include <chrono>

namespace hov::mw {

class ServiceNotifier {
 public:
  /// Reads NOTIFY_SOCKET and WATCHDOG_USEC (sd_watchdog_enabled(3)). Both stay set: sd_notify(3)
  /// reads NOTIFY_SOCKET at every call.
  ServiceNotifier();
  bool watchdog_enabled() const { return interval_.count() > 0; }
  /// The supervisor's timeout (0 without a watchdog).
  std::chrono::microseconds timeout() const { return timeout_; }
  /// From the node's loop, as often as it likes: sends READY=1 the first time, then WATCHDOG=1
  /// once per timeout / 4 (at most one datagram then; a call costs one clock read otherwise).
  void keep_alive();
  /// The node is stopping (STOPPING=1): a supervisor that waits for the exit knows it is no hang.
  void stopping();

 private:
  std::chrono::microseconds timeout_{0}, interval_{0};
  std::chrono::steady_clock::time_point last_{};
  bool notify_ = false, ready_sent_ = false;
};

}  // namespace hov::mw
