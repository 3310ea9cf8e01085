#include "supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

extern char** environ;

namespace hov::launch {

namespace {

// A line longer than this without a newline is passed on in pieces (bounded memory per child).
constexpr std::size_t kMaxLine = 64 * 1024;
// After a component's process is reaped its pipes normally reach EOF at once (its process group
// is killed on reaping). Only a descendant that left the group can hold them open: stop waiting
// for it after this long.
constexpr std::chrono::seconds kDrainGrace{2};

void write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd p{fd, POLLOUT, 0};
        ::poll(&p, 1, 100);
        continue;
      }
      return;  // EPIPE and the like: the reader is gone, drop the output
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

std::string seconds(double s) {
  char text[32];
  if (std::fabs(s * 10.0 - std::round(s * 10.0)) < 1e-9) {
    std::snprintf(text, sizeof text, "%.1f", s);
  } else {
    std::snprintf(text, sizeof text, "%g", s);
  }
  return text;
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + signal_name(WTERMSIG(status));
  return "ended with wait status " + std::to_string(status);
}

std::string short_describe(int status) {
  if (WIFEXITED(status)) return "exited " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by " + signal_name(WTERMSIG(status));
  return "ended (wait status " + std::to_string(status) + ")";
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) out += ", ";
    out += names[i];
  }
  return out;
}

}  // namespace

std::string signal_name(int signal) {
  if (const char* abbrev = sigabbrev_np(signal)) return std::string("SIG") + abbrev;
  return "signal " + std::to_string(signal);
}

// ---- Output ---------------------------------------------------------------------------------

std::string Output::prefix(std::string_view name) const {
  std::string p(name);
  if (p.size() < width_) p.append(width_ - p.size(), ' ');
  p += " | ";
  return p;
}

void Output::event(const std::string& message) const {
  const std::string line = prefix("launch") + message + "\n";
  write_all(STDERR_FILENO, line);
  if (log_fd_ >= 0) write_all(log_fd_, line);
}

void Output::lines(std::string_view name, bool from_stderr, const std::vector<std::string_view>& lines) const {
  if (lines.empty()) return;
  const std::string p = prefix(name);
  std::string prefixed, plain;
  for (const auto& l : lines) {
    prefixed += p;
    prefixed += l;
    prefixed += '\n';
    if (!from_stderr) {
      plain += l;
      plain += '\n';
    }
  }
  write_all(from_stderr ? STDERR_FILENO : STDOUT_FILENO, from_stderr ? prefixed : plain);
  if (log_fd_ >= 0) write_all(log_fd_, prefixed);
}

// ---- Supervisor: setup ----------------------------------------------------------------------

int Supervisor::install_signal_handling() {
  // Dispositions inherited as SIG_IGN would discard the signals (and an ignored SIGCHLD would
  // reap the children behind our back): set them to the default before blocking them.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigset_t set;
  sigemptyset(&set);
  for (const int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) {
    ::sigaction(s, &dfl, nullptr);
    sigaddset(&set, s);
  }
  ::signal(SIGPIPE, SIG_IGN);  // a closed stdout must not kill the launcher (children get SIG_DFL back)
  if (::sigprocmask(SIG_BLOCK, &set, nullptr) != 0) return -1;
  return ::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
}

Supervisor::Supervisor(const Stack& stack, int log_fd, int signal_fd)
    : stack_(stack), output_(6, log_fd), log_fd_(log_fd), signal_fd_(signal_fd), buffer_(64 * 1024) {
  std::size_t width = 6;  // "launch"
  for (const auto& spec : stack_.components) {
    if (!spec.selected) continue;
    width = std::max(width, spec.name.size());
    Child c;
    c.spec = &spec;
    children_.push_back(std::move(c));
  }
  output_ = Output(width, log_fd);
  dev_null_ = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
}

Supervisor::~Supervisor() {
  for (auto& c : children_) {
    for (Stream* s : {&c.out, &c.err}) {
      if (s->fd >= 0) ::close(s->fd);
    }
    if (c.notify_fd >= 0) {
      ::close(c.notify_fd);
      ::unlink(c.notify_path.c_str());
    }
  }
  if (!watch_dir_.empty()) ::rmdir(watch_dir_.c_str());
  if (dev_null_ >= 0) ::close(dev_null_);
}

