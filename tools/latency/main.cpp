// hov_latency: the latency harness of the stack (issue 6, docs/BENCHMARKS.md). One command runs, on
// this computer or on two test hosts:
//   1. the baseline: hov_pingpong ping / pong, two processes exchanging the stack's state message
//      with the control topics' QoS, transport and reader path, at the same rate and placement;
//   2. the stack in real time at --rate, with hov_latency_probe in the monitor's place, through
//      hov_launch (a stack file written to the output directory);
// then, from the latency trace in the message headers (common/trace/latency_trace.hpp), prints
// p50 / p90 / p99 / p99.9 / max of the end-to-end latency (state published -> thruster command
// received by the vehicle), of every hop (with its ratio to the baseline's one-way p50), of every
// stage's wait and compute time and of every stage's period jitter; the deadline misses and the
// CPU share of every process. Writes to --out: samples.csv (every sample), summary.json,
// histogram.png (gnuplot), the trace, the stack file and every process's log.
//
//   hov_latency [--rate HZ] [--duration S] [--warmup S] [--transport shm|udp|hosts]
//               [--placement free|split|one-core|NAME=CPU,...] [--fifo PRIO] [--mlockall] [--load]
//               [--scenario FILE] [--baseline on|off|only] [--out DIR] [--domain N]
#include <CLI/CLI.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "core/data_files.hpp"
#include "core/latency_stats.hpp"
#include "core/realtime_options.hpp"
#include "hov_msgsPubSubTypes.h"
#include "run.hpp"
#include "stack.hpp"  // hov_launch_lib: find_executable
#include "sim/scenario.hpp"
#include "trace/ddsperf.hpp"
#include "trace/latency_trace.hpp"

namespace fs = std::filesystem;
using namespace hov;
using namespace hov::latency;

namespace {

const char* const kStages[] = {"latency_probe", "observer", "reference", "kinematics", "dynamics", "allocator", "vehicle"};

struct Options {
  double rate = 100.0, duration = 20.0, warmup = 2.0, baseline_duration = 0.0, deadline_periods = 2.5;
  std::string transport = "shm", data_sharing = "on", placement = "free", baseline = "on", ddsperf = "on", out, scenario, netns_prefix = "hlat";
  int fifo = 0, domain = 150, subnet = 150;
  bool mlockall = false, load = false, state_only = false;
};

struct Setup {
  fs::path bin, out;
  std::map<std::string, int> cpu;  // component (and ping / pong) -> CPU
  std::string profile;
  bool hosts = false;
  int thrusters = 8;  // the scenario's: the size of the baselines' message (a VehicleState)
};

/// What must be undone however the run ends: children to stop, test hosts to remove (last first).
std::vector<std::function<void()>> g_cleanups;
void clean_up() {
  while (!g_cleanups.empty()) {
    auto undo = std::move(g_cleanups.back());
    g_cleanups.pop_back();
    undo();
  }
}

[[noreturn]] void fail(const std::string& message, int code = 1) {
  std::cerr << "hov_latency: " << message << '\n';
  clean_up();
  std::exit(code);
}

/// A child that fail() stops: the pong, the load, the launcher.
pid_t spawn_guarded(const std::vector<std::string>& argv, const std::string& log) {
  pid_t pid = -1;
  try {
    pid = spawn(argv, log);
  } catch (const std::exception& e) {
    fail(e.what(), 2);
  }
  g_cleanups.push_back([pid] {
    if (wait_for(pid, std::chrono::milliseconds(0)) < 0) stop(pid);
  });
  return pid;
}

std::map<std::string, int> parse_placement(const std::string& spec) {
  std::map<std::string, int> cpu;
  if (spec == "free") return cpu;
  if (spec == "split") {  // the vehicle side (and the probe, a monitor) on CPU 0, the controller chain on CPU 1
    cpu = {{"vehicle", 0}, {"observer", 0}, {"reference", 0}, {"latency_probe", 0},
           {"kinematics", 1}, {"dynamics", 1}, {"allocator", 1}};
  } else if (spec == "one-core") {
    for (const char* s : kStages) cpu[s] = 0;
    cpu.erase("latency_probe");
  } else {
    std::stringstream items(spec);
    for (std::string item; std::getline(items, item, ',');) {
      const auto eq = item.find('=');
      const std::string name = item.substr(0, eq);
      if (eq == std::string::npos || std::find(std::begin(kStages), std::end(kStages), name) == std::end(kStages)) {
        fail("--placement: '" + item + "' is not NAME=CPU with NAME one of latency_probe, observer, reference, "
             "kinematics, dynamics, allocator, vehicle (or use free, split, one-core)");
      }
      try {
        cpu[name] = std::stoi(item.substr(eq + 1));
      } catch (const std::exception&) {
        fail("--placement: bad CPU in '" + item + "'");
      }
      if (cpu[name] < 0 || cpu[name] >= static_cast<int>(std::thread::hardware_concurrency())) {
        fail("--placement: CPU " + std::to_string(cpu[name]) + " in '" + item + "' does not exist here (" +
             std::to_string(std::thread::hardware_concurrency()) + " CPUs)");
      }
    }
  }
  if (cpu.count("vehicle")) cpu["ping"] = cpu["vehicle"];
  if (cpu.count("kinematics")) cpu["pong"] = cpu["kinematics"];
  return cpu;
}

/// The host of each component with --transport hosts: the vehicle computer (1) and the control computer (2).
int host_of(const std::string& component) {
  return component == "kinematics" || component == "dynamics" || component == "allocator" || component == "pong" ? 2 : 1;
}

/// The real-time options of one process: --placement's CPU, --fifo (not for the probe), --mlockall.
RealtimeOptions realtime_of(const Options& o, const Setup& s, const std::string& component, bool fifo) {
  RealtimeOptions rt;
  if (auto it = s.cpu.find(component); it != s.cpu.end()) rt.cpu = it->second;
  if (fifo) rt.fifo_priority = o.fifo;
  rt.lock_memory = o.mlockall;
  return rt;
}

/// As the stack file's `realtime:` mapping (empty when there is nothing to set).
std::string stack_mapping(const RealtimeOptions& rt) {
  std::string mapping;
  auto add = [&mapping](const std::string& key) { mapping += (mapping.empty() ? "{" : ", ") + key; };
  if (rt.cpu >= 0) add("cpu: " + std::to_string(rt.cpu));
  if (rt.fifo_priority > 0) add("fifo: " + std::to_string(rt.fifo_priority));
  if (rt.lock_memory) add("mlockall: true");
  return mapping.empty() ? mapping : mapping + "}";
}

std::string yaml_list(const std::vector<std::string>& items) {
  std::string s = "[";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", \"" : "\"") + items[i] + "\"";
  return s + "]";
}

