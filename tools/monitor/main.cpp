// hov_monitor: joins every topic of a running stack by source_sequence into the same step records
// as the in-process runner, and prints the same metrics table (and optionally the same CSV).
//
// Topics (QoS profile monitor_reader: reliable, deep history, no deadline, so it never slows or
// fails a stack): reads hov/state, hov/reference, hov/current_estimate, hov/speed_command,
// hov/wrench, hov/thruster_command, hov/allocation_status of one vehicle; writes hov/component_status.
// A step is recorded once all seven samples of its sequence are in. Lockstep: every step must be
// complete (else exit 3). Real time: a step still incomplete when a step `skip_after` later is
// complete is counted missing and skipped (a killed node, a lost sample).
// The run ends when the scenario's last step is recorded, when the vehicle has said "finalized" and
// no sample filled an open step for `finish_grace` seconds (samples still in flight keep the
// monitor waiting: a secured run on a loaded machine delivers them up to a second late; repeated
// and stop samples of steps already joined do not), or on SIGINT/SIGTERM.
// What was joined is reported, with the number of steps missing, the topics the first open step
// lacks and the samples DDS reported lost (dropped from a writer's history before this reader
// acknowledged them: they will never arrive).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>

#include "allocation/allocator.hpp"
#include "core/angles.hpp"
#include "middleware/convert.hpp"
#include "middleware/node_app.hpp"
#include "middleware/startup_barrier.hpp"
#include "middleware/step_samples.hpp"
#include "sim/closed_loop.hpp"
#include "sim/csv_writer.hpp"

namespace {

using namespace hov;

using Partial = mw::StepSamples;

/// Takes every queued sample of one topic into the partial records; returns how many filled a
/// topic of an open step that was empty (news; a repeated or stop sample of a step already
/// joined is not, so the stop outputs of stages still running after the vehicle ended do not
/// keep the monitor waiting).
template <class PubSub, class Field>
std::uint64_t drain(mw::Reader<PubSub>& reader, std::map<std::uint64_t, Partial>& pending, std::uint64_t first_open,
           Field field, mw::NodeStatus& status, const mw::NodeLimits& limits, std::uint64_t max_open) {
  typename PubSub::type sample;
  std::uint64_t filled = 0;
  while (reader.take_next(sample)) {
    status.sample_in();
    const std::uint64_t k = sample.header().source_sequence();
    if (const char* reason = mw::check_sample(sample, limits)) {  // garbage is no part of the run
      status.rejected(reader.get()->get_topicdescription()->get_name().c_str(), reason, k);
      continue;
    }
    if (k > max_open) {
      status.rejected(reader.get()->get_topicdescription()->get_name().c_str(), "sequence beyond the run", k);
      continue;
    }
    if (k < first_open) continue;  // a repeated sample of a step already recorded
    auto& slot = pending[k].*field;
    if (!slot) ++filled;
    slot = sample;
  }
  return filled;
}

}  // namespace