// ---- the watchdog ---------------------------------------------------------------------------

std::string Supervisor::open_notify_socket(Child& c) {
  if (c.notify_fd >= 0) return {};
  if (watch_dir_.empty()) {
    // Private to this launcher (mode 0700): no other user can pet a component's watchdog. A path,
    // not an abstract socket: abstract sockets belong to a network namespace, paths reach the
    // components on netns test hosts too.
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && tmp[0] == '/' ? tmp : "/tmp") + "/hov_launch.XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) return std::string("mkdtemp ") + pattern + ": " + std::strerror(errno);
    watch_dir_ = pattern;
  }
  const std::string path = watch_dir_ + "/" + c.spec->name + ".sock";
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof address.sun_path) return "socket path too long: " + path;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  ::unlink(path.c_str());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const std::string why = std::string("bind ") + path + ": " + std::strerror(errno);
    ::close(fd);
    return why;
  }
  c.notify_fd = fd;
  c.notify_path = path;
  return {};
}

std::vector<std::string> Supervisor::child_environment(const Child& c) const {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    // The launcher's own supervisor (systemd) is not the component's.
    if (entry.starts_with("NOTIFY_SOCKET=") || entry.starts_with("WATCHDOG_USEC=") || entry.starts_with("WATCHDOG_PID=")) {
      continue;
    }
    env.emplace_back(entry);
  }
  if (c.notify_fd >= 0) {
    env.push_back("NOTIFY_SOCKET=" + c.notify_path);
    env.push_back("WATCHDOG_USEC=" + std::to_string(static_cast<long long>(std::llround(c.spec->watchdog * 1e6))));
  }
  return env;
}

void Supervisor::read_notify(Child& c) {
  char datagram[4096];
  for (;;) {
    const ssize_t n = ::recv(c.notify_fd, datagram, sizeof datagram - 1, MSG_DONTWAIT);
    if (n < 0) return;  // EAGAIN: all read
    if (!c.alive || c.reaped || c.watchdog_expired) continue;  // from a process already gone or given up
    const std::string_view text(datagram, static_cast<std::size_t>(n));
    bool alive = false, ready = false;
    std::size_t start = 0;
    while (start < text.size()) {  // newline-separated assignments (sd_notify(3))
      const std::size_t end = std::min(text.find('\n', start), text.size());
      const std::string_view line = text.substr(start, end - start);
      if (line == "WATCHDOG=1") alive = true;
      if (line == "READY=1") ready = true;
      start = end + 1;
    }
    if (ready && !c.ready) {
      c.ready = true;
      output_.event(c.spec->name + " is ready: watchdog " + seconds(c.spec->watchdog) + " s armed");
    }
    if (c.ready && (alive || ready)) {
      c.watchdog_due = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(c.spec->watchdog));
    }
  }
}

void Supervisor::watchdog_expired(Child& c, Clock::time_point now) {
  c.watchdog_expired = true;
  c.watchdog_due.reset();
  c.watchdog_kill_at = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(stack_.stop_timeout));
  const std::string why = c.ready ? "no keep-alive for " + seconds(c.spec->watchdog) + " s (watchdog)"
                                  : "not ready within startup_timeout " + seconds(stack_.startup_timeout) + " s";
  output_.event(c.spec->name + ": " + why + ": frozen or stuck; SIGABRT, SIGKILL after stop_timeout " +
                seconds(stack_.stop_timeout) + " s");
  // SIGABRT: the node's crash reporter prints where it was stuck. SIGCONT: a stopped process
  // (SIGSTOP) acts on it at once instead of at the SIGKILL.
  if (::kill(-c.pid, SIGABRT) != 0) ::kill(c.pid, SIGABRT);
  if (::kill(-c.pid, SIGCONT) != 0) ::kill(c.pid, SIGCONT);
}

// ---- starting -------------------------------------------------------------------------------