std::string duration_text(double seconds) {
  std::ostringstream d;
  d.precision(12);
  d << seconds;
  return d.str();
}

fs::path write_stack(const Options& o, const Setup& s, double sim_duration) {
  const fs::path vehicle_config = s.out / "vehicle.yaml";
  std::ofstream v(vehicle_config);
  v << "# Written by hov_latency: the vehicle waits for the probe instead of the monitor.\n"
       "vehicle_id: 1\nstartup_timeout: 30.0\nstartup_readers: 5\nstartup_components: [latency_probe]\n";
  const fs::path file = s.out / "stack.yaml";
  std::ofstream f(file);
  f << "# Written by hov_latency (" << o.rate << " Hz, transport " << o.transport << ", placement " << o.placement
    << ").\nname: latency\ndomain: " << o.domain << "\nmode: realtime\nvehicle_id: 1\nscenario: " << fs::absolute(o.scenario).string()
    << "\nlog_level: info\nstop_timeout: 5.0\nfinish_timeout: 30.0\n";
  if (s.hosts) {
    f << "hosts:\n";
    for (int k = 1; k <= 2; ++k) {
      f << "  host" << k << ": {netns: " << o.netns_prefix << k << ", address: 10.77." << o.subnet << "." << k << "}\n";
    }
  }
  f << "components:\n";
  for (const char* stage : kStages) {
    const std::string name = stage;
    std::vector<std::string> args = {"--participant-profile", s.profile, "--rate", std::to_string(o.rate)};
    // The probe runs with normal scheduling: it must not preempt the stack it measures.
    const std::string realtime = stack_mapping(realtime_of(o, s, name, name != "latency_probe"));
    f << "  - name: " << name << "\n";
    if (s.hosts) f << "    host: host" << host_of(name) << "\n";
    if (name == "latency_probe") {
      f << "    program: hov_latency_probe\n    finish: wait\n";
      args.insert(args.end(), {"--output", (s.out / "trace.csv").string(), "--components", (s.out / "components.csv").string(),
                               "--duration", duration_text(sim_duration)});
      if (o.state_only) args.push_back("--state-only");
    } else {
      f << "    program: hov_" << name << "\n";
      if (name == "vehicle") {
        f << "    config: " << vehicle_config.string() << "\n    ends_stack: true\n";
        args.insert(args.end(), {"--duration", duration_text(sim_duration)});
      } else {
        f << "    config: " << hov::data_file(fs::path("config") / (name + ".yaml")).string() << "\n";
      }
    }
    if (!realtime.empty()) f << "    realtime: " << realtime << "\n";
    f << "    args: " << yaml_list(args) << "\n";
  }
  if (!f) fail("cannot write " + file.string());
  return file;
}

/// argv run on the component's test host (ip netns exec) with --transport hosts, else as it is.
std::vector<std::string> in_host(const Options& o, const Setup& s, const std::string& component, std::vector<std::string> argv) {
  if (!s.hosts) return argv;
  std::vector<std::string> wrapped = {"ip", "netns", "exec", o.netns_prefix + std::to_string(host_of(component))};
  wrapped.insert(wrapped.end(), argv.begin(), argv.end());
  return wrapped;
}

/// A program of this project on the component's host, restricted to the host's address.
std::vector<std::string> on_host(const Options& o, const Setup& s, const std::string& component, std::vector<std::string> argv) {
  if (!s.hosts) return argv;
  std::vector<std::string> wrapped = in_host(o, s, component, std::move(argv));
  wrapped.insert(wrapped.end(), {"--interface", "10.77." + std::to_string(o.subnet) + "." + std::to_string(host_of(component))});
  return wrapped;
}

/// The baseline: pong, then ping for `count` pings after `warmup` ones. Returns the forward (one-way)
/// and back samples in us.
struct Baseline {
  std::vector<double> forward, back, round_trip, wake;  // us
  std::size_t lost = 0;                                 // pings not answered within their period
};

