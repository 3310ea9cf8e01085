#include "middleware/node_app.hpp"

#include "middleware/participant_cli.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <spdlog/sinks/stdout_color_sinks.h>

#include <cerrno>
#include <cstdio>
#include <cmath>
#include <cstring>

namespace hov::mw {

const char* to_string(RunMode mode) { return mode == RunMode::lockstep ? "lockstep" : "realtime"; }

void apply_realtime(const RealtimeOptions& options) {
  if (options.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(options.cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
      spdlog::warn("cannot pin to CPU {} ({}): running unpinned", options.cpu, std::strerror(errno));
    } else {
      spdlog::info("pinned to CPU {}", options.cpu);
    }
  }
  if (options.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = options.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
      spdlog::warn("cannot use SCHED_FIFO priority {} ({}): running with normal scheduling", options.fifo_priority,
                   std::strerror(errno));
    } else {
      spdlog::info("SCHED_FIFO priority {}", options.fifo_priority);
    }
  }
  if (options.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      spdlog::warn("cannot lock memory ({}): pages may be swapped", std::strerror(errno));
    } else {
      spdlog::info("memory locked");
    }
  }
}

void raise_control_thread(const RealtimeOptions& options) {
  if (options.fifo_priority <= 0 || options.fifo_priority >= 99) return;
  sched_param param{};
  param.sched_priority = options.fifo_priority + 1;
  if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
    spdlog::warn("cannot raise the control thread to SCHED_FIFO {} ({})", param.sched_priority, std::strerror(errno));
  }
}

PeriodicClock::PeriodicClock(double period_seconds)
    : period_(std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(period_seconds))),
      next_(std::chrono::steady_clock::now() + period_) {}

int PeriodicClock::wait_next() {
  // steady_clock is CLOCK_MONOTONIC on Linux: sleep to the absolute boundary.
  const auto since_epoch = std::chrono::duration_cast<std::chrono::nanoseconds>(next_.time_since_epoch()).count();
  timespec target{};
  target.tv_sec = static_cast<time_t>(since_epoch / 1000000000);
  target.tv_nsec = static_cast<long>(since_epoch % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
    if (stop_requested()) break;
  }
  next_ += period_;
  int skipped = 0;
  const auto now = std::chrono::steady_clock::now();
  while (next_ <= now) {  // overran by more than a period: skip the boundaries already passed
    next_ += period_;
    ++skipped;
  }
  skipped_ += static_cast<std::uint64_t>(skipped);
  return skipped;
}