bool Supervisor::start(Child& c) {
  const std::vector<std::string> argv_strings = stack_.command(*c.spec);
  std::vector<char*> argv;
  for (const auto& a : argv_strings) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const char* path = argv_strings.front().c_str();
  if (c.spec->watchdog > 0.0) {
    if (const std::string why = open_notify_socket(c); !why.empty()) {
      c.failed = true;
      c.outcome = "FAILED: could not be started (" + why + ")";
      output_.event("cannot start " + c.spec->name + ": watchdog socket: " + why);
      return false;
    }
    while (::recv(c.notify_fd, buffer_.data(), buffer_.size(), MSG_DONTWAIT) >= 0) {  // from an earlier start
    }
  }
  const std::vector<std::string> env_strings = child_environment(c);
  std::vector<char*> envp;
  for (const auto& e : env_strings) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);

  int out[2] = {-1, -1}, err[2] = {-1, -1}, exec_status[2] = {-1, -1};
  auto close_all = [&] {
    for (int* p : {out, err, exec_status}) {
      for (int i = 0; i < 2; ++i) {
        if (p[i] >= 0) ::close(p[i]);
        p[i] = -1;
      }
    }
  };
  auto fail = [&](const std::string& why) {
    close_all();
    c.failed = true;
    c.outcome = "FAILED: could not be started (" + why + ")";
    output_.event("cannot start " + c.spec->name + ": " + path + ": " + why);
    return false;
  };
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0 || ::pipe2(exec_status, O_CLOEXEC) != 0) {
    return fail(std::string("pipe: ") + std::strerror(errno));
  }

  // Everything the child needs is prepared above: between fork and exec it calls only
  // async-signal-safe functions.
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigset_t none;
  sigemptyset(&none);
  const pid_t parent = ::getpid();
  const int dev_null = dev_null_;

  const pid_t pid = ::fork();
  if (pid < 0) return fail(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Own process group: a Ctrl-C in the terminal reaches only the launcher, which stops the
    // components in order; signals from the launcher go to the whole group (the component and
    // any helper it runs).
    ::setpgid(0, 0);
    // If the launcher dies without stopping us (SIGKILL), we get SIGTERM rather than linger.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    if (dev_null >= 0) ::dup2(dev_null, STDIN_FILENO);
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(err[1], STDERR_FILENO);
    for (int s = 1; s < NSIG; ++s) {
      if (s != SIGKILL && s != SIGSTOP) ::sigaction(s, &dfl, nullptr);
    }
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execve(path, argv.data(), envp.data());
    const int e = errno;
    [[maybe_unused]] const ssize_t n = ::write(exec_status[1], &e, sizeof e);
    ::_exit(127);
  }

  ::setpgid(pid, pid);  // also from here, so the group exists before we could signal it (EACCES after exec is fine)
  ::close(out[1]);
  ::close(err[1]);
  ::close(exec_status[1]);
  out[1] = err[1] = exec_status[1] = -1;
  int child_errno = 0;
  ssize_t got = 0;
  do {
    got = ::read(exec_status[0], &child_errno, sizeof child_errno);
  } while (got < 0 && errno == EINTR);
  if (got == static_cast<ssize_t>(sizeof child_errno)) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    return fail(std::strerror(child_errno));
  }
  ::close(exec_status[0]);
  exec_status[0] = -1;
  ::fcntl(out[0], F_SETFL, ::fcntl(out[0], F_GETFL) | O_NONBLOCK);
  ::fcntl(err[0], F_SETFL, ::fcntl(err[0], F_GETFL) | O_NONBLOCK);

  c.pid = pid;
  c.alive = true;
  c.reaped = false;
  c.status = 0;
  c.out = Stream{out[0], {}};
  c.err = Stream{err[0], {}};
  c.term_sent = c.kill_sent = false;
  c.ready = c.watchdog_expired = false;
  c.watchdog_kill_at.reset();
  c.watchdog_due.reset();
  if (c.notify_fd >= 0) {
    c.watchdog_due = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(stack_.startup_timeout));
  }
  c.ever_started = true;
  c.outcome = "running";
  output_.event("started " + c.spec->name + " (pid " + std::to_string(pid) + "): " + shell_join(argv_strings));
  return true;
}

// ---- child output and exits -----------------------------------------------------------------

bool Supervisor::as_stderr(const Child& c, bool from_stderr) {
  // A discovery server's stdout is its banner, not results: relayed prefixed, like stderr, so that
  // the launcher's stdout stays the components' own (a results table prints as is).
  return from_stderr || c.spec->server.has_value();
}

