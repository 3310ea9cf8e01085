#include "systemd.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/config.hpp"
#include "placement.hpp"
#include "reading.hpp"

namespace hov::launch {

namespace fs = std::filesystem;

namespace {

/// Escapes specifiers (% -> %%) and, with `dollar`, variable references ($ -> $$); double-quotes
/// the word (C escapes inside) when it has characters systemd would split or unquote.
std::string unit_quote(const std::string& word, bool dollar) {
  std::string escaped;
  bool plain = !word.empty();
  for (const char c : word) {
    if (c == '%') {
      escaped += "%%";
      continue;
    }
    if (c == '$' && dollar) {
      escaped += "$$";
      continue;
    }
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("_@+=:,./-").find(c) != std::string_view::npos || c == '$';
    if (!ok) plain = false;
    escaped += c;
  }
  if (plain) return escaped;
  std::string out = "\"";
  for (const char c : escaped) {
    switch (c) {
      case '\\': out += "\\\\"; break;
      case '"': out += "\\\""; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default: out += c;
    }
  }
  return out + "\"";
}

std::string timespan(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%gs", seconds);
  return text;
}

const char* restart_value(Restart r) {
  switch (r) {
    case Restart::never: return "no";
    case Restart::on_failure: return "on-failure";
    case Restart::always: return "always";
  }
  return "no";
}

std::string unit_name(const Stack& stack, const ComponentSpec& c) { return "hov-" + stack.name + "-" + c.name + ".service"; }
std::string target_name(const Stack& stack) { return "hov-" + stack.name + ".target"; }

std::string join(const std::vector<std::string>& words, const char* separator = " ") {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : separator) + w;
  return out;
}

std::string service_text(const Stack& stack, const ComponentSpec& c, const std::vector<std::string>& servers,
                         const std::vector<std::string>& others) {
  const Host& host = stack.host_of(c);
  std::ostringstream u;
  u << "# Written by hov_launch --emit-systemd from " << absolute_normal(stack.file).string() << ": stack "
    << stack.name << ", " << (c.server ? "discovery server " + std::to_string(c.server->id) : "component " + c.name)
    << " on host " << host.name << " (" << describe_host(host) << ").\n"
    << "[Unit]\n"
    << "Description=HOV stack " << stack.name << ": " << c.name << " on " << host.name << "\n"
    << "PartOf=" << target_name(stack) << "\n"
    << "Wants=network-online.target\n";
  // The discovery servers of a host start before its other components.
  std::vector<std::string> after{"network-online.target"};
  if (!c.server) after.insert(after.end(), servers.begin(), servers.end());
  u << "After=" << join(after) << "\n";
  if (c.server && !others.empty()) u << "Before=" << join(others) << "\n";
  if (c.restart != Restart::never) {
    // The launcher allows max_restarts restarts over a run; a unit runs for ever, so the budget is
    // per window: more than max_restarts restarts within StartLimitIntervalSec and systemd gives up.
    const double window = std::max(600.0, std::ceil(2.0 * (c.max_restarts + 1) * c.restart_delay));
    u << "StartLimitIntervalSec=" << timespan(window) << "\n"
      << "StartLimitBurst=" << c.max_restarts + 1 << "\n";
  }
  u << "\n[Service]\n";
  if (c.watchdog > 0.0) {
    // As under hov_launch: ready at its first keep-alive (READY=1, within startup_timeout), then a
    // keep-alive at least every WatchdogSec=, else SIGABRT (WatchdogSignal=), SIGKILL after
    // TimeoutAbortSec=, and Restart= applies.
    u << "Type=notify\n"
      << "NotifyAccess=main\n"
      << "TimeoutStartSec=" << timespan(stack.startup_timeout) << "\n"
      << "WatchdogSec=" << timespan(c.watchdog) << "\n"
      << "TimeoutAbortSec=" << timespan(stack.stop_timeout) << "\n";
  } else {
    u << "Type=exec\n";
  }
  for (const auto& env : forwarded_environment(host)) u << "Environment=" << unit_quote(env, false) << "\n";
  if (host.kind == HostKind::netns) u << "NetworkNamespacePath=/run/netns/" << host.netns << "\n";
  std::vector<std::string> exec;
  for (const auto& a : rewrite_paths(host, stack.program_command(c))) exec.push_back(systemd_exec_quote(a));
  u << "ExecStart=" << join(exec) << "\n"
    << "StandardInput=null\n"
    << "Restart=" << restart_value(c.restart) << "\n";
  if (c.restart != Restart::never) u << "RestartSec=" << timespan(c.restart_delay) << "\n";
  u << "TimeoutStopSec=" << timespan(stack.stop_timeout) << "\n";
  // `realtime:` set by systemd before the program starts (the node repeats it from its arguments,
  // which also raise its control thread one priority above the middleware's threads).
  if (c.realtime.cpu >= 0) u << "CPUAffinity=" << c.realtime.cpu << "\n";
  if (c.realtime.fifo_priority > 0) {
    u << "CPUSchedulingPolicy=fifo\n"
      << "CPUSchedulingPriority=" << c.realtime.fifo_priority << "\n";
  }
  if (c.realtime.lock_memory) u << "LimitMEMLOCK=infinity\n";
  return u.str();
}

std::string computer_of(const Host& host) { return host.kind == HostKind::ssh ? "ssh " + host.ssh : "this computer"; }

std::string target_text(const Stack& stack, const HostUnits& h, const std::vector<std::string>& hosts,
                        const std::vector<std::string>& units) {
  std::ostringstream u;
  u << "# Written by hov_launch --emit-systemd from " << absolute_normal(stack.file).string() << ": stack "
    << stack.name << " on " << h.computer << " (host" << (hosts.size() > 1 ? "s " : " ") << join(hosts, ", ") << ").\n"
    << "[Unit]\n"
    << "Description=HOV stack " << stack.name << " on " << join(hosts, ", ") << "\n"
    << "Wants=" << join(units) << "\n"
    << "\n[Install]\n"
    << "WantedBy=multi-user.target\n";
  return u.str();
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(errno));
}

}  // namespace

