#pragma once
// Helpers for tests that run whole stacks with the launcher (tests/dds/stack_*_test.cpp): a child
// process whose stdout and stderr go to files, and reading those files.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace hov::test {

/// Addresses a sample as stage output of `vehicle` for step `sequence` (at 10 Hz).
template <class Sample>
void address(Sample& sample, unsigned vehicle, std::uint64_t sequence, std::uint64_t incarnation = 0) {
  sample.vehicle_id(vehicle);
  sample.header().source_sequence(sequence);
  sample.header().source_incarnation(incarnation);
  sample.header().source_time(0.1 * static_cast<double>(sequence));
}

/// Takes samples of a queue reader (mailbox off) until one answers state `sequence` (others, e.g.
/// zero-thrust or repeated ones, are skipped) or `timeout` passes.
template <class Reader, class Sample>
bool take_for_sequence(Reader& reader, std::uint64_t sequence, Sample& out, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (reader.take_next(out) && out.header().source_sequence() == sequence) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh directory under the build tree's temporary area, removed by the caller if wanted.
/// Runs a shell command with its output discarded; its exit status (-1 if it did not exit).
inline int run_quietly(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("hov_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class ChildProcess {
 public:
  ChildProcess(const std::string& binary, std::vector<std::string> args, const std::filesystem::path& stdout_file,
               const std::filesystem::path& stderr_file)
      : stdout_file_(stdout_file), stderr_file_(stderr_file) {
    args.insert(args.begin(), binary);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, binary.c_str(), &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ChildProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      wait_exit(std::chrono::seconds(20));
      if (pid_ > 0) {
        kill(pid_, SIGKILL);
        wait_exit(std::chrono::seconds(5));
      }
    }
  }
  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  /// Waits for the exit; returns the exit status, 128 + signal, or -1 on timeout. A timeout of 0
  /// checks once without waiting.
  int wait_exit(std::chrono::seconds timeout) {
    if (pid_ <= 0) return status_;
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int raw = 0;
      const pid_t r = waitpid(pid_, &raw, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
        pid_ = -1;
        return status_;
      }
      if (std::chrono::steady_clock::now() >= end) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  std::string out() const { return read_file(stdout_file_); }
  std::string err() const { return read_file(stderr_file_); }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  std::filesystem::path stdout_file_, stderr_file_;
};

/// The pids the launcher reported for `component` ("started NAME (pid N)"), in order.
inline std::vector<pid_t> started_pids(const std::string& launcher_log, const std::string& component) {
  std::vector<pid_t> pids;
  const std::regex line("started " + component + " \\(pid ([0-9]+)\\)");
  for (auto it = std::sregex_iterator(launcher_log.begin(), launcher_log.end(), line); it != std::sregex_iterator(); ++it) {
    pids.push_back(static_cast<pid_t>(std::stol((*it)[1].str())));
  }
  return pids;
}

/// Waits until `predicate()` or the timeout (a safety net, not a measured time).
template <class Predicate>
bool eventually(Predicate predicate, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return predicate();
}

/// The CSV written by the scenario runner and the monitor: header names and rows of numbers.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
};

inline Csv read_csv(const std::filesystem::path& path) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  if (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) csv.header.push_back(cell);
  }
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

/// ThreadSanitizer makes every process of a stack 5 to 15 times slower. On 2 cores a real-time
/// stack (7 processes at 10 Hz, twice that with a second stack, plus a 3 kHz flood) then misses
/// deadlines because of the instrumentation, not of the code: measured under TSan, the flood test
/// saw one safety stop and did not track again within its hold, two stacks on one domain left the
/// first with 0.39 m of error against the 0.3 m bound, while each passes alone on an idle machine.
/// In the whole TSan suite (2026-12-19) the same held for the chaos run (never tracking within
/// 120 s at 10 Hz), the restart tests (the vehicle's own deadline expiring before a stage's stop
/// arrived, tracking not back within the window), the latency tool (fewer than 180 complete
/// steps of 199) and the security test (fewer states with thrust while under attack).
/// So under TSan the real-time performance checks (tracking, recovery time, which stage reports a
/// stop first, no zero thrust after a stray sample, steps complete) are printed, not asserted; the
/// safety checks (thrust finite and within [-1, 1], zero thrust within two deadlines of a loss and
/// reported as a stop, nothing of another incarnation applied, duplicates reported, nothing let in
/// by DDS Security) stay assertions, and the race reports are what a TSan run is for.
#if defined(__SANITIZE_THREAD__)
inline constexpr bool kRealTimeAsserted = false;
#else
inline constexpr bool kRealTimeAsserted = true;
#endif

/// A command-line tool run to its end: exit status and what it printed.
struct ToolRun {
  int status;
  std::string out, err;
};
/// Runs `program` with `args` until it exits (at most `timeout`), its stdout and stderr in numbered
/// files of `dir` (program name + run count, so the runs of one test stay apart).
inline ToolRun run_tool(const std::string& program, const std::filesystem::path& dir, std::vector<std::string> args,
                        std::chrono::seconds timeout = std::chrono::seconds(60)) {
  static int count = 0;
  const std::string stem = std::filesystem::path(program).filename().string() + std::to_string(count++);
  ChildProcess tool(program, std::move(args), dir / (stem + ".out"), dir / (stem + ".err"));
  const int status = tool.wait_exit(timeout);
  return {status, tool.out(), tool.err()};
}

}  // namespace hov::test

/// EXPECT_TRUE(condition), except in a ThreadSanitizer build (see kRealTimeAsserted), where a
/// failure is printed instead.
#define HOV_EXPECT_REAL_TIME(condition)                                                                   \
  do {                                                                                                    \
    const bool hov_real_time_ok = (condition);                                                            \
    if (::hov::test::kRealTimeAsserted) {                                                                 \
      EXPECT_TRUE(hov_real_time_ok) << #condition;                                                        \
    } else if (!hov_real_time_ok) {                                                                       \
      std::printf("ThreadSanitizer build, real-time check not asserted: %s\n", #condition);              \
    }                                                                                                     \
  } while (0)