void Supervisor::read_stream(Child& c, Stream& s, bool from_stderr) {
  // A bounded number of reads per wake-up, so one chatty child cannot starve the others.
  for (int round = 0; round < 16 && s.fd >= 0; ++round) {
    const ssize_t n = ::read(s.fd, buffer_.data(), buffer_.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) return;
      close_stream(c, s, from_stderr);
      return;
    }
    if (n == 0) {
      close_stream(c, s, from_stderr);
      return;
    }
    s.partial.append(buffer_.data(), static_cast<std::size_t>(n));
    std::vector<std::string_view> complete;
    std::string_view rest(s.partial);
    for (;;) {
      const std::size_t nl = rest.find('\n');
      if (nl == std::string_view::npos) break;
      complete.push_back(rest.substr(0, nl));
      rest.remove_prefix(nl + 1);
    }
    while (rest.size() >= kMaxLine) {
      complete.push_back(rest.substr(0, kMaxLine));
      rest.remove_prefix(kMaxLine);
    }
    output_.lines(c.spec->name, as_stderr(c, from_stderr), complete);
    s.partial.erase(0, s.partial.size() - rest.size());
  }
}

void Supervisor::close_stream(Child& c, Stream& s, bool from_stderr) {
  if (!s.partial.empty()) {
    output_.lines(c.spec->name, as_stderr(c, from_stderr), {std::string_view(s.partial)});
    s.partial.clear();
  }
  if (s.fd >= 0) ::close(s.fd);
  s.fd = -1;
}

void Supervisor::reap() {
  for (;;) {
    siginfo_t info{};
    if (::waitid(P_ALL, 0, &info, WEXITED | WNOHANG | WNOWAIT) != 0) {
      if (errno == EINTR) continue;
      return;  // ECHILD: no children
    }
    if (info.si_pid == 0) return;
    const pid_t pid = info.si_pid;
    const bool component = std::any_of(children_.begin(), children_.end(), [&](const Child& c) { return c.pid == pid; });
    // A component is gone: whatever it left running in its process group would be an orphan.
    // The zombie leader still holds the group id, so this cannot hit another group. (Other
    // pids are descendants that were re-parented to us, the subreaper: just reap them.)
    if (component) ::kill(-pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    for (auto& c : children_) {
      if (c.pid == pid) {
        c.pid = -1;
        c.reaped = true;
        c.status = status;
        c.reaped_at = Clock::now();
      }
    }
  }
}

void Supervisor::report(Child& c) {
  for (Stream* s : {&c.out, &c.err}) close_stream(c, *s, s == &c.err);
  c.alive = false;
  c.reaped = false;
  output_.event(c.spec->name + " " + describe(c.status));
  on_exit(c);
}

void Supervisor::on_exit(Child& c) {
  const int st = c.status;
  c.watchdog_due.reset();
  c.watchdog_kill_at.reset();
  // Ended by its watchdog: a failure, whatever the status its SIGABRT handler left.
  const bool clean = WIFEXITED(st) && WEXITSTATUS(st) == 0 && !c.watchdog_expired;
  const std::string what = (c.watchdog_expired ? "watchdog expired, " : "") + short_describe(st);
  const ComponentSpec& spec = *c.spec;

  if (c.term_sent) {  // stopped by the launcher: whatever the status, not a failure of its own
    std::string stopped;
    if (c.kill_sent && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL) {
      stopped = "killed (SIGKILL)";
    } else if (WIFSIGNALED(st)) {
      stopped = "stopped (" + signal_name(WTERMSIG(st)) + ")";
    } else {
      stopped = "stopped (" + what + ")";
    }
    c.outcome = c.finish_timed_out ? "FAILED: did not finish within finish_timeout " +
                                         seconds(stack_.finish_timeout) + " s, then " + stopped
                                   : stopped;
    return;
  }

  if (phase_ == Phase::running) {
    if (clean && spec.ends_stack) {
      c.outcome = what;
      run_over(spec.name + " ended the stack", true);
      return;
    }
    const bool wants_restart = clean ? spec.restart == Restart::always : spec.restart != Restart::never;
    if (wants_restart && c.restarts < spec.max_restarts) {
      c.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(spec.restart_delay));
      c.restart_after_failure = !clean;
      c.outcome = what;
      output_.event("restarting " + spec.name + " in " + seconds(spec.restart_delay) + " s (restart " +
                    std::to_string(c.restarts + 1) + " of " + std::to_string(spec.max_restarts) + ")");
      return;
    }
    if (!clean) {
      const std::string why = spec.restart == Restart::never
                                  ? " (restart never)"
                                  : " (no restart left after " + std::to_string(c.restarts) + ")";
      // A discovery server is redundant while another one runs: the clients know every server,
      // so the run goes on with the backup (logged, shown in the summary, not a failed run).
      const auto servers_alive = std::count_if(children_.begin(), children_.end(), [&](const Child& o) {
        return &o != &c && o.alive && o.spec->server.has_value();
      });
      if (spec.server && servers_alive > 0) {
        c.outcome = "down: " + what + why + ", discovery went on with the other server(s)";
        output_.event(spec.name + " is down (" + what + "); " + std::to_string(servers_alive) +
                      " other discovery server(s) keep discovery going");
        check_all_exited();
        return;
      }
      c.failed = true;
      c.outcome = "FAILED: " + what + why;
      run_over(spec.name + " failed", false);
      return;
    }
    c.outcome = what;
    if (spec.restart == Restart::always) output_.event(spec.name + " has no restart left");
    check_all_exited();
    return;
  }

  // Exited by itself after the run was over (before the launcher signalled it).
  if (phase_ == Phase::finishing && spec.finish == Finish::wait) {
    if (clean) {
      c.outcome = what;
    } else {
      c.failed = true;
      c.outcome = "FAILED: " + what + " while finishing";
    }
    const bool waiting = std::any_of(children_.begin(), children_.end(), [](const Child& o) {
      return o.alive && o.spec->finish == Finish::wait;
    });
    if (!waiting) begin_stop();
    return;
  }
  c.outcome = what;
}