std::string systemd_exec_quote(const std::string& word) {
  if (word == ";") return "\\;";  // a lone ";" separates command lines
  return unit_quote(word, true);
}

std::string emitted_text(const std::vector<HostUnits>& written) {
  std::ostringstream out;
  for (const auto& h : written) {
    for (const auto& f : h.files) out << "wrote " << f.string() << "\n";
  }
  std::vector<std::string> computers;
  for (const auto& h : written) {
    if (std::find(computers.begin(), computers.end(), h.computer) == computers.end()) computers.push_back(h.computer);
  }
  out << "# to install, as root on each computer (an ssh host's: copy its directory there first):\n";
  for (const auto& computer : computers) {
    std::string hosts, sources;
    for (const auto& h : written) {
      if (h.computer != computer) continue;
      hosts += (hosts.empty() ? "" : ", ") + h.host;
      sources += shell_quote(h.dir.string()) + "/hov-* ";
    }
    out << "#   " << computer << " (" << hosts << "): cp " << sources
        << "/etc/systemd/system/ && systemctl daemon-reload && systemctl enable --now " << written.front().target
        << "\n";
  }
  return out.str();
}

std::vector<HostUnits> emit_systemd(const Stack& stack, const fs::path& dir) {
  if (!valid_file_name(stack.name)) {
    throw ConfigError(stack.name_where + ": the stack name '" + stack.name +
                      "' cannot be part of a systemd unit name (hov-NAME-COMPONENT.service); use letters, digits, '_', "
                      "'.' and '-'");
  }
  std::vector<HostUnits> out;
  for (const auto& c : stack.components) {
    if (!c.selected) continue;
    const auto known = std::find_if(out.begin(), out.end(), [&](const HostUnits& h) { return h.host == c.host; });
    if (known == out.end()) out.push_back({c.host, computer_of(stack.host_of(c)), dir / c.host, target_name(stack), {}});
  }
  for (auto& h : out) {
    // The target Wants= the units of every host on the same computer (identical for each of them).
    std::vector<std::string> hosts, wanted;
    for (const auto& other : out) {
      if (other.computer == h.computer) hosts.push_back(other.host);
    }
    for (const auto& c : stack.components) {
      if (c.selected && std::find(hosts.begin(), hosts.end(), c.host) != hosts.end()) wanted.push_back(unit_name(stack, c));
    }
    std::vector<std::string> servers, others;
    for (const auto& c : stack.components) {
      if (c.selected && c.host == h.host) (c.server ? servers : others).push_back(unit_name(stack, c));
    }
    std::error_code ec;
    fs::create_directories(h.dir, ec);
    if (ec) throw std::runtime_error(h.dir.string() + ": cannot create the directory: " + ec.message());
    for (const auto& c : stack.components) {
      if (!c.selected || c.host != h.host) continue;
      const fs::path file = h.dir / unit_name(stack, c);
      write_file(file, service_text(stack, c, servers, others));
      h.files.push_back(file);
    }
    const fs::path target = h.dir / h.target;
    write_file(target, target_text(stack, h, hosts, wanted));
    h.files.push_back(target);
  }
  return out;
}

}  // namespace hov::launch
