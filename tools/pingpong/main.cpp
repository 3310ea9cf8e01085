// hov_pingpong: the middleware's own limit on this machine, the latency tool's baseline
// (tools/latency). Two processes exchange the stack's largest per-period control message, a
// VehicleState with the scenario's thrusters, with the control topics' QoS and through the very
// path the nodes use (mw::Writer; mw::Reader's listener, mailbox and wake-up of the waiting thread):
//
//   hov_pingpong pong --rate HZ [--answer-in thread|listener] [network options] [--cpu N] [--fifo P] [--mlockall]
//   hov_pingpong ping --rate HZ --count N [--warmup N] --output FILE [network options] [--cpu N] ...
//
// Topics (QoS profiles control_writer / control_reader, deadline 2.5 periods):
//   ping writes bench/ping, one per period (header.source_sequence = k)   reads bench/pong
//   pong reads bench/ping, and writes bench/pong at once: the reply's header.inputs[0] is the ping's
//        trace stamp (publish time, and when pong's listener received it)
// Output of ping (--output, CSV, one line per ping answered after the warm-up), all in ns:
//   sequence,forward_ns,back_ns,round_trip_ns,pong_wake_ns
// forward = ping written -> pong's listener has it (the one-way latency of a hop, same clock),
// back = pong written -> ping's listener has it, round trip = ping written -> ping has the reply,
// pong wake = pong's listener has it -> pong's thread runs (the nodes' "wait" without a join).
// --answer-in listener: the pong answers on Fast DDS's delivery thread (mw::ReaderOptions::deliver),
// as ddsperf's pong does, instead of waking its own thread: the cost of that wake-up (issue 19).
// The pong exits when the ping says so (sequence ~0) or on SIGINT/SIGTERM.
#include <CLI/CLI.hpp>

#include <spdlog/sinks/stdout_color_sinks.h>

#include <fstream>
#include <thread>

#include "hov_msgsPubSubTypes.h"
#include "middleware/dds.hpp"
#include "middleware/node.hpp"
#include "middleware/node_app.hpp"
#include "middleware/participant_cli.hpp"