/// The baselines' measured seconds and pings (--baseline-duration, default min(duration, 30)).
double baseline_seconds(const Options& o) { return o.baseline_duration > 0.0 ? o.baseline_duration : std::min(o.duration, 30.0); }
Baseline run_baseline(const Options& o, const Setup& s) {
  const int count = std::max(1, static_cast<int>(std::lround(baseline_seconds(o) * o.rate)));
  const int warmup = static_cast<int>(std::lround(o.warmup * o.rate));
  const std::string domain = std::to_string(o.domain + 1);  // its own domain: no crosstalk with the stack
  auto command = [&](const std::string& role) {
    std::vector<std::string> argv = {(s.bin / "hov_pingpong").string(), role, "--domain", domain, "--participant-profile", s.profile,
                                     "--rate", std::to_string(o.rate), "--thrusters", std::to_string(s.thrusters)};
    const auto rt = realtime_flags(realtime_of(o, s, role, true));
    argv.insert(argv.end(), rt.begin(), rt.end());
    return on_host(o, s, role, argv);
  };
  const fs::path csv = s.out / "pingpong.csv";
  std::cout << "baseline: ping-pong of the state message, " << count << " pings at " << o.rate << " Hz after " << warmup
            << " warm-up pings..." << std::endl;
  const pid_t pong = spawn_guarded(command("pong"), (s.out / "pong.log").string());
  auto ping_argv = command("ping");
  ping_argv.insert(ping_argv.end(), {"--count", std::to_string(count), "--warmup",
                                     std::to_string(warmup), "--output", csv.string()});
  const int rc = run(ping_argv, (s.out / "ping.log").string());
  stop(pong);
  if (interrupted()) fail("interrupted", 130);
  if (rc != 0) fail("the baseline ping failed (exit " + std::to_string(rc) + "): see " + (s.out / "ping.log").string(), 2);
  Baseline b;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string seq, fwd, bck, rtt, wake;
    std::getline(fields, seq, ',');
    std::getline(fields, fwd, ',');
    std::getline(fields, bck, ',');
    std::getline(fields, rtt, ',');
    std::getline(fields, wake, ',');
    b.forward.push_back(1e-3 * std::stod(fwd));
    b.back.push_back(1e-3 * std::stod(bck));
    b.round_trip.push_back(1e-3 * std::stod(rtt));
    b.wake.push_back(1e-3 * std::stod(wake));
  }
  b.lost = static_cast<std::size_t>(count) > b.forward.size() ? static_cast<std::size_t>(count) - b.forward.size() : 0;
  return b;
}

/// The serialized size (CDR, with its encapsulation) of the baselines' message, a VehicleState
/// with `thrusters` thrusters: the payload ddsperf is given, so that both ping-pongs carry as much.
std::size_t state_message_bytes(int thrusters) {
  msg::VehicleState sample;
  sample.thrust_applied(std::vector<double>(static_cast<std::size_t>(thrusters), 0.0));
  sample.true_efficiency(std::vector<double>(static_cast<std::size_t>(thrusters), 1.0));
  msg::VehicleStatePubSubType type;
  return type.getSerializedSizeProvider(&sample)();
}

