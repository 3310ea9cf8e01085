#pragma once
// Runs the selected components of a stack as child processes and supervises them until the run
// is over (the rules are in deploy/stacks/README.md). One thread: poll() on a signalfd
// (SIGCHLD, SIGINT, SIGTERM, SIGHUP), on the stdout and stderr pipes of every child and on the
// keep-alive socket of every child with a `watchdog:` (sd_notify(3) datagrams, in a directory of
// its own made at start and removed at the end).
#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stack.hpp"

namespace hov::launch {

/// Where the relayed lines go: stdout lines unchanged to stdout, stderr lines and the launcher's
/// own events prefixed "name | " to stderr, everything prefixed to the log file (when open).
class Output {
 public:
  Output(std::size_t width, int log_fd) : width_(width), log_fd_(log_fd) {}
  std::string prefix(std::string_view name) const;
  /// One launcher event line ("launch | ...").
  void event(const std::string& message) const;
  /// Complete lines from a child, already split; written with one write() per destination.
  void lines(std::string_view name, bool from_stderr, const std::vector<std::string_view>& lines) const;

 private:
  std::size_t width_;
  int log_fd_;
};

class Supervisor {
 public:
  /// Blocks SIGCHLD, SIGINT, SIGTERM and SIGHUP and opens the signalfd: call once, before run().
  static int install_signal_handling();

  Supervisor(const Stack& stack, int log_fd, int signal_fd);
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;
  ~Supervisor();

  /// Starts the components and supervises them; returns the launcher's exit status
  /// (0 normal end, 2 unrecovered failure, 128 + signal when stopped by a signal).
  int run();

 private:
  using Clock = std::chrono::steady_clock;
  enum class Phase { running, finishing, stopping, killing };

  struct Stream {
    int fd = -1;
    std::string partial;
  };
  struct Child {
    const ComponentSpec* spec = nullptr;
    pid_t pid = -1;        ///< > 0 until the process is reaped
    bool alive = false;    ///< started, exit not reported yet
    bool reaped = false;
    int status = 0;
    Clock::time_point reaped_at{};
    Stream out, err;
    int restarts = 0;
    bool ever_started = false;
    std::optional<Clock::time_point> restart_at;
    bool restart_after_failure = false;
    bool term_sent = false, kill_sent = false;
    bool failed = false;
    bool finish_timed_out = false;
    std::string outcome = "not started";
    // `watchdog:` (ComponentSpec::watchdog > 0)
    int notify_fd = -1;       ///< its keep-alive socket (NOTIFY_SOCKET), bound for the whole run
    std::string notify_path;  ///< the socket's path
    bool ready = false;       ///< READY=1 received from this start
    std::optional<Clock::time_point> watchdog_due;  ///< the next keep-alive is due by then
    std::optional<Clock::time_point> watchdog_kill_at;  ///< expired: SIGKILL then, if still alive
    bool watchdog_expired = false;  ///< this start ended by the watchdog: a failure
  };

  bool start(Child& c);
  /// Binds c's keep-alive socket (once, in watch_dir_). Returns an error text, empty on success.
  std::string open_notify_socket(Child& c);
  /// Reads c's keep-alive datagrams: READY=1 arms the watchdog, WATCHDOG=1 re-arms it.
  void read_notify(Child& c);
  /// The environment of c's process: the launcher's, without NOTIFY_SOCKET, WATCHDOG_USEC and
  /// WATCHDOG_PID, plus c's own NOTIFY_SOCKET and WATCHDOG_USEC when it has a watchdog.
  std::vector<std::string> child_environment(const Child& c) const;
  void watchdog_expired(Child& c, Clock::time_point now);
  void reap();
  static bool as_stderr(const Child& c, bool from_stderr);
  void read_stream(Child& c, Stream& s, bool from_stderr);
  void close_stream(Child& c, Stream& s, bool from_stderr);
  void report(Child& c);
  void on_exit(Child& c);
  void on_signal(int signal);
  void check_all_exited();
  void run_over(const std::string& reason, bool normal);
  void cancel_restarts();
  void begin_stop();
  void kill_all(const std::string& reason);
  void send(Child& c, int signal);
  void handle_deadlines();
  void kill_remaining_descendants();
  std::optional<Clock::time_point> next_deadline() const;
  bool any_alive() const;
  std::string summary(int exit_status) const;

  const Stack& stack_;
  Output output_;
  int log_fd_;
  int signal_fd_;
  int dev_null_ = -1;
  std::vector<Child> children_;
  Phase phase_ = Phase::running;
  Clock::time_point finish_deadline_{}, stop_deadline_{};
  int stop_signal_ = 0;
  std::vector<char> buffer_;
  std::string watch_dir_;  ///< the keep-alive sockets' directory (mode 0700), when any child has a watchdog
};

std::string signal_name(int signal);

}  // namespace hov::launch