int main(int argc, char** argv) {
  mw::NodeApp app("monitor", "Stack monitor: joins the topics of a run and prints the in-process runner's metrics table.");
  std::string csv_path;
  int skip_after = 50;
  double finish_grace = 1.0;
  double ready_settle_seconds = 1.0;
  app.cli().add_option("--csv", csv_path, "Write the time series (the in-process runner's CSV) to this file");
  app.cli().add_option("--skip-after", skip_after, "Real time: steps after which an incomplete step is skipped")
      ->check(CLI::Range(1, 100000));
  app.cli()
      .add_option("--ready-settle", ready_settle_seconds,
                  "Seconds every reader must stay matched before saying \"ready\" (the writers' side of the match)")
      ->check(CLI::Range(0.0, 60.0));
  app.cli()
      .add_option("--finish-grace", finish_grace,
                  "Seconds without any sample, after the vehicle has finalized, before the missing steps are given up")
      ->check(CLI::Range(0.1, 600.0));
  app.discover_everything();
  if (const int rc = app.init(argc, argv); rc >= 0) return rc;
  int exit_code = 0;
  const int rc = app.run([&](mw::Participant& participant, mw::NodeStatus& status) {
    const sim::Scenario& scenario = app.scenario();
    std::unique_ptr<sim::CsvWriter> csv;
    if (!csv_path.empty()) csv = std::make_unique<sim::CsvWriter>(csv_path, scenario.thrusters.size());
    mw::Wakeup wakeup;
    auto reader = [&](const auto& topic) {
      using PubSub = typename std::decay_t<decltype(topic)>::PubSubType;
      auto r = std::make_unique<mw::Reader<PubSub>>(participant, topic, mw::queue(topic.monitor_profile));
      r->accept_only_vehicle(app.vehicle_id());
      r->set_wakeup(&wakeup);
      return r;
    };
    auto states = reader(mw::topic::state);
    auto references = reader(mw::topic::reference);
    auto estimates = reader(mw::topic::current_estimate);
    auto speeds = reader(mw::topic::speed_command);
    auto wrenches = reader(mw::topic::wrench);
    auto commands = reader(mw::topic::thruster_command);
    auto allocations = reader(mw::topic::allocation_status);

    // The vehicle's last ComponentStatus says "finalized": what has not arrived `finish_grace` after
    // it and after the last sample that did arrive never will.
    mw::Reader component_status(participant, mw::topic::component_status, mw::queue());
    component_status.accept_only_vehicle(app.vehicle_id());
    std::optional<std::chrono::steady_clock::time_point> vehicle_done;
    auto last_arrival = std::chrono::steady_clock::now();
    const auto grace = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(finish_grace));
    auto given_up = [&] {
      return vehicle_done && std::chrono::steady_clock::now() - std::max(*vehicle_done, last_arrival) > grace;
    };
    msg::ComponentStatus component;

    sim::MetricsAccumulator metrics(scenario);
    std::map<std::uint64_t, Partial> pending;
    const auto total = static_cast<std::uint64_t>(scenario.total_steps());
    std::uint64_t next = 0, recorded = 0, missing = 0, seen = wakeup.generation();
    const bool lockstep = app.mode() == mw::RunMode::lockstep;
    // Ready (every reader matched a writer): the vehicle waits for this before its first state.
    bool announced_ready = false;
    mw::ReadySettle ready_settle(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(ready_settle_seconds)));
    auto all_matched = [&] {
      return states->matched() > 0 && references->matched() > 0 && estimates->matched() > 0 && speeds->matched() > 0 &&
             wrenches->matched() > 0 && commands->matched() > 0 && allocations->matched() > 0;
    };
    while (next < total && !mw::stop_requested() && !given_up()) {
      while (component_status.take_next(component)) {
        if (component.component_name() == "vehicle" && component.lifecycle_state() == msg::LIFECYCLE_FINALIZED && !vehicle_done) {
          vehicle_done = std::chrono::steady_clock::now();
        }
      }
      const auto& limits = app.params().limits;
      const std::uint64_t filled = drain(*states, pending, next, &Partial::state, status, limits, total) +
                                  drain(*references, pending, next, &Partial::reference, status, limits, total) +
                                  drain(*estimates, pending, next, &Partial::estimate, status, limits, total) +
                                  drain(*speeds, pending, next, &Partial::speed, status, limits, total) +
                                  drain(*wrenches, pending, next, &Partial::wrench, status, limits, total) +
                                  drain(*commands, pending, next, &Partial::command, status, limits, total) +
                                  drain(*allocations, pending, next, &Partial::allocation, status, limits, total);
      if (filled > 0) last_arrival = std::chrono::steady_clock::now();
      while (next < total && !pending.empty()) {
        auto it = pending.begin();
        if (it->first > next) {  // nothing at all of step `next` (real time: skipped by the stack)
          if (lockstep) break;
          missing += it->first - next;
          next = it->first;
        }
        if (it->second.complete()) {
          const sim::StepRecord record = it->second.to_record();
          metrics.add(record);
          if (csv) csv->write(record);
          ++recorded;
        } else {
          // Skip only in real time, once a later step is complete.
          bool later_complete = false;
          if (!lockstep) {
            auto later = pending.lower_bound(next + static_cast<std::uint64_t>(skip_after));
            for (; later != pending.end() && !later_complete; ++later) later_complete = later->second.complete();
          }
          if (!later_complete) break;
          ++missing;
        }
        pending.erase(it);
        ++next;
      }
      mw::report_inputs(status, *states, *references, *estimates, *speeds, *wrenches, *commands, *allocations);
      if (!announced_ready && ready_settle.ready(all_matched())) {
        announced_ready = true;
        status.ready();
      }
      status.publish_if_due();
      wakeup.wait_until(seen, std::chrono::steady_clock::now() + std::chrono::milliseconds(200));
    }
    // Why the run is incomplete: the first open step's missing topics, the samples lost in transit.
    std::string first_open;
    if (next < total) {
      const auto it = pending.find(next);
      first_open = "step " + std::to_string(next) + " lacks " +
                   (it == pending.end() ? std::string("every topic") : it->second.missing_topics());
    }
    std::string lost;
    auto count_lost = [&lost](const auto& reader) {
      if (reader->lost() == 0) return;
      lost += (lost.empty() ? "" : ", ") + reader->get()->get_topicdescription()->get_name() + " " +
              std::to_string(reader->lost());
    };
    count_lost(states), count_lost(references), count_lost(estimates), count_lost(speeds), count_lost(wrenches),
        count_lost(commands), count_lost(allocations);
    // Flush: steps complete in order, the rest missing.
    for (; next < total; ++next) {
      auto it = pending.find(next);
      if (it != pending.end() && it->second.complete()) {
        const sim::StepRecord record = it->second.to_record();
        metrics.add(record);
        if (csv) csv->write(record);
        ++recorded;
      } else {
        ++missing;
      }
    }
    if (csv) csv->close();
    std::cout << sim::format_metrics(scenario, metrics.finish()) << std::flush;
    if (missing > 0) {
      spdlog::warn("{} of {} steps recorded, {} missing; {}; samples lost in transit: {}", recorded, total, missing,
                   first_open.empty() ? "the last steps were skipped" : first_open, lost.empty() ? "none" : lost);
      if (lockstep && !mw::stop_requested()) exit_code = 3;  // a lockstep run that lost steps (not a user stop)
    } else {
      spdlog::info("all {} steps recorded", recorded);
    }
  });
  return rc != 0 ? rc : exit_code;
}