/// The raw-DDS baseline: Cyclone DDS's ddsperf ping-pong, another implementation on the same
/// machine in the same run. Pong and ping run where hov_pingpong's do (CPUs, test hosts, SCHED_FIFO
/// with --fifo), at --rate, with the same payload size, on the domain after hov_pingpong's, for
/// the warm-up, one second of discovery and the baseline's seconds (plus one); the baseline's
/// seconds after the warm-up and discovery are kept.
struct DdsperfRun {
  std::string not_run;  ///< why it did not run or failed; empty when it ran
  std::size_t payload_bytes = 0;
  trace::DdsperfResult result;
};
DdsperfRun run_ddsperf(const Options& o, const Setup& s) {
  DdsperfRun r;
  const std::string ddsperf = launch::find_executable("ddsperf", launch::path_directories()).string();
  if (ddsperf.empty()) {
    r.not_run = "ddsperf is not installed (Debian package cyclonedds-tools; tools/setup.sh installs it)";
    return r;
  }
  r.payload_bytes = state_message_bytes(s.thrusters);
  const double discovery_s = 1.0;
  // One second more than kept: ddsperf may exit before printing its last second.
  const int seconds = static_cast<int>(std::ceil(o.warmup + discovery_s + baseline_seconds(o))) + 1;
  const std::string domain = std::to_string(o.domain + 2);
  auto command = [&](const std::string& role, int duration, const std::vector<std::string>& mode) {
    std::vector<std::string> argv;
    if (auto it = s.cpu.find(role); it != s.cpu.end()) argv = {"taskset", "-c", std::to_string(it->second)};
    if (o.fifo > 0) argv.insert(argv.end(), {"chrt", "-f", std::to_string(o.fifo)});
    argv.insert(argv.end(), {ddsperf, "-i", domain, "-D", std::to_string(duration)});
    argv.insert(argv.end(), mode.begin(), mode.end());
    return in_host(o, s, role, argv);
  };
  std::cout << "raw DDS baseline: Cyclone DDS ddsperf ping-pong, " << r.payload_bytes << " B at " << o.rate << " Hz for "
            << seconds << " s..." << std::endl;
  const std::string ping_log = (s.out / "ddsperf_ping.log").string();
  const pid_t pong = spawn_guarded(command("pong", seconds + 5, {"pong"}), (s.out / "ddsperf_pong.log").string());
  const int rc = run(command("ping", seconds, {"ping", duration_text(o.rate) + "Hz", "size", std::to_string(r.payload_bytes)}),
                     ping_log);
  stop(pong);
  if (interrupted()) fail("interrupted", 130);
  std::ifstream in(ping_log);
  std::stringstream text;
  text << in.rdbuf();
  auto measured = trace::parse_ddsperf_ping(text.str(), o.warmup + discovery_s);
  const auto kept = static_cast<std::size_t>(std::ceil(baseline_seconds(o)));
  if (measured.size() > kept) measured.resize(kept);
  r.result = trace::summarise_ddsperf(std::move(measured));
  if (rc != 0 || r.result.pings == 0) {
    r.not_run = "ddsperf ping " + (rc != 0 ? "failed (exit " + std::to_string(rc) + ")" : std::string("measured no round trip")) +
                ": see " + ping_log;
    std::cerr << "hov_latency: warning: " << r.not_run << '\n';
  }
  return r;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

struct ComponentRow {
  std::string name, state;
  std::uint64_t deadline_misses = 0, overruns = 0, superseded = 0, rejected = 0;
  double step_time_max = 0.0;
  /// Writers matched with its control inputs, and those of them that deliver by data sharing.
  unsigned inputs_matched = 0, inputs_data_sharing = 0;
};

std::vector<ComponentRow> read_components(const fs::path& file) {
  std::vector<ComponentRow> rows;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream split(line);
    for (std::string x; std::getline(split, x, ',');) f.push_back(x);
    if (f.size() < 12) continue;
    ComponentRow r;
    r.name = f[0];
    r.state = f[1];
    r.rejected = std::stoull(f[4]);
    r.superseded = std::stoull(f[5]);
    r.deadline_misses = std::stoull(f[6]);
    r.overruns = std::stoull(f[7]);
    r.step_time_max = std::stod(f[9]);
    r.inputs_matched = static_cast<unsigned>(std::stoul(f[10]));
    r.inputs_data_sharing = static_cast<unsigned>(std::stoul(f[11]));
    rows.push_back(r);
  }
  return rows;
}

void write_histogram(const Setup& s, const std::vector<trace::Figure>& figures, const trace::Figure* baseline) {
  // Log-spaced bins, 20 per decade, from 1 us to 1 s: the e2e, the baseline and the hops.
  std::vector<const trace::Figure*> shown;
  for (const auto& f : figures) {
    if (f.kind == trace::FigureKind::end_to_end || f.kind == trace::FigureKind::hop) shown.push_back(&f);
  }
  if (baseline) shown.push_back(baseline);
  const fs::path data = s.out / "histogram.dat";
  std::ofstream d(data);
  d << "# bin_us";
  for (const auto* f : shown) d << " \"" << f->name << "\"";
  d << "\n";
  const int bins = 120;
  std::vector<std::vector<double>> counts(shown.size(), std::vector<double>(bins, 0.0));
  for (std::size_t i = 0; i < shown.size(); ++i) {
    for (double v : shown[i]->samples_us) {
      const int b = static_cast<int>(std::floor(20.0 * std::log10(std::max(v, 1.0))));
      counts[i][static_cast<std::size_t>(std::clamp(b, 0, bins - 1))] += 1.0 / static_cast<double>(shown[i]->samples_us.size());
    }
  }
  for (int b = 0; b < bins; ++b) {
    d << std::pow(10.0, (b + 0.5) / 20.0);
    for (std::size_t i = 0; i < shown.size(); ++i) d << ' ' << counts[i][static_cast<std::size_t>(b)];
    d << "\n";
  }
  d.close();
  double largest = 10.0;
  for (const auto* f : shown) largest = std::max(largest, f->summary.max);
  const fs::path script = s.out / "histogram.gp";
  std::ofstream g(script);
  g << "set terminal pngcairo size 1200,700 noenhanced\nset output '" << (s.out / "histogram.png").string() << "'\n"
    << "set title 'Latency histograms (" << s.out.filename().string() << ")'\nset logscale xy\nset xrange [5:"
    << 1.5 * largest << "]\nset yrange [1e-5:1]\nset format y '%.0e'\n"
    << "set xlabel 'latency (us), 20 bins per decade'\nset ylabel 'share of samples (log: the tails show)'\n"
    << "set key outside right\n"
    << "set grid\nplot ";
  for (std::size_t i = 0; i < shown.size(); ++i) {
    g << (i ? ", " : "") << "'" << data.string() << "' using 1:" << i + 2 << " with steps lw "
      << (shown[i]->kind == trace::FigureKind::end_to_end || shown[i] == baseline ? 3 : 1) << " title '" << shown[i]->name << "'";
  }
  g << "\n";
  g.close();
  const int rc = run({"gnuplot", script.string()}, (s.out / "gnuplot.log").string());
  if (rc != 0) {
    std::cerr << "hov_latency: gnuplot failed (exit " << rc << ", see " << (s.out / "gnuplot.log").string()
              << "; tools/setup.sh installs gnuplot-nox): no histogram.png\n";
  }
}

