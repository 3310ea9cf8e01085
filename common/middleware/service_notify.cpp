#include "middleware/service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>

namespace hov::mw {

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  notify_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  if (notify_ && sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    timeout_ = std::chrono::microseconds(usec);
    interval_ = timeout_ / 4;
  }
}

void ServiceNotifier::keep_alive() {
  if (!notify_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!ready_sent_) {
    ready_sent_ = true;
    last_ = now;
    sd_notify(0, "READY=1\nWATCHDOG=1");
    return;
  }
  if (interval_.count() == 0 || now - last_ < interval_) return;
  last_ = now;
  sd_notify(0, "WATCHDOG=1");
}

void ServiceNotifier::stopping() {
  if (notify_) sd_notify(0, "STOPPING=1");
}

}  // namespace hov::mw
