#include "middleware/startup_barrier.hpp"

#include <thread>

#include "middleware/node.hpp"
#include "middleware/topics.hpp"

namespace hov::mw {

namespace {
ReaderOptions<msg::ComponentStatus> status_options(unsigned vehicle_id) {
  ReaderOptions<msg::ComponentStatus> options;
  options.profile = "status_reader";
  options.mailbox = false;
  options.vehicle_id = static_cast<long>(vehicle_id);
  return options;
}
}  // namespace

StartupBarrier::StartupBarrier(Participant& participant, unsigned vehicle_id, std::vector<std::string> components)
    : statuses_(participant, topic::component_status.name, status_options(vehicle_id)), components_(std::move(components)) {}

void StartupBarrier::take_statuses() {
  msg::ComponentStatus status;
  while (statuses_.take_next(status)) {
    if (status.lifecycle_state() == msg::LIFECYCLE_READY || status.lifecycle_state() == msg::LIFECYCLE_ACTIVE) {
      ready_.insert(status.component_name().to_string());
    }
  }
}

bool StartupBarrier::wait(const std::function<bool()>& endpoints_matched, std::chrono::steady_clock::duration timeout,
                          std::chrono::milliseconds poll) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    take_statuses();
    if (missing_components().empty() && endpoints_matched()) return true;
    if (std::chrono::steady_clock::now() >= until || stop_requested()) return false;
    std::this_thread::sleep_for(poll);
  }
}

std::string StartupBarrier::missing_components() const {
  std::string missing;
  for (const auto& name : components_) {
    if (ready_.count(name) == 0) missing += (missing.empty() ? "" : " ") + name;
  }
  return missing;
}

}  // namespace hov::mw