/// The command line into `o`: -1 to go on, else the exit code (--help: 0, a bad option: its code).
int parse_options(int argc, char** argv, Options& o) {
  CLI::App app("Latency harness: runs the stack in real time with a ping-pong baseline and reports, from the "
               "message headers' trace, end-to-end, per-hop, compute, wait and jitter percentiles.",
               "hov_latency");
  app.add_option("--rate", o.rate, "Loop rate of the stack (Hz); the simulation steps the scenario's T per period")
      ->check(CLI::Range(0.1, 10000.0));
  app.add_option("--duration", o.duration, "Measured time (s, wall clock), after the warm-up")->check(CLI::Range(0.1, 86400.0));
  app.add_option("--warmup", o.warmup, "Time discarded at the start (s)")->check(CLI::Range(0.0, 3600.0));
  app.add_option("--transport", o.transport, "shm (shared memory, one host), udp (UDPv4 on loopback), hosts (UDPv4 "
                                             "between two test hosts; root)")
      ->check(CLI::IsMember({"shm", "udp", "hosts"}));
  app.add_option("--placement", o.placement,
                 "free (no pinning), split (vehicle, observer, reference and the probe on CPU 0; kinematics, dynamics, "
                 "allocator on CPU 1), one-core (the stack on CPU 0), or NAME=CPU,...");
  app.add_option("--fifo", o.fifo, "SCHED_FIFO priority of the stack and the baseline (the probe stays normal)")
      ->check(CLI::Range(1, 98));
  app.add_flag("--mlockall", o.mlockall, "Lock every process's memory");
  app.add_flag("--state-only", o.state_only,
               "The probe reads hov/state only: end-to-end and the vehicle's figures, without the probe's load on "
               "the other topics (no hops)");
  app.add_flag("--load", o.load, "Load both CPUs with stress-ng --cpu 2 during the run");
  app.add_option("--scenario", o.scenario, "Scenario (default scenarios/f_qp_mpc_exact.yaml of the data directory, "
                                           "share/hov_ftc: exact QP-MPC, exact allocation)");
  app.add_option("--baseline", o.baseline, "on: ping-pong first; off; only: no stack")->check(CLI::IsMember({"on", "off", "only"}));
  app.add_option("--baseline-duration", o.baseline_duration, "Baseline pings (s at --rate; default min(duration, 30))")
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--deadline-periods", o.deadline_periods,
                 "The nodes' deadline in periods, as deploy/config/*.yaml set it (2.5): the threshold of the gaps counted")
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--out", o.out, "Output directory (default latency-<transport>-<rate>hz-<time>)");
  app.add_option("--data-sharing", o.data_sharing, "--transport shm: on, the control topics by Fast DDS data sharing "
                 "(hov_participant_shm); off, by the shared-memory transport (hov_participant_shm_transport)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--ddsperf", o.ddsperf, "on: also Cyclone DDS's ddsperf ping-pong, the raw-DDS baseline (with "
                                         "--baseline on or only); off")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--domain", o.domain, "DDS domain of the stack (hov_pingpong uses the next one, ddsperf the one after)")
      ->check(CLI::Range(0, 230));
  app.add_option("--subnet", o.subnet, "--transport hosts: test hosts on 10.77.SUBNET.0/24")->check(CLI::Range(0, 255));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return -1;
}

/// The run's paths and placement; the output directory made.
Setup make_setup(Options& o) {
  Setup s;
  s.bin = fs::canonical("/proc/self/exe").parent_path();
  if (o.scenario.empty()) o.scenario = hov::data_file("scenarios/f_qp_mpc_exact.yaml").string();
  if (o.out.empty()) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
    std::ostringstream name;
    name << "latency-" << o.transport << "-" << o.rate << "hz-" << stamp;
    o.out = name.str();
  }
  s.out = fs::absolute(o.out);
  fs::create_directories(s.out);
  s.cpu = parse_placement(o.placement);
  s.hosts = o.transport == "hosts";
  s.profile = o.transport != "shm" ? "hov_participant" : o.data_sharing == "on" ? "hov_participant_shm" : "hov_participant_shm_transport";
  return s;
}

/// --transport hosts: the two test hosts (removed by clean_up()); --load: stress-ng on both CPUs.
void prepare_machine(const Options& o, const Setup& s) {
  if (s.hosts && geteuid() != 0) fail("--transport hosts makes network namespaces: run as root");
  const std::string netns_script = hov::data_file("netns/test_hosts.sh").string();
  const std::string hosts_log = (s.out / "hosts.log").string();
  if (s.hosts) {
    g_cleanups.push_back([netns_script, prefix = o.netns_prefix, hosts_log] {
      run({"bash", netns_script, "down", prefix}, hosts_log);
    });
    if (run({"bash", netns_script, "up", "2", o.netns_prefix, "10.77." + std::to_string(o.subnet)}, hosts_log) != 0) {
      fail("cannot make the test hosts: see " + hosts_log, 2);
    }
  }
  if (o.load) {
    const pid_t load = spawn_guarded({"stress-ng", "--cpu", "2", "--timeout", "0", "--quiet"}, (s.out / "stress-ng.log").string());
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (wait_for(load, std::chrono::milliseconds(0)) >= 0) fail("stress-ng did not start (tools/setup.sh installs it)", 2);
  }
}