NodeApp::NodeApp(std::string component, const std::string& description)
    : component_(std::move(component)), app_(description, "hov_" + component_) {
  app_.add_option("--scenario", scenario_path_, "Scenario file (deploy/scenarios/*.yaml): the algorithm's parameters")
      ->required();
  app_.add_option("--config", config_path_, "Node parameters (deploy/config/" + component_ + ".yaml); defaults if absent");
  app_.add_option("--domain", domain_, "DDS domain id")->check(CLI::Range(0, 232));
  app_.add_option("--vehicle-id", vehicle_id_override_, "Vehicle id (overrides the config)")->check(CLI::Range(0, 1 << 30));
  app_.add_option("--mode", mode_name_, "lockstep (deterministic, as fast as the chain) or realtime (on the clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app_.add_option("--duration", duration_override_, "Run for this many seconds instead of the scenario's duration")
      ->check(CLI::Range(1e-3, 1e7));
  app_.add_option("--rate", rate_,
                  "Real time: run the loop at this rate (Hz) instead of 1/T; each period still advances the "
                  "simulation by the scenario's T, and deadlines are multiples of 1/rate")
      ->check(CLI::Range(0.01, 100000.0));
  add_participant_options(app_, participant_);
  app_.add_option("--log-level", log_level_, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app_.add_option("--cpu", realtime_.cpu, "Pin the process to this CPU (real-time runs)")->check(CLI::Range(0, 1023));
  app_.add_option("--fifo", realtime_.fifo_priority, "SCHED_FIFO priority 1-99 (needs CAP_SYS_NICE)")
      ->check(CLI::Range(1, 99));
  app_.add_flag("--mlockall", realtime_.lock_memory, "Lock the process's memory (needs CAP_IPC_LOCK)");
  app_.add_option("--starved-exit", starved_exit_,
                  "Exit with status 3 after this many seconds starved of the node's own inputs (an input missing "
                  "or stale since the last output made from fresh inputs), so that the launcher or systemd restarts "
                  "it; 0: never. At least two input deadlines")
      ->check(CLI::Range(0.0, 86400.0));
  app_.add_flag("--check", check_only_,
                "Read and check the scenario and the config (every file they name), print what was checked, exit "
                "(0: valid; 1: the error, naming the file, key and line). No DDS participant is created");
}

int NodeApp::init(int argc, char** argv, const std::function<void(const ConfigNode&)>& load_specific) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app_.exit(e);
  }
  // Logs go to stderr; stdout is for a program's results (the monitor's table).
  spdlog::set_default_logger(spdlog::stderr_color_mt(component_));
  spdlog::set_level(spdlog::level::from_str(log_level_));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + component_ + "] [%l] %v");
  mode_ = mode_name_ == "realtime" ? RunMode::realtime : RunMode::lockstep;
  if (rate_ > 0.0 && mode_ != RunMode::realtime) {
    spdlog::error("--rate needs --mode realtime (lockstep runs as fast as the chain)");
    return 1;
  }
  try {
    scenario_ = sim::Scenario::load(scenario_path_).with_derived_seeds();
    if (duration_override_ > 0.0) scenario_.duration = std::max(duration_override_, scenario_.control_period);
    params_.limits.num_thrusters = scenario_.thrusters.size();
    if (!config_path_.empty()) {
      const ConfigNode node = ConfigNode::load_file(config_path_);
      params_.vehicle_id = static_cast<unsigned>(node.get_int("vehicle_id", 1, 0, 1 << 30));
      params_.status_period = node.get_double("status_period", params_.status_period, 0.01, 3600.0);
      params_.deadline_periods = node.get_double("deadline_periods", params_.deadline_periods, 1.0, 1000.0);
      params_.lockstep_timeout = node.get_double("lockstep_timeout", params_.lockstep_timeout, 1e-3, 3600.0);
      params_.join_periods = node.get_double("join_periods", params_.join_periods, 0.0, 10.0);
      params_.freshness_periods = node.get_double("freshness_periods", params_.freshness_periods, 1.0, 1000.0);
      params_.source_timeout_periods =
          node.get_double("source_timeout_periods", params_.source_timeout_periods, 1.0, 1000.0);
      params_.sequence_slack = static_cast<std::uint64_t>(
          node.get_int("sequence_slack", static_cast<int>(params_.sequence_slack), 0, 1000000));
      params_.lockstep_max_rate = node.get_double("lockstep_max_rate", params_.lockstep_max_rate, 1.0, 1e9);
      if (auto limits = node.optional_child("limits")) {
        NodeLimits& l = params_.limits;
        l.max_position = limits->get_double("max_position", l.max_position, 1.0, 1e9);
        l.max_speed = limits->get_double("max_speed", l.max_speed, 1e-3, 1e6);
        l.max_acceleration = limits->get_double("max_acceleration", l.max_acceleration, 1e-3, 1e9);
        l.max_wrench = limits->get_double("max_wrench", l.max_wrench, 1.0, 1e12);
        limits->finish();
      }
      if (load_specific) load_specific(node);
      node.finish();
    } else if (load_specific) {
      load_specific(ConfigNode::load_string("{}", "defaults of " + component_));
    }
    if (vehicle_id_override_ >= 0) params_.vehicle_id = static_cast<unsigned>(vehicle_id_override_);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  if (starved_exit_ > 0.0 && starved_exit_ < 2.0 * std::chrono::duration<double>(input_deadline()).count()) {
    spdlog::error("--starved-exit {} s is shorter than two input deadlines ({} s in {} mode): one late sample would end "
                  "the node",
                  starved_exit_, 2.0 * std::chrono::duration<double>(input_deadline()).count(), to_string(mode_));
    return 1;
  }
  if (required_controller_ && scenario_.controller != *required_controller_) {
    spdlog::error("{}: controller.type is {}: {} is a stage of the {} controller", scenario_path_,
                  sim::to_string(scenario_.controller), component_, sim::to_string(*required_controller_));
    return 1;
  }
  if (check_only_) {
    std::printf("%s: %s%s%s: valid\n", component_.c_str(), scenario_path_.c_str(), config_path_.empty() ? "" : " and ",
                config_path_.c_str());
    return 0;
  }
  return -1;
}

std::chrono::nanoseconds NodeApp::lockstep_timeout() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(params_.lockstep_timeout));
}

safety::SourceGuardParams NodeApp::source_guard() const {
  safety::SourceGuardParams p;
  p.source_timeout_ns = static_cast<std::int64_t>(1e9 * params_.source_timeout_periods * loop_period());
  p.max_rate = mode_ == RunMode::realtime ? 2.0 / loop_period() : params_.lockstep_max_rate;
  p.sequence_slack = params_.sequence_slack;
  return p;
}

safety::Freshness NodeApp::freshness() const {
  safety::Freshness f;
  f.window = static_cast<std::uint64_t>(std::floor(params_.freshness_periods));
  f.max_age_ns = input_deadline().count();
  return f;
}

std::chrono::nanoseconds NodeApp::join_wait() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(params_.join_periods * loop_period()));
}

int NodeApp::run(const std::function<void(Participant&, NodeStatus&)>& body) {
  install_stop_handlers();
  install_crash_reporter();
  apply_realtime(realtime_);
  try {
    participant_.domain = domain_;
    Participant participant(participant_);
    raise_control_thread(realtime_);
    NodeStatus status(participant, component_, params_.vehicle_id, params_.status_period, loop_period(), starved_exit_);
    spdlog::info("vehicle {}, domain {}, {} mode, scenario {}, control period {} s, loop period {} s, deadline {} s",
                 params_.vehicle_id, domain_, to_string(mode_), scenario_.name, scenario_.control_period, loop_period(),
                 deadline());
    try {
      body(participant, status);
    } catch (...) {
      status.error();  // the last status says error
      status.publish_final();
      throw;
    }
    status.publish_final();
    if (status.starved()) return kExitStarved;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  return 0;
}

}  // namespace hov::mw