bool Supervisor::any_alive() const {
  return std::any_of(children_.begin(), children_.end(), [](const Child& c) { return c.alive; });
}

void Supervisor::check_all_exited() {
  if (phase_ != Phase::running) return;
  // The discovery servers serve the other components: they do not keep the run going.
  const auto running = [](const Child& c) { return !c.spec->server && (c.alive || c.restart_at.has_value()); };
  if (std::none_of(children_.begin(), children_.end(), running)) run_over("every component has exited", true);
}

// ---- ending the run -------------------------------------------------------------------------

void Supervisor::cancel_restarts() {
  for (auto& c : children_) {
    if (!c.restart_at) continue;
    c.restart_at.reset();
    if (c.restart_after_failure) {
      c.failed = true;
      c.outcome = "FAILED: " + c.outcome + ", restart cancelled (run over)";
    } else {
      c.outcome += ", restart cancelled (run over)";
    }
    output_.event("restart of " + c.spec->name + " cancelled");
  }
}

void Supervisor::run_over(const std::string& reason, bool normal) {
  if (phase_ != Phase::running) return;
  output_.event("run over: " + reason);
  cancel_restarts();
  if (!normal) {
    begin_stop();
    return;
  }
  phase_ = Phase::finishing;
  std::vector<std::string> waiting;
  for (const auto& c : children_) {
    if (c.alive && c.spec->finish == Finish::wait) waiting.push_back(c.spec->name);
  }
  if (waiting.empty()) {
    begin_stop();
    return;
  }
  finish_deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(stack_.finish_timeout));
  output_.event("waiting up to " + seconds(stack_.finish_timeout) + " s for " + join_names(waiting) + " to finish");
}

void Supervisor::send(Child& c, int signal) {
  if (c.pid <= 0) return;
  // To the component's process group; if it moved itself out of it, to the process itself.
  if (::kill(-c.pid, signal) != 0) ::kill(c.pid, signal);
  c.term_sent = true;
  if (signal == SIGKILL) c.kill_sent = true;
}

void Supervisor::begin_stop() {
  phase_ = Phase::stopping;
  for (auto& c : children_) c.watchdog_due.reset();  // from now on stop_timeout rules
  std::vector<std::string> names;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->alive && it->pid > 0) names.push_back(it->spec->name);
  }
  if (names.empty()) return;
  output_.event("stopping: SIGTERM to " + join_names(names) + " (stop_timeout " + seconds(stack_.stop_timeout) + " s)");
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->alive && it->pid > 0) send(*it, SIGTERM);
  }
  stop_deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(stack_.stop_timeout));
}