/// The ping-pong baseline's figures (one-way first: the reference of every hop's ratio).
struct BaselineResult {
  std::vector<trace::Figure> figures;
  LatencySummary round_trip;  ///< hov_pingpong's round trip (us)
  std::size_t lost = 0;
  DdsperfRun ddsperf;  ///< not run with --ddsperf off
  bool ddsperf_ran() const { return ddsperf.not_run.empty() && ddsperf.result.pings > 0; }
};
BaselineResult measure_baseline(const Options& o, const Setup& s) {
  BaselineResult result;
  if (o.ddsperf == "on") {
    result.ddsperf = run_ddsperf(o, s);
  } else {
    result.ddsperf.not_run = "--ddsperf off";
  }
  Baseline b = run_baseline(o, s);
  result.lost = b.lost;
  result.round_trip = trace::make_figure(trace::FigureKind::hop, "ping-pong round trip", std::move(b.round_trip)).summary;
  result.figures.push_back(trace::make_figure(trace::FigureKind::hop, "ping-pong one-way", std::move(b.forward)));
  result.figures.push_back(trace::make_figure(trace::FigureKind::hop, "ping-pong reply", std::move(b.back)));
  result.figures.push_back(trace::make_figure(trace::FigureKind::wait, "ping-pong pong", std::move(b.wake)));
  return result;
}

/// The stack's run (hov_launch on the generated stack file) and what its trace says.
struct StackResult {
  std::vector<trace::Figure> figures;
  std::map<std::string, double> cpu_share;
  std::vector<ComponentRow> components;
  std::uint64_t states = 0, commands_back = 0;
  std::size_t gaps = 0;
};

/// Runs the stack to its end (progress every 10 s, CPU shares sampled after the warm-up) and
/// analyses its trace.
StackResult measure_stack(const Options& o, const Setup& s, const sim::Scenario& scenario) {
  StackResult result;
  const double steps = std::ceil((o.warmup + o.duration) * o.rate);
  const double sim_duration = steps * scenario.control_period;
  const fs::path stack = write_stack(o, s, sim_duration);
  std::cout << "stack: " << o.rate << " Hz, " << o.transport << ", placement " << o.placement
            << (o.fifo ? ", SCHED_FIFO " + std::to_string(o.fifo) : "") << (o.load ? ", both CPUs loaded" : "") << ", "
            << steps << " steps (" << o.warmup << " s warm-up)..." << std::endl;
  const pid_t launch = spawn_guarded({(s.bin / "hov_launch").string(), stack.string()}, (s.out / "launch.log").string());
  CpuUsage cpu(o.domain);
  const auto start = std::chrono::steady_clock::now();
  const auto limit = start + std::chrono::duration<double>(o.warmup + o.duration + 120.0);
  int rc = -1, last_report = -1;
  while ((rc = wait_for(launch, std::chrono::milliseconds(500))) < 0) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > o.warmup + 2.0) cpu.sample();  // after the start-up and the warm-up
    if (static_cast<int>(elapsed / 10.0) != last_report) {
      last_report = static_cast<int>(elapsed / 10.0);
      std::cout << "  " << static_cast<int>(elapsed) << " s of about " << static_cast<int>(o.warmup + o.duration + 5.0)
                << " s" << std::endl;
    }
    if (interrupted()) {
      stop(launch, std::chrono::milliseconds(15000));
      fail("interrupted", 130);
    }
    if (std::chrono::steady_clock::now() > limit) {
      stop(launch, std::chrono::milliseconds(15000));
      fail("the stack did not finish in time: see " + (s.out / "launch.log").string(), 2);
    }
  }
  result.cpu_share = cpu.shares();
  if (rc != 0) {
    fail("the stack failed (hov_launch exit " + std::to_string(rc) + "): see " + (s.out / "launch.log").string(), 2);
  }
  std::vector<trace::TraceRecord> records;
  try {
    records = trace::read_trace_csv((s.out / "trace.csv").string());
  } catch (const std::exception& e) {
    fail(e.what(), 2);
  }
  trace::AnalysisOptions analysis;
  analysis.warmup_steps = static_cast<std::uint64_t>(std::llround(o.warmup * o.rate));
  analysis.loop_period = 1.0 / o.rate;
  result.figures = trace::analyse(records, analysis);
  std::set<std::uint64_t> state_seqs;
  for (const auto& r : records) {
    if (r.topic == trace::Topic::state && r.sequence >= analysis.warmup_steps) state_seqs.insert(r.sequence);
  }
  result.states = state_seqs.size();
  for (const auto& f : result.figures) {
    if (f.kind == trace::FigureKind::end_to_end) result.commands_back = f.samples_us.size();
  }
  result.gaps = trace::deadline_gaps(records, analysis, o.deadline_periods / o.rate);
  result.components = read_components(s.out / "components.csv");
  return result;
}

