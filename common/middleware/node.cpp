#include "middleware/node.hpp"
#include "middleware/topics.hpp"

#include <execinfo.h>
#include <unistd.h>

#include <csignal>

namespace hov::mw {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // A program on a remote host runs under `ssh -tt`: when the launcher stops it, the remote side
  // gets SIGHUP, which must be the same orderly stop (final status, recorder closing its file).
  std::signal(SIGHUP, on_signal);
}

bool stop_requested() { return g_stop; }
void request_stop() { g_stop = true; }

namespace {
void on_crash(int sig) {
  void* frames[64];
  const int n = backtrace(frames, 64);
  backtrace_symbols_fd(frames, n, STDERR_FILENO);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
}  // namespace

void install_crash_reporter() {
  for (int sig : {SIGSEGV, SIGBUS, SIGABRT}) std::signal(sig, on_crash);
}

NodeStatus::NodeStatus(Participant& participant, std::string component, unsigned vehicle_id, double status_period,
                       double control_period, double starved_exit)
    : writer_(participant, topic::component_status),
      component_(std::move(component)),
      status_period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(status_period))),
      control_period_(control_period),
      last_status_(std::chrono::steady_clock::now()),
      last_reject_log_(std::chrono::steady_clock::now() - std::chrono::hours(1)),
      last_stale_log_(last_reject_log_) {
  status_.vehicle_id(vehicle_id);
  status_.component_name(component_);
  lifecycle_.configured();
  starved_exit_ = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(starved_exit));
  if (notifier_.watchdog_enabled()) {
    spdlog::info("watchdog: a keep-alive every {} ms at most, the supervisor's timeout {} s",
                 std::chrono::duration_cast<std::chrono::milliseconds>(notifier_.timeout() / 4).count(),
                 std::chrono::duration<double>(notifier_.timeout()).count());
  }
}

void NodeStatus::starving(const char* what) {
  if (starving_) return;
  starving_ = true;
  starving_since_ = std::chrono::steady_clock::now();
  starving_what_ = what;
}

void NodeStatus::rejected(const char* topic, const char* reason, std::uint64_t sequence, std::uint64_t count) {
  rejected_ += count;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_reject_log_ > std::chrono::seconds(1)) {
    spdlog::warn("rejected a sample of {} (sequence {}): {} ({} rejected so far)", topic, sequence, reason, rejected_);
    last_reject_log_ = now;
  }
}

void NodeStatus::set_duplicate_source(const char* topic) {
  const bool duplicate = topic != nullptr;
  if (duplicate && !duplicate_) {
    spdlog::error("a second writer keeps publishing {} for vehicle {}: two vehicles (or stacks) with one id on this "
                  "domain? Its samples are rejected; the first writer is followed",
                  topic, status_.vehicle_id());
  } else if (!duplicate && duplicate_) {
    spdlog::warn("the second writer for vehicle {} is quiet again", status_.vehicle_id());
  }
  duplicate_ = duplicate;
}

void NodeStatus::stale(const char* topic, const char* reason) {
  ++stale_;
  starving(topic);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_stale_log_ > std::chrono::seconds(1)) {
    spdlog::warn("{} not used: {} ({} stale so far)", topic, reason, stale_);
    last_stale_log_ = now;
  }
}

void NodeStatus::safety_stop(const char* why) {
  if (stop_requested()) return;
  ++safety_stops_;
  lifecycle_.safe_stop();
  if (!stopping_) spdlog::warn("safety stop: {}", why);
  stopping_ = true;
}

void NodeStatus::input_missing(const char* what) {
  if (stop_requested()) return;  // a wait cut short by SIGTERM is no missed deadline
  ++deadline_misses_;
  lifecycle_.safe_stop();
  starving(what);
  if (!missing_) spdlog::warn("{} ({} deadline misses so far)", what, deadline_misses_);
  missing_ = true;
}

void NodeStatus::input_back() {
  if (missing_) spdlog::info("inputs back after {} deadline misses", deadline_misses_);
  missing_ = false;
}

void NodeStatus::active() {
  input_back();
  fed();
  if (stopping_) spdlog::info("safety stop over after {} stop outputs: active", safety_stops_);
  stopping_ = false;
  lifecycle_.active();
}

void NodeStatus::ready() {
  if (lifecycle_.ready()) publish_now();
}

void NodeStatus::step_time(double seconds) {
  ++steps_;
  step_time_sum_ += seconds;
  step_time_max_ = std::max(step_time_max_, seconds);
  if (!clocked_ && seconds > control_period_) ++overruns_;
}

void NodeStatus::publish_now() {
  last_status_ = std::chrono::steady_clock::now();
  status_.header(source_);
  status_.lifecycle_state(lifecycle_.state());
  status_.samples_in(samples_in_);
  status_.samples_out(samples_out_);
  status_.samples_rejected(rejected_);
  status_.samples_superseded(superseded_);
  status_.samples_other_vehicle(other_vehicle_);
  status_.deadline_misses(deadline_misses_);
  status_.step_time_mean(steps_ ? step_time_sum_ / static_cast<double>(steps_) : 0.0);
  status_.step_time_max(step_time_max_);
  status_.overruns(overruns_);
  status_.samples_stale(stale_);
  status_.source_conflicts(source_conflicts_);
  status_.duplicate_source(duplicate_);
  status_.safety_stops(safety_stops_);
  status_.inputs_matched(static_cast<std::uint32_t>(inputs_matched_));
  status_.inputs_data_sharing(static_cast<std::uint32_t>(inputs_data_sharing_));
  writer_.write(status_);
}

void NodeStatus::publish_final(double timeout_s) {
  notifier_.stopping();
  lifecycle_.finalize();
  publish_now();
  writer_.get()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(static_cast<long double>(timeout_s)));
}

void NodeStatus::publish_if_due() {
  const auto now = std::chrono::steady_clock::now();
  notifier_.keep_alive();
  if (starving_ && starved_exit_.count() > 0 && !starved_ && now - starving_since_ >= starved_exit_) {
    starved_ = true;
    spdlog::error("starved of its inputs for {} s (first: {}): exiting with status {} to be restarted (--starved-exit)",
                  std::chrono::duration<double>(now - starving_since_).count(), starving_what_, kExitStarved);
    request_stop();
  }
  if (now - last_status_ >= status_period_) publish_now();
}

}  // namespace hov::mw