void Supervisor::kill_all(const std::string& reason) {
  phase_ = Phase::killing;
  std::vector<std::string> names;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->alive && it->pid > 0) names.push_back(it->spec->name);
  }
  if (names.empty()) return;
  output_.event(reason + ": SIGKILL to " + join_names(names));
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->alive && it->pid > 0) send(*it, SIGKILL);
  }
}

void Supervisor::on_signal(int signal) {
  if (stop_signal_ == 0) stop_signal_ = signal;
  output_.event("received " + signal_name(signal));
  if (phase_ == Phase::running || phase_ == Phase::finishing) {
    cancel_restarts();
    begin_stop();
  } else {
    kill_all(signal_name(signal) + " while stopping");
  }
}

void Supervisor::handle_deadlines() {
  const auto now = Clock::now();
  for (auto& c : children_) {
    if (c.alive && c.reaped && now >= c.reaped_at + kDrainGrace) {
      output_.event(c.spec->name + ": output still open " + std::to_string(kDrainGrace.count()) +
                    " s after it exited (a process outside its group holds it); closing it");
      report(c);
    }
  }
  for (auto& c : children_) {
    if (!c.alive || c.reaped || c.pid <= 0) continue;
    if (c.watchdog_due && now >= *c.watchdog_due && (phase_ == Phase::running || phase_ == Phase::finishing)) {
      watchdog_expired(c, now);
    }
    if (c.watchdog_kill_at && now >= *c.watchdog_kill_at) {
      c.watchdog_kill_at.reset();
      output_.event(c.spec->name + ": still running stop_timeout " + seconds(stack_.stop_timeout) +
                    " s after its watchdog expired: SIGKILL");
      if (::kill(-c.pid, SIGKILL) != 0) ::kill(c.pid, SIGKILL);
    }
  }
  if (phase_ == Phase::running) {
    for (auto& c : children_) {
      if (phase_ != Phase::running) break;
      if (c.restart_at && now >= *c.restart_at) {
        c.restart_at.reset();
        ++c.restarts;
        if (!start(c)) run_over(c.spec->name + " could not be restarted", false);
      }
    }
  }
  if (phase_ == Phase::finishing && now >= finish_deadline_) {
    std::vector<std::string> late;
    for (auto& c : children_) {
      if (c.alive && c.spec->finish == Finish::wait) {
        c.failed = true;
        c.finish_timed_out = true;
        late.push_back(c.spec->name);
      }
    }
    output_.event("finish_timeout " + seconds(stack_.finish_timeout) + " s expired; " + join_names(late) +
                  " did not finish");
    begin_stop();
  }
  if (phase_ == Phase::stopping && now >= stop_deadline_) {
    kill_all("stop_timeout " + seconds(stack_.stop_timeout) + " s expired");
  }
}

std::optional<Supervisor::Clock::time_point> Supervisor::next_deadline() const {
  std::optional<Clock::time_point> next;
  auto consider = [&](Clock::time_point t) {
    if (!next || t < *next) next = t;
  };
  for (const auto& c : children_) {
    if (c.restart_at) consider(*c.restart_at);
    if (c.alive && c.reaped) consider(c.reaped_at + kDrainGrace);
    if (c.alive && !c.reaped && c.watchdog_due) consider(*c.watchdog_due);
    if (c.alive && !c.reaped && c.watchdog_kill_at) consider(*c.watchdog_kill_at);
  }
  if (phase_ == Phase::finishing) consider(finish_deadline_);
  if (phase_ == Phase::stopping) consider(stop_deadline_);
  return next;
}

void Supervisor::kill_remaining_descendants() {
  reap();
  // Every component has been reaped. Any child left is a descendant re-parented to us (we are
  // a subreaper): one that left its component's process group, or a group member killed a
  // moment ago and not yet reaped. Kill and reap them, so that nothing outlives the launcher.
  const pid_t self = ::getpid();
  std::vector<pid_t> left;
  std::size_t running = 0;  // not zombies: processes that really were still alive
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::FILE* f = std::fopen((entry.path() / "stat").c_str(), "r");
    if (!f) continue;
    char text[1024];
    const std::size_t n = std::fread(text, 1, sizeof text - 1, f);
    std::fclose(f);
    text[n] = '\0';
    // "pid (comm) state ppid ...": comm may contain spaces and parentheses, so parse after the last ')'.
    const char* close = std::strrchr(text, ')');
    char state = 0;
    int ppid = 0;
    if (close && std::sscanf(close + 1, " %c %d", &state, &ppid) == 2 && ppid == self) {
      left.push_back(static_cast<pid_t>(std::stoi(name)));
      if (state != 'Z' && state != 'X') ++running;
    }
  }
  for (const pid_t pid : left) {
    ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  if (running > 0) output_.event("killed " + std::to_string(running) + " leftover descendant process(es)");
}