/// The table on stdout: every figure (with its ratio to the baseline's one-way p50), the steps
/// measured, and each component's counters and CPU share.
void print_report(const Options& o, const Setup& s, const BaselineResult& baseline, const StackResult& stack) {
  const trace::Figure* one_way = baseline.figures.empty() ? nullptr : &baseline.figures.front();
  const double ddsperf_one_way = baseline.ddsperf_ran() ? baseline.ddsperf.result.one_way_p50_us() : 0.0;
  if (!baseline.figures.empty()) {
    const auto& d = baseline.ddsperf;
    if (baseline.ddsperf_ran()) {
      std::printf("\nraw DDS (Cyclone DDS ddsperf ping-pong, %zu B at %g Hz, %zu pings in %zu s): round trip p50 %.1f, "
                  "p90 %.1f, p99 %.1f, max %.1f us (medians of its per-second figures); one-way p50 %.1f us\n",
                  d.payload_bytes, o.rate, d.result.pings, d.result.seconds.size(), d.result.rtt_p50_us, d.result.rtt_p90_us,
                  d.result.rtt_p99_us, d.result.rtt_max_us, ddsperf_one_way);
      std::printf("hov_pingpong round trip p50 %.1f us = %.2f x ddsperf's\n", baseline.round_trip.p50,
                  baseline.round_trip.p50 / d.result.rtt_p50_us);
    } else {
      std::printf("\nraw DDS baseline not measured: %s\n", d.not_run.c_str());
    }
  }
  std::printf("\n%-34s %8s %9s %9s %9s %9s %9s  %s%s\n", "figure (us)", "n", "p50", "p90", "p99", "p99.9", "max",
              one_way ? "p50 / ping-pong one-way p50" : "", ddsperf_one_way > 0.0 ? "  p50 / ddsperf one-way p50" : "");
  auto row = [&](const trace::Figure& f) {
    std::string label = std::string(trace::to_string(f.kind)) + " " + f.name;
    if (f.kind == trace::FigureKind::end_to_end) label = "end-to-end";
    std::printf("%-34s %8zu %9.1f %9.1f %9.1f %9.1f %9.1f", label.c_str(), f.summary.count, f.summary.p50, f.summary.p90,
                f.summary.p99, f.summary.p999, f.summary.max);
    const bool compared = f.kind == trace::FigureKind::hop || f.kind == trace::FigureKind::end_to_end;
    if (one_way && compared && one_way->summary.p50 > 0.0) {
      std::printf("  %27.2f", f.summary.p50 / one_way->summary.p50);
    }
    if (ddsperf_one_way > 0.0 && compared) std::printf("  %26.2f", f.summary.p50 / ddsperf_one_way);
    std::printf("\n");
  };
  for (const auto& f : baseline.figures) row(f);
  if (!baseline.figures.empty()) std::printf("(baseline: %zu pings not answered within their period, left out)\n", baseline.lost);
  for (const auto& f : stack.figures) row(f);
  if (o.baseline == "only") return;
  const auto expected = static_cast<unsigned long long>(std::llround(o.duration * o.rate));
  std::printf("\nsteps measured: %llu states of %llu, %llu thruster commands back at the vehicle; gaps over the "
              "deadline (%.1f periods) in the stages' outputs: %zu\n",
              static_cast<unsigned long long>(stack.states), expected, static_cast<unsigned long long>(stack.commands_back),
              o.deadline_periods, stack.gaps);
  if (stack.states + stack.states / 20 < expected) {
    std::printf("warning: fewer states than the run had: see %s (the probe reports dropped records)\n",
                (s.out / "launch.log").c_str());
  }
  std::printf("%-14s %10s %10s %10s %14s %10s %14s\n", "component", "deadline", "overruns", "superseded", "step max (us)", "CPU %",
              "data sharing");
  for (const auto& c : stack.components) {
    const auto share = stack.cpu_share.find(c.name);
    const std::string sharing = std::to_string(c.inputs_data_sharing) + " of " + std::to_string(c.inputs_matched);
    std::printf("%-14s %10llu %10llu %10llu %14.1f %10.1f %14s\n", c.name.c_str(),
                static_cast<unsigned long long>(c.deadline_misses), static_cast<unsigned long long>(c.overruns),
                static_cast<unsigned long long>(c.superseded), 1e6 * c.step_time_max,
                share == stack.cpu_share.end() ? 0.0 : 100.0 * share->second, sharing.c_str());
  }
  std::printf("(deadline misses: each component's count in its last status before the vehicle's final one; data "
              "sharing: of the writers matched with its control inputs, those that deliver by data sharing)\n");
}

/// samples.csv: every sample of every figure (kind, figure, value in us).
void write_samples(const Setup& s, const BaselineResult& baseline, const StackResult& stack) {
  std::ofstream csv(s.out / "samples.csv");
  csv << "kind,figure,value_us\n";
  for (const auto* list : {&baseline.figures, &stack.figures}) {
    for (const auto& f : *list) {
      for (double v : f.samples_us) csv << trace::to_string(f.kind) << ",\"" << f.name << "\"," << v << "\n";
    }
  }
}

