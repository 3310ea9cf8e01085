#include "run.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace hov::latency {

namespace {
volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }
}  // namespace

void install_interrupt_handler() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool interrupted() { return g_interrupted != 0; }

pid_t spawn(const std::vector<std::string>& argv, const std::string& log) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

namespace {
int decode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }
}  // namespace

int wait_for(pid_t pid, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return decode(status);
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() >= until || interrupted()) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

int stop(pid_t pid, std::chrono::milliseconds grace) {
  kill(pid, SIGTERM);
  int rc = wait_for(pid, grace);
  if (rc >= 0) return rc;
  kill(pid, SIGKILL);
  return wait_for(pid, std::chrono::milliseconds(5000));
}

int run(const std::vector<std::string>& argv, const std::string& log) {
  const pid_t pid = spawn(argv, log);
  const int rc = wait_for(pid, std::chrono::hours(24));
  if (rc < 0) stop(pid);
  return rc;
}

std::map<std::string, double> stack_cpu_seconds(int domain) {
  namespace fs = std::filesystem;
  std::map<std::string, double> cpu;
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  const std::string domain_text = std::to_string(domain);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/proc", ec)) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmdline(entry.path() / "cmdline");
    std::vector<std::string> argv;
    for (std::string arg; std::getline(cmdline, arg, '\0');) argv.push_back(arg);
    if (argv.empty()) continue;
    const std::string program = fs::path(argv[0]).filename().string();
    if (program.rfind("hov_", 0) != 0 || program == "hov_launch" || program == "hov_latency") continue;
    bool on_domain = false;
    for (std::size_t i = 0; i + 1 < argv.size(); ++i) on_domain = on_domain || (argv[i] == "--domain" && argv[i + 1] == domain_text);
    if (!on_domain) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
    const auto close = text.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(text.substr(close + 2));  // from field 3 (state) on
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && fields >> field; ++i) {
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    std::string name = program.substr(4);
    if (name == "pingpong") name = argv.size() > 1 ? argv[1] : name;
    cpu[name] += (utime + stime) / ticks;
  }
  return cpu;
}

void CpuUsage::sample() {
  auto now = stack_cpu_seconds(domain_);
  const auto t = std::chrono::steady_clock::now();
  if (!started_) {
    if (now.empty()) return;
    first_ = now;
    first_time_ = t;
    started_ = true;
  }
  for (const auto& [name, seconds] : now) last_[name] = seconds;
  last_time_ = t;
}

std::map<std::string, double> CpuUsage::shares() const {
  std::map<std::string, double> shares;
  const double elapsed = std::chrono::duration<double>(last_time_ - first_time_).count();
  if (elapsed <= 0.0) return shares;
  for (const auto& [name, seconds] : last_) {
    const auto f = first_.find(name);
    shares[name] = (seconds - (f == first_.end() ? 0.0 : f->second)) / elapsed;
  }
  return shares;
}

}  // namespace hov::latency