// ---- the loop -------------------------------------------------------------------------------

int Supervisor::run() {
  // Orphaned descendants of the components are re-parented to the launcher, which reaps them
  // (and kills any still running at the end), instead of to init.
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  for (auto& c : children_) {
    if (!start(c)) {
      run_over(c.spec->name + " could not be started", false);
      break;
    }
  }
  check_all_exited();

  std::vector<pollfd> fds;
  struct Ref {
    Child* child;
    bool from_stderr;
    bool notify = false;  ///< the child's keep-alive socket
  };
  std::vector<Ref> refs;
  for (;;) {
    if ((phase_ == Phase::stopping || phase_ == Phase::killing) && !any_alive()) break;

    fds.clear();
    refs.clear();
    fds.push_back({signal_fd_, POLLIN, 0});
    refs.push_back({nullptr, false});
    for (auto& c : children_) {
      if (c.out.fd >= 0) {
        fds.push_back({c.out.fd, POLLIN, 0});
        refs.push_back({&c, false});
      }
      if (c.err.fd >= 0) {
        fds.push_back({c.err.fd, POLLIN, 0});
        refs.push_back({&c, true});
      }
      if (c.notify_fd >= 0) {
        fds.push_back({c.notify_fd, POLLIN, 0});
        refs.push_back({&c, false, true});
      }
    }
    int timeout_ms = -1;
    if (const auto deadline = next_deadline()) {
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(*deadline - Clock::now()).count();
      timeout_ms = static_cast<int>(std::clamp<long long>(left, 0, 60'000));
    }
    const int ready = ::poll(fds.data(), fds.size(), timeout_ms);
    if (ready < 0 && errno != EINTR) {
      output_.event(std::string("poll failed: ") + std::strerror(errno) + "; stopping");
      kill_all("internal error");
      break;
    }

    // Output first, so that what a child wrote before it exited is out before its exit is reported.
    for (std::size_t i = 1; ready > 0 && i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      Child& c = *refs[i].child;
      if (refs[i].notify) {
        read_notify(c);
        continue;
      }
      read_stream(c, refs[i].from_stderr ? c.err : c.out, refs[i].from_stderr);
    }
    if (ready > 0 && (fds[0].revents & POLLIN)) {
      signalfd_siginfo info{};
      bool child_event = false;
      std::vector<int> stops;
      while (::read(signal_fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
        if (info.ssi_signo == SIGCHLD) {
          child_event = true;
        } else {
          stops.push_back(static_cast<int>(info.ssi_signo));
        }
      }
      if (child_event) reap();
      for (const int s : stops) on_signal(s);
    }
    // A reaped child is reported once both of its pipes have reached EOF.
    for (auto& c : children_) {
      if (c.alive && c.reaped && c.out.fd < 0 && c.err.fd < 0) report(c);
    }
    handle_deadlines();
  }

  kill_remaining_descendants();

  bool failed = false;
  for (const auto& c : children_) failed = failed || c.failed;
  const int exit_status = failed ? 2 : stop_signal_ != 0 ? 128 + stop_signal_ : 0;
  output_.event(summary(exit_status));
  return exit_status;
}

std::string Supervisor::summary(int exit_status) const {
  std::string out = "summary: ";
  for (std::size_t i = 0; i < children_.size(); ++i) {
    const Child& c = children_[i];
    if (i) out += ", ";
    out += c.spec->name + " ";
    if (c.restarts > 0) {
      out += "restarted " + std::to_string(c.restarts) + (c.restarts == 1 ? " time" : " times") + " then ";
    }
    out += c.outcome;
  }
  out += "; exit status " + std::to_string(exit_status);
  return out;
}

}  // namespace hov::launch
