#pragma once
// Processes of a latency run (tools/latency): spawning with the output to a log file, waiting with a
// timeout, stopping, and the CPU time of the stack's processes from /proc.
#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace hov::latency {

/// SIGINT / SIGTERM set a flag instead of killing hov_latency, so that it can stop its children
/// and remove its test hosts; waits return early once it is set.
void install_interrupt_handler();
bool interrupted();

/// Starts argv[0] (a path or a name looked up in $PATH) with stdout and stderr appended to `log`.
/// Throws std::runtime_error if it cannot be started.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log);
/// Waits up to `timeout` for the child; its exit status (128 + signal if killed), or -1 on timeout
/// or when interrupted().
int wait_for(pid_t pid, std::chrono::milliseconds timeout);
/// SIGTERM, then SIGKILL after `grace`; returns the exit status.
int stop(pid_t pid, std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
/// Runs a command to its end (output to `log`); its exit status (stopped, and -1, when interrupted()).
int run(const std::vector<std::string>& argv, const std::string& log);

/// CPU time (user + system, s) of the processes of one DDS domain whose program is hov_* (not the
/// launcher), by component ("kinematics" for hov_kinematics).
std::map<std::string, double> stack_cpu_seconds(int domain);

/// Keeps the CPU time of every stack process between the first and the last sample().
class CpuUsage {
 public:
  explicit CpuUsage(int domain) : domain_(domain) {}
  void sample();
  /// Share of one CPU (0.25 = 25 %) per component between the first and the last sample.
  std::map<std::string, double> shares() const;

 private:
  int domain_;
  std::map<std::string, double> first_, last_;
  std::chrono::steady_clock::time_point first_time_, last_time_;
  bool started_ = false;
};

}  // namespace hov::latency