/// summary.json: the options, the counts, every figure's percentiles and each component's counters.
void write_summary(const Options& o, const Setup& s, const BaselineResult& baseline, const StackResult& stack) {
  const trace::Figure* one_way = baseline.figures.empty() ? nullptr : &baseline.figures.front();
  std::ofstream j(s.out / "summary.json");
  j << "{\n  \"rate_hz\": " << o.rate << ",\n  \"duration_s\": " << o.duration << ",\n  \"warmup_s\": " << o.warmup
    << ",\n  \"transport\": \"" << o.transport << "\",\n  \"participant_profile\": \"" << s.profile << "\",\n  \"placement\": \"" << json_escape(o.placement)
    << "\",\n  \"fifo\": " << o.fifo << ",\n  \"mlockall\": " << (o.mlockall ? "true" : "false")
    << ",\n  \"load\": " << (o.load ? "true" : "false") << ",\n  \"scenario\": \"" << json_escape(o.scenario)
    << "\",\n  \"states\": " << stack.states << ",\n  \"commands_back\": " << stack.commands_back
    << ",\n  \"deadline_gaps\": " << stack.gaps << ",\n  \"baseline_lost\": " << baseline.lost
    << ",\n  \"pingpong_round_trip_p50_us\": " << baseline.round_trip.p50;
  const double ddsperf_one_way = baseline.ddsperf_ran() ? baseline.ddsperf.result.one_way_p50_us() : 0.0;
  if (baseline.ddsperf_ran()) {
    const auto& d = baseline.ddsperf;
    j << ",\n  \"ddsperf\": {\"payload_bytes\": " << d.payload_bytes << ", \"pings\": " << d.result.pings
      << ", \"seconds\": " << d.result.seconds.size() << ", \"round_trip_p50_us\": " << d.result.rtt_p50_us
      << ", \"round_trip_p90_us\": " << d.result.rtt_p90_us << ", \"round_trip_p99_us\": " << d.result.rtt_p99_us
      << ", \"round_trip_max_us\": " << d.result.rtt_max_us << ", \"one_way_p50_us\": " << ddsperf_one_way
      << ", \"pingpong_round_trip_over_ddsperf\": " << baseline.round_trip.p50 / d.result.rtt_p50_us << "}";
  } else {
    j << ",\n  \"ddsperf\": null,\n  \"ddsperf_not_run\": \"" << json_escape(baseline.ddsperf.not_run) << "\"";
  }
  j << ",\n  \"figures\": [";
  bool first = true;
  for (const auto* list : {&baseline.figures, &stack.figures}) {
    for (const auto& f : *list) {
      j << (first ? "\n" : ",\n") << "    {\"kind\": \"" << trace::to_string(f.kind) << "\", \"name\": \"" << json_escape(f.name)
        << "\", \"count\": " << f.summary.count << ", \"p50_us\": " << f.summary.p50 << ", \"p90_us\": " << f.summary.p90
        << ", \"p99_us\": " << f.summary.p99 << ", \"p999_us\": " << f.summary.p999 << ", \"max_us\": " << f.summary.max
        << ", \"mean_us\": " << f.summary.mean;
      const bool compared = f.kind == trace::FigureKind::hop || f.kind == trace::FigureKind::end_to_end;
      if (one_way && compared && &f != one_way && one_way->summary.p50 > 0.0) {
        j << ", \"p50_over_baseline\": " << f.summary.p50 / one_way->summary.p50;
      }
      if (ddsperf_one_way > 0.0 && compared) j << ", \"p50_over_ddsperf_one_way\": " << f.summary.p50 / ddsperf_one_way;
      j << "}";
      first = false;
    }
  }
  j << "\n  ],\n  \"components\": [";
  for (std::size_t i = 0; i < stack.components.size(); ++i) {
    const auto& c = stack.components[i];
    const auto share = stack.cpu_share.find(c.name);
    j << (i ? ",\n" : "\n") << "    {\"name\": \"" << c.name << "\", \"deadline_misses\": " << c.deadline_misses
      << ", \"overruns\": " << c.overruns << ", \"superseded\": " << c.superseded << ", \"step_time_max_s\": " << c.step_time_max
      << ", \"cpu_share\": " << (share == stack.cpu_share.end() ? 0.0 : share->second)
      << ", \"inputs_matched\": " << c.inputs_matched << ", \"inputs_data_sharing\": " << c.inputs_data_sharing << "}";
  }
  j << "\n  ]\n}\n";
}

}  // namespace

int run_main(int argc, char** argv) {
  Options o;
  if (const int rc = parse_options(argc, argv, o); rc >= 0) return rc;
  Setup setup = make_setup(o);
  sim::Scenario scenario;
  try {
    scenario = sim::Scenario::load(o.scenario);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  setup.thrusters = scenario.thrusters.size();
  const Setup& s = setup;
  install_interrupt_handler();
  prepare_machine(o, s);
  const BaselineResult baseline = o.baseline != "off" ? measure_baseline(o, s) : BaselineResult{};
  const StackResult stack = o.baseline != "only" ? measure_stack(o, s, scenario) : StackResult{};
  clean_up();

  print_report(o, s, baseline, stack);
  write_samples(s, baseline, stack);
  write_summary(o, s, baseline, stack);
  write_histogram(s, stack.figures, baseline.figures.empty() ? nullptr : &baseline.figures.front());
  std::string written;
  for (const char* name : {"summary.json", "samples.csv", "histogram.png", "pingpong.csv", "ddsperf_ping.log", "trace.csv",
                           "components.csv", "stack.yaml"}) {
    if (fs::exists(s.out / name)) written += std::string(written.empty() ? "" : ",") + name;
  }
  std::printf("\nwritten: %s/{%s,*.log}\n", s.out.c_str(), written.c_str());
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run_main(argc, argv);
  } catch (const std::exception& e) {
    fail(e.what(), 2);  // stops what was started
  }
}