namespace {

using namespace hov;
using Clock = std::chrono::steady_clock;
constexpr std::uint64_t kEnd = ~std::uint64_t{0};  // the ping's last message: the pong exits

/// The message of the stack's state topic: a VehicleState with `thrusters` thrusters.
void fill(msg::VehicleState& s, int thrusters) {
  s.thrust_applied(std::vector<double>(static_cast<std::size_t>(thrusters), 0.0));
  s.true_efficiency(std::vector<double>(static_cast<std::size_t>(thrusters), 1.0));
}

struct Options {
  mw::ParticipantOptions participant;
  mw::RealtimeOptions realtime;
  double rate = 100.0;
  int count = 1000, warmup = 100, thrusters = 8;
  bool answer_in_listener = false;
  double match_timeout = 20.0;
  std::string output;
};

/// How a reader's samples arrive: by data sharing (from how many of its matched writers) or the transport.
template <class Reader>
std::string delivery(const Reader& reader) {
  if (reader.data_sharing_writers() == 0) return "by the transport (data sharing off)";
  return "by data sharing (" + std::to_string(reader.data_sharing_writers()) + " of " + std::to_string(reader.matched()) +
         " matched writers)";
}

bool wait_matched(const std::function<bool()>& matched, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!matched() && Clock::now() < until && !mw::stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return matched();
}

int run_pong(const Options& o) {
  mw::Participant participant(o.participant);
  mw::raise_control_thread(o.realtime);
  const double deadline = 2.5 / o.rate;
  mw::Writer<msg::VehicleStatePubSubType> pong_out(participant, "bench/pong", "control_writer", deadline);
  msg::VehicleState pong;
  fill(pong, o.thrusters);
  std::atomic<std::uint64_t> answered{0};
  std::atomic<bool> ended{false};
  // The reply to `ping`, received by the listener at `received_ns` (wall clock).
  auto answer = [&](const msg::VehicleState& ping, std::int64_t received_ns) {
    msg::InputStamp& stamp = pong.header().inputs()[0];
    stamp.topic(msg::TRACE_STATE);
    stamp.source_sequence(ping.header().source_sequence());
    stamp.publish_time_ns(ping.header().publish_time_ns());
    stamp.received_ns(received_ns);
    pong.header().source_sequence(ping.header().source_sequence());
    pong.header().step_start_ns(mw::wall_time_ns());
    pong_out.write(pong);
    ++answered;
  };
  mw::ReaderOptions<msg::VehicleState> in;
  in.profile = "control_reader";
  in.deadline_seconds = deadline;
  if (o.answer_in_listener) {
    // On Fast DDS's delivery thread, as ddsperf's pong answers: no wake-up of this thread.
    in.deliver = [&](const msg::VehicleState& ping, const mw::SampleOrigin&) {
      if (ping.header().source_sequence() == kEnd) {
        ended = true;
      } else if (!ended) {
        answer(ping, mw::wall_time_ns());
      }
    };
  }
  mw::Reader<msg::VehicleStatePubSubType> ping_in(participant, "bench/ping", std::move(in));
  bool said = false;
  msg::VehicleState ping;
  while (!mw::stop_requested() && !ended) {
    if (o.answer_in_listener) {
      std::this_thread::sleep_for(mw::kStopCheck);
    } else {
      std::int64_t received_ns = 0;
      if (!ping_in.wait_take_until(ping, Clock::now() + mw::kStopCheck, &received_ns)) continue;
      if (ping.header().source_sequence() == kEnd) break;
      answer(ping, received_ns);
    }
    if (!said && answered > 0) {
      spdlog::info("bench/ping arrives {}; answered on the {}", delivery(ping_in),
                   o.answer_in_listener ? "listener thread" : "pong's own thread");
      said = true;
    }
  }
  spdlog::info("{} pings answered", answered.load());
  return 0;
}

int run_ping(const Options& o) {
  std::ofstream out(o.output);
  if (!out) {
    spdlog::error("cannot write {}", o.output);
    return 1;
  }
  mw::Participant participant(o.participant);
  mw::raise_control_thread(o.realtime);
  const double period = 1.0 / o.rate;
  const double deadline = 2.5 * period;
  mw::Writer<msg::VehicleStatePubSubType> ping_out(participant, "bench/ping", "control_writer", deadline);
  mw::Reader<msg::VehicleStatePubSubType> pong_in(participant, "bench/pong", mw::mailbox("control_reader", deadline));
  if (!wait_matched([&] { return ping_out.matched() > 0 && pong_in.matched() > 0; }, o.match_timeout)) {
    spdlog::error("no pong matched within {} s (is hov_pingpong pong running with the same --domain, --rate and transport?)",
                  o.match_timeout);
    return 3;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the remaining endpoint handshakes
  spdlog::info("bench/pong arrives {}", delivery(pong_in));
  msg::VehicleState ping, pong;
  fill(ping, o.thrusters);
  out << "sequence,forward_ns,back_ns,round_trip_ns,pong_wake_ns\n";
  mw::PeriodicClock clock(period);
  int lost = 0, written = 0;
  const int total = o.warmup + o.count;
  for (int k = 0; k < total && !mw::stop_requested(); ++k) {
    ping.header().source_sequence(static_cast<std::uint64_t>(k));
    ping_out.write(ping);
    std::int64_t received_ns = 0;
    bool answered = false;
    // The reply of this ping, or give up at the next period boundary.
    while (pong_in.wait_take_until(pong, clock.next(), &received_ns)) {
      if (pong.header().source_sequence() == static_cast<std::uint64_t>(k)) {
        answered = true;
        break;
      }
    }
    if (!answered) {
      ++lost;
    } else if (k >= o.warmup) {
      const msg::InputStamp& stamp = pong.header().inputs()[0];
      out << k << ',' << stamp.received_ns() - stamp.publish_time_ns() << ','
          << received_ns - pong.header().publish_time_ns() << ',' << received_ns - stamp.publish_time_ns() << ','
          << pong.header().step_start_ns() - stamp.received_ns() << '\n';
      ++written;
    }
    clock.wait_next();
  }
  ping.header().source_sequence(kEnd);
  ping_out.write(ping);
  out.close();
  spdlog::info("{} pings answered after the warm-up, {} lost, {} period boundaries skipped (overruns)", written, lost,
               clock.skipped());
  if (!out) {
    spdlog::error("cannot write {}", o.output);
    return 1;
  }
  return written > 0 ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Fast DDS ping-pong with the control topics' message, QoS and reader path: the latency baseline.",
               "hov_pingpong");
  app.require_subcommand(1);
  Options o;
  int domain = 0;
  std::string log_level = "info";
  auto common = [&](CLI::App* sub) {
    sub->add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
    // Both sides derive the deadline QoS from it: an offered deadline longer than the requested one
    // would not match.
    sub->add_option("--rate", o.rate, "Pings per second (the same for ping and pong)")->check(CLI::Range(0.1, 100000.0));
    mw::add_participant_options(*sub, o.participant);
    sub->add_option("--thrusters", o.thrusters, "Thrusters in the message (its size)")->check(CLI::Range(1, 16));
    sub->add_option("--cpu", o.realtime.cpu, "Pin the process to this CPU")->check(CLI::Range(0, 1023));
    sub->add_option("--fifo", o.realtime.fifo_priority, "SCHED_FIFO priority 1-99")->check(CLI::Range(1, 99));
    sub->add_flag("--mlockall", o.realtime.lock_memory, "Lock the process's memory");
    sub->add_option("--log-level", log_level, "trace, debug, info, warn, error")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  };
  CLI::App* pong = app.add_subcommand("pong", "Answer every ping at once");
  common(pong);
  std::string answer_in = "thread";
  pong->add_option("--answer-in", answer_in, "thread: pong's own thread takes each ping from the mailbox and answers (as "
                                             "the nodes do); listener: Fast DDS's delivery thread answers (no wake-up)")
      ->check(CLI::IsMember({"thread", "listener"}));
  CLI::App* ping = app.add_subcommand("ping", "Send pings on a periodic clock and write the latencies");
  common(ping);
  ping->add_option("--count", o.count, "Pings measured (after the warm-up)")->check(CLI::Range(1, 100000000));
  ping->add_option("--warmup", o.warmup, "Pings sent first and not measured")->check(CLI::Range(0, 100000000));
  ping->add_option("--match-timeout", o.match_timeout, "Seconds to wait for the pong")->check(CLI::Range(0.1, 3600.0));
  ping->add_option("--output", o.output, "CSV of the measured pings")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.answer_in_listener = answer_in == "listener";
  const std::string name = pong->parsed() ? "pong" : "ping";
  spdlog::set_default_logger(spdlog::stderr_color_mt(name));
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [" + name + "] [%l] %v");
  o.participant.domain = domain;
  mw::install_stop_handlers();
  mw::apply_realtime(o.realtime);
  try {
    return pong->parsed() ? run_pong(o) : run_ping(o);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
