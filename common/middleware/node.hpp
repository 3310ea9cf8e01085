#pragma once
// What every node shares: stop on SIGINT/SIGTERM, counters of samples in, out, rejected and missed
// deadlines, step-time statistics and overruns, rate-limited logging of rejected samples, and the
// ComponentStatus sample published once per status period (hov/component_status), the keep-alive
// of the supervisor's watchdog (service_notify.hpp), and the exit of a node starved of its inputs.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <string>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/lifecycle.hpp"
#include "middleware/service_notify.hpp"

namespace hov::mw {

/// Installs SIGINT/SIGTERM handlers; stop_requested() turns true on either.
void install_stop_handlers();
bool stop_requested();
/// What SIGTERM does, from the program itself (a node that ends on its own, e.g. starved).
void request_stop();
/// On SIGSEGV, SIGBUS or SIGABRT prints a backtrace to stderr before dying (for the launcher's logs).
void install_crash_reporter();

/// Exit status of a node that ended because it was starved of its inputs (NodeStatus, --starved-exit).
constexpr int kExitStarved = 3;

class NodeStatus {
 public:
  /// `starved_exit` (s, 0: never): a node starved of its own inputs that long requests its stop and
  /// starved() turns true (NodeApp::run then exits with kExitStarved, and the launcher or systemd
  /// restarts it). Starved: since the first input_missing() or stale() after the last active() or
  /// fed(). A stop from upstream that the node passes on (passed_on_stop()) feeds it: the stage that
  /// decided the stop is the one starved, not the ones downstream of it.
  NodeStatus(Participant& participant, std::string component, unsigned vehicle_id, double status_period,
             double control_period, double starved_exit = 0.0);

  void sample_in(std::uint64_t n = 1) { samples_in_ += n; }
  void sample_out(std::uint64_t n = 1) { samples_out_ += n; }
  void deadline_missed() { ++deadline_misses_; }
  /// An input the node needs did not arrive within its deadline: counts a miss, the node goes to
  /// safe_stop, and `what` is logged on the first miss of an episode.
  void input_missing(const char* what);
  /// Inputs are back: ends an episode of misses (logged). The node stays where it is until its
  /// next normal output (active()) or stop (safety_stop()).
  void input_back();
  /// A normal output was published: ends an episode of misses or of safety stops (logged), active.
  void active();
  /// A passive reader (monitor, recorder, latency probe): its readers have matched and settled
  /// (inactive -> ready, published at once: the vehicle's start-up barrier waits for it).
  void ready();
  bool inputs_missing() const { return missing_; }
  /// Counts `count` rejected samples of `topic` and logs why (the last one's reason) at most once a second.
  void rejected(const char* topic, const char* reason, std::uint64_t sequence, std::uint64_t count = 1);
  /// One control step took `seconds` (counted as an overrun above the control period, unless a
  /// clock reports the overruns: clock_overruns()).
  void step_time(double seconds);
  /// A clocked loop (PeriodicClock): the overruns are the period boundaries it skipped, `total` so far.
  void clock_overruns(std::uint64_t total) {
    clocked_ = true;
    overruns_ = total;
  }
  std::uint64_t overruns() const { return overruns_; }
  msg::LifecycleState lifecycle_state() const { return lifecycle_.state(); }
  void set_source(const msg::MessageHeader& header) { source_ = header; }
  /// Totals over the node's readers, reported as they are.
  void set_input_totals(std::uint64_t superseded, std::uint64_t other_vehicle) {
    superseded_ = superseded;
    other_vehicle_ = other_vehicle;
  }
  /// Writers matched with the node's control inputs, and those of them that deliver by data sharing.
  void set_input_matches(int matched, int data_sharing) {
    inputs_matched_ = matched;
    inputs_data_sharing_ = data_sharing;
  }
  /// Samples rejected because a second writer spoke for this vehicle id (SourceGuard R1).
  void set_source_conflicts(std::uint64_t conflicts) { source_conflicts_ = conflicts; }
  /// The topic on which a second writer keeps publishing this vehicle id, or nullptr: logged as an
  /// error when an episode starts and reported in ComponentStatus.duplicate_source.
  void set_duplicate_source(const char* topic);
  bool duplicate_source() const { return duplicate_; }
  /// An input was taken but not used (`reason`: too old, another incarnation): counted, logged at
  /// most once a second.
  void stale(const char* topic, const char* reason);
  /// The node published a safety stop instead of a command (`why`, logged once an episode).
  void safety_stop(const char* why);
  /// A safety stop decided upstream, passed on: the node had its inputs (fed) and stops (safety_stop).
  void passed_on_stop(const char* why) {
    fed();
    safety_stop(why);
  }
  /// The node had every input it needs for this output: ends a starved episode.
  void fed() { starving_ = false; }
  /// The node requested its own stop because it was starved for starved_exit (see the constructor).
  bool starved() const { return starved_; }
  std::uint64_t safety_stops() const { return safety_stops_; }
  std::uint64_t stale_count() const { return stale_; }

  /// Once per loop iteration: publishes ComponentStatus if the status period has passed since the
  /// last one, sends the supervisor's keep-alive (when one is asked for) and ends a starved node.
  void publish_if_due();
  void publish_now();
  /// Publishes the final status (finalized, or error when the node ends on an error) and waits up
  /// to `timeout_s` for readers to acknowledge it.
  void publish_final(double timeout_s = 1.0);
  /// The node ends on an error (an exception): the final status says error.
  void error() { lifecycle_.error(); }

  std::uint64_t rejected_count() const { return rejected_; }
  std::uint64_t deadline_misses() const { return deadline_misses_; }

 private:
  Writer<msg::ComponentStatusPubSubType> writer_;
  msg::ComponentStatus status_;
  msg::MessageHeader source_{};
  std::string component_;
  Lifecycle lifecycle_;
  bool missing_ = false;
  std::chrono::steady_clock::duration status_period_;
  double control_period_;
  std::chrono::steady_clock::time_point last_status_, last_reject_log_;
  std::uint64_t superseded_ = 0, other_vehicle_ = 0;
  int inputs_matched_ = 0, inputs_data_sharing_ = 0;
  std::uint64_t samples_in_ = 0, samples_out_ = 0, rejected_ = 0, deadline_misses_ = 0, steps_ = 0, overruns_ = 0;
  std::uint64_t stale_ = 0, source_conflicts_ = 0, safety_stops_ = 0;
  bool duplicate_ = false, stopping_ = false, clocked_ = false;
  std::chrono::steady_clock::time_point last_stale_log_;
  double step_time_sum_ = 0.0, step_time_max_ = 0.0;
  /// A starved episode: since when, and the first input it lacked.
  void starving(const char* what);
  ServiceNotifier notifier_;
  std::chrono::steady_clock::duration starved_exit_{0};
  std::chrono::steady_clock::time_point starving_since_{};
  const char* starving_what_ = "";
  bool starving_ = false, starved_ = false;
};

}  // namespace hov::mw
