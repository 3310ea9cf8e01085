// The launcher's library (tools/launch, hov_launch_lib): stack files, the launcher's options,
// program lookup, quoting, the dry run's text, hosts and command lines (local, netns, ssh), path
// rewriting, discovery servers, DDS Security, systemd units. Every stack file is written to a
// fresh temporary directory; nothing here starts a process, needs DDS or a network namespace.
// What needs real processes (supervision, signals, a run in a namespace) is
// tests/cli/launch_test.sh.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "discovery.hpp"
#include "dry_run.hpp"
#include "placement.hpp"
#include "security.hpp"
#include "stack.hpp"
#include "supervisor.hpp"
#include "systemd.hpp"

namespace {

namespace fs = std::filesystem;
using hov::ConfigError;
using hov::launch::ComponentSpec;
using hov::launch::Host;
using hov::launch::HostKind;
using hov::launch::Stack;
using Args = std::vector<std::string>;

/// A fresh directory (removed at the end of the test) holding what the stack files of the tests
/// name: scenario.yaml, node.yaml, an executable fake_node.sh and bin/fast-discovery-server.
class LaunchDir {
 public:
  LaunchDir() {
    std::string name = (fs::temp_directory_path() / "hov_launch_test_XXXXXX").lexically_normal().string();
    if (::mkdtemp(name.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = name;
    write("scenario.yaml", "name: launcher_test\n");
    write("node.yaml", "vehicle_id: 1\n");
    write("fake_node.sh", "#!/bin/sh\nexit 0\n", true);
    fs::create_directories(dir_ / "bin");
    write("bin/fast-discovery-server", "#!/bin/sh\nexit 0\n", true);
  }
  ~LaunchDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  LaunchDir(const LaunchDir&) = delete;
  LaunchDir& operator=(const LaunchDir&) = delete;

  fs::path path(const std::string& name = "") const { return name.empty() ? dir_ : dir_ / name; }
  std::string str(const std::string& name = "") const { return path(name).string(); }
  fs::path write(const std::string& name, const std::string& text, bool executable = false) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    if (executable) ::chmod(p.c_str(), 0755);
    return p;
  }
  Stack load(const std::string& name, const std::string& text) const { return hov::launch::load_stack(write(name, text)); }
  /// The stack file read and its programs resolved (own directory bin/: the fake discovery server).
  Stack resolved(const std::string& name, const std::string& text) const {
    Stack stack = load(name, text);
    const auto errors = hov::launch::resolve_programs(stack, path("bin"));
    if (!errors.empty()) throw std::runtime_error(errors.front().message);
    return stack;
  }
  /// The ConfigError of reading the stack file `name` with `text`; "no error" when it reads.
  std::string error(const std::string& name, const std::string& text) const {
    const fs::path file = write(name, text);
    try {
      (void)hov::launch::load_stack(file);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }

 private:
  fs::path dir_;
};

/// The ConfigError `action` throws; "no error" when it throws none.
std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

/// Sets (or, with nullopt, unsets) an environment variable for the scope of one test.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::optional<std::string>& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) {
      ::setenv(name, value->c_str(), 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

const ComponentSpec& component(const Stack& stack, const std::string& name) {
  const ComponentSpec* c = stack.find(name);
  if (!c) throw std::runtime_error("no component " + name);
  return *c;
}

constexpr const char* kTwoComponents =
    "  - name: a\n"
    "    program: ./fake_node.sh\n"
    "  - name: b\n"
    "    program: ./fake_node.sh\n";

// The node options every component of a stack with the defaults gets, after its config.
const Args kDefaultNodeOptions{"--domain", "0", "--vehicle-id", "1", "--mode", "lockstep", "--log-level", "info"};

Args concat(std::initializer_list<Args> parts) {
  Args out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// ---------------------------------------------------------------- stack files: values

TEST(LaunchStack, AMinimalFileGetsTheDocumentedDefaults) {
  // Every optional key of deploy/stacks/README.md has the default the README gives, and the
  // file's paths are absolute.
  LaunchDir dir;
  const Stack s = dir.load("s.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n");
  EXPECT_EQ(s.name, "x");
  EXPECT_EQ(s.domain, 0);
  EXPECT_EQ(s.mode, "lockstep");
  EXPECT_EQ(s.vehicle_id, 1);
  EXPECT_EQ(s.scenario, dir.path("scenario.yaml"));
  EXPECT_EQ(s.log_level, "info");
  EXPECT_DOUBLE_EQ(s.stop_timeout, 5.0);
  EXPECT_DOUBLE_EQ(s.finish_timeout, 30.0);
  ASSERT_EQ(s.hosts.size(), 1u);
  EXPECT_EQ(s.hosts[0].name, "local");
  EXPECT_EQ(s.hosts[0].kind, HostKind::local);
  EXPECT_FALSE(s.has_hosts());
  EXPECT_FALSE(s.security);
  EXPECT_TRUE(s.discovery_servers.empty());
  ASSERT_EQ(s.components.size(), 1u);
  const ComponentSpec& a = s.components[0];
  EXPECT_EQ(a.name, "a");
  EXPECT_EQ(a.program, "./fake_node.sh");
  EXPECT_TRUE(a.program_path.empty());  // resolve_programs() sets it
  EXPECT_FALSE(a.config);
  EXPECT_TRUE(a.args.empty());
  EXPECT_EQ(a.restart, hov::launch::Restart::never);
  EXPECT_EQ(a.max_restarts, 3);
  EXPECT_DOUBLE_EQ(a.restart_delay, 1.0);
  EXPECT_FALSE(a.ends_stack);
  EXPECT_EQ(a.finish, hov::launch::Finish::stop);
  EXPECT_TRUE(a.enabled);
  EXPECT_TRUE(a.selected);
  EXPECT_EQ(a.host, "local");
  EXPECT_EQ(a.identity, "a");
  EXPECT_FALSE(a.server);
}

TEST(LaunchStack, EveryKeyIsReadAndEveryPlaceIsNamed) {
  // The values of every key reach the Stack, and the places later errors name (the component,
  // its program, host and identity, the name, the components list) carry the right lines.
  LaunchDir dir;
  const fs::path file = dir.write("s.yaml",
                                  "name: full\n"                            // 1
                                  "domain: 7\n"                             // 2
                                  "mode: realtime\n"                        // 3
                                  "vehicle_id: 3\n"                         // 4
                                  "scenario: scenario.yaml\n"               // 5
                                  "log_level: debug\n"                      // 6
                                  "stop_timeout: 2.5\n"                     // 7
                                  "finish_timeout: 40\n"                    // 8
                                  "components:\n"                           // 9
                                  "  - name: vehicle\n"                     // 10
                                  "    program: ./fake_node.sh\n"           // 11
                                  "    config: node.yaml\n"                 // 12
                                  "    args: [--name, vehicle, \"two words\"]\n"
                                  "    ends_stack: true\n"                  // 14
                                  "  - name: monitor\n"                     // 15
                                  "    program: hov_monitor\n"              // 16
                                  "    restart: on-failure\n"               // 17
                                  "    max_restarts: 5\n"                   // 18
                                  "    restart_delay: 0.05\n"               // 19
                                  "    finish: wait\n"                      // 20
                                  "    identity: mon.1\n"                   // 21
                                  "  - name: spare\n"                       // 22
                                  "    program: ./fake_node.sh\n"           // 23
                                  "    restart: always\n"                   // 24
                                  "    enabled: false\n");                  // 25
  const Stack s = hov::launch::load_stack(file);
  const std::string f = file.string();
  EXPECT_EQ(s.name, "full");
  EXPECT_EQ(s.name_where, f + ": name (line 1)");
  EXPECT_EQ(s.domain, 7);
  EXPECT_EQ(s.mode, "realtime");
  EXPECT_EQ(s.vehicle_id, 3);
  EXPECT_EQ(s.log_level, "debug");
  EXPECT_DOUBLE_EQ(s.stop_timeout, 2.5);
  EXPECT_DOUBLE_EQ(s.finish_timeout, 40.0);
  EXPECT_EQ(s.components_where, f + ": components (line 10)");
  ASSERT_EQ(s.components.size(), 3u);
  const ComponentSpec& v = s.components[0];
  EXPECT_EQ(v.config, dir.path("node.yaml"));
  EXPECT_EQ(v.args, (Args{"--name", "vehicle", "two words"}));
  EXPECT_TRUE(v.ends_stack);
  EXPECT_EQ(v.where, f + ": components[0] (line 10)");
  EXPECT_EQ(v.program_where, f + ": components[0].program (line 11)");
  const ComponentSpec& m = s.components[1];
  EXPECT_EQ(m.program, "hov_monitor");
  EXPECT_EQ(m.restart, hov::launch::Restart::on_failure);
  EXPECT_EQ(m.max_restarts, 5);
  EXPECT_DOUBLE_EQ(m.restart_delay, 0.05);
  EXPECT_EQ(m.finish, hov::launch::Finish::wait);
  EXPECT_EQ(m.identity, "mon.1");
  EXPECT_EQ(m.identity_where, f + ": components[1].identity (line 21)");
  const ComponentSpec& sp = s.components[2];
  EXPECT_EQ(sp.restart, hov::launch::Restart::always);
  EXPECT_FALSE(sp.enabled);
  EXPECT_FALSE(sp.selected);
  EXPECT_EQ(std::string(hov::launch::to_string(sp.restart)), "always");
  EXPECT_EQ(std::string(hov::launch::to_string(m.restart)), "on-failure");
  EXPECT_EQ(std::string(hov::launch::to_string(v.restart)), "never");
}

TEST(LaunchStack, ArgsAreTheTextAsWritten) {
  // A list element is passed on as the file spells it: no YAML number or boolean conversion.
  LaunchDir dir;
  const Stack s = dir.load("s.yaml",
                           "name: x\nscenario: scenario.yaml\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n"
                           "    args: [--rate, 0.10, \"010\", yes, '', \"it's\", \"--csv=/tmp/a b.csv\"]\n");
  EXPECT_EQ(s.components[0].args, (Args{"--rate", "0.10", "010", "yes", "", "it's", "--csv=/tmp/a b.csv"}));
}

// ---------------------------------------------------------------- stack files: errors

struct BadFile {
  const char* what;
  std::string text;
  std::string error;  ///< after "FILE: "
};

void expect_errors(const LaunchDir& dir, const std::vector<BadFile>& cases) {
  int i = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string name = "bad_" + std::to_string(i++) + ".yaml";
    EXPECT_EQ(dir.error(name, c.text), dir.str(name) + ": " + c.error);
  }
}

TEST(LaunchStackErrors, TopLevelMistakesNameTheFileTheKeyAndTheLine) {
  // The stack file's own keys: missing, misspelt, out of range, unknown values, files that are
  // not there, syntax errors.
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\n";
  expect_errors(
      dir,
      {
          {"missing components", head, "components (line 1): missing required key"},
          {"unknown key", head + "domian: 3\ncomponents:\n" + kTwoComponents,
           "domian (line 3): unknown key; known keys here: components, discovery, domain, finish_timeout, hosts, "
           "log_level, mode, name, scenario, security, spare_participants, startup_timeout, stop_timeout, vehicle_id"},
          {"bad mode", head + "mode: fast\ncomponents:\n" + kTwoComponents,
           "mode (line 3): unknown value 'fast'; expected one of: lockstep, realtime"},
          {"missing scenario file", "name: x\nscenario: nope.yaml\ncomponents:\n" + std::string(kTwoComponents),
           "scenario (line 2): no such file: " + dir.str("nope.yaml")},
          {"scenario is a directory", "name: x\nscenario: bin\ncomponents:\n" + std::string(kTwoComponents),
           "scenario (line 2): is a directory, expected a file: " + dir.str("bin")},
          {"empty components", head + "components: []", "components (line 3): expected at least one component"},
          {"components not a list", head + "components: {a: 1}", "components (line 3): expected a list of components"},
          {"domain out of range", head + "domain: 300\ncomponents:\n" + kTwoComponents,
           "domain (line 3): value 300 out of range [0, 232]"},
          {"empty name", "name: ''\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents),
           "name (line 1): empty name"},
          {"YAML syntax", "name: [x\n", "line 2: YAML syntax error: end of sequence flow not found"},
      });
  EXPECT_EQ(error_of([&] { (void)hov::launch::load_stack(dir.path("absent.yaml")); }),
            dir.str("absent.yaml") + ": cannot open file (no such file)");
}

TEST(LaunchStackErrors, ComponentMistakesNameTheComponentsKeyAndLine) {
  // A component's keys: misspelt, bad values, duplicates, reserved and invalid names, a config
  // file that is not there.
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\ncomponents:\n";
  expect_errors(
      dir,
      {
          {"duplicate name", head + kTwoComponents + "  - name: a\n    program: ./fake_node.sh\n",
           "components[2].name (line 8): duplicate component name 'a' (also components[0])"},
          {"unknown component key", head + kTwoComponents + "    restrat: always\n",
           "components[1].restrat (line 8): unknown key; known keys here: args, config, enabled, ends_stack, finish, "
           "host, identity, max_restarts, name, program, realtime, restart, restart_delay, starved_exit, watchdog"},
          {"bad restart", head + kTwoComponents + "    restart: sometimes\n",
           "components[1].restart (line 8): unknown value 'sometimes'; expected one of: never, on-failure, always"},
          {"args not a list", head + kTwoComponents + "    args: --x 1\n",
           "components[1].args (line 8): expected a list of strings, e.g. [\"--csv\", \"out.csv\"]"},
          {"args element a list", head + kTwoComponents + "    args: [--x, [1]]\n",
           "components[1].args[1] (line 8): expected a string, got a list or mapping"},
          {"bad name", head + "  - name: Vehicle\n    program: ./fake_node.sh\n",
           "components[0].name (line 4): invalid name 'Vehicle'; use lower-case letters, digits and '_'"},
          {"reserved name", head + "  - name: launch\n    program: ./fake_node.sh\n",
           "components[0].name (line 4): 'launch' is reserved for the launcher's own log lines"},
          {"missing program", head + "  - name: a\n", "components[0].program (line 4): missing required key"},
          {"empty program", head + "  - name: a\n    program: ''\n", "components[0].program (line 5): empty program"},
          {"not a mapping", head + "  - just_a_name\n",
           "components[0] (line 4): expected a mapping with at least name and program"},
          {"missing config file", head + kTwoComponents + "    config: missing.yaml\n",
           "components[1].config (line 8): no such file: " + dir.str("missing.yaml")},
          {"bad identity", head + "  - name: a\n    program: ./fake_node.sh\n    identity: ../x\n",
           "components[0].identity (line 6): invalid identity '../x'; use letters, digits, '_', '.' and '-'"},
          {"max_restarts negative", head + "  - name: a\n    program: ./fake_node.sh\n    max_restarts: -1\n",
           "components[0].max_restarts (line 6): value -1 out of range [0, 1000000]"},
      });
}

// ---------------------------------------------------------------- the launcher's options

TEST(LaunchOptions, OnlySelectsTheNamedComponentsAndTheDiscoveryServers) {
  // --only overrides enabled: false, deselects the others, keeps every discovery server, and an
  // unknown name is an error naming the components list and listing the components.
  LaunchDir dir;
  const std::string file = "name: x\nscenario: scenario.yaml\ndiscovery:\n  servers:\n    - {port: 11811}\n"
                           "components:\n" + std::string(kTwoComponents) +
                           "  - name: c\n    program: ./fake_node.sh\n    enabled: false\n";
  Stack s = dir.load("s.yaml", file);
  hov::launch::select_only(s, {"c"});
  EXPECT_TRUE(component(s, "discovery_server_0").selected);
  EXPECT_FALSE(component(s, "a").selected);
  EXPECT_FALSE(component(s, "b").selected);
  EXPECT_TRUE(component(s, "c").selected);
  Stack t = dir.load("t.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents));
  EXPECT_EQ(error_of([&] { hov::launch::select_only(t, {"a", "ghost"}); }),
            dir.str("t.yaml") + ": components (line 4): --only names 'ghost', which is not a component of this stack "
                                "(components: a, b)");
}

TEST(LaunchOptions, ArgAppendsInOrderAfterTheFilesArgs) {
  // --arg NAME=ARG appends ARG (everything after the first '=', which may be empty or contain
  // '=') to NAME's args, in command-line order.
  LaunchDir dir;
  Stack s = dir.load("s.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n"
                               "    args: [--first]\n  - name: b\n    program: ./fake_node.sh\n");
  hov::launch::append_args(s, {"a=--csv=/tmp/x.csv", "b=one", "a=a b", "a="});
  EXPECT_EQ(component(s, "a").args, (Args{"--first", "--csv=/tmp/x.csv", "a b", ""}));
  EXPECT_EQ(component(s, "b").args, (Args{"one"}));
}

TEST(LaunchOptions, BadArgsAreErrors) {
  // An --arg without NAME= and one naming no component are errors; the latter names the
  // components list and the components.
  LaunchDir dir;
  Stack s = dir.load("s.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents));
  EXPECT_EQ(error_of([&] { hov::launch::append_args(s, {"a"}); }),
            "--arg a: expected NAME=ARG, e.g. --arg monitor=--csv=out.csv");
  EXPECT_EQ(error_of([&] { hov::launch::append_args(s, {"=x"}); }),
            "--arg =x: expected NAME=ARG, e.g. --arg monitor=--csv=out.csv");
  EXPECT_EQ(error_of([&] { hov::launch::append_args(s, {"ghost=--x"}); }),
            dir.str("s.yaml") + ": components (line 4): --arg names 'ghost', which is not a component of this stack "
                                "(components: a, b)");
}

TEST(LaunchOptions, AStackWithOnlyServersSelectedIsAnError) {
  // Discovery servers alone are no run: with every component disabled it is an error naming the
  // components list; one selected component is enough.
  LaunchDir dir;
  Stack s = dir.load("s.yaml", "name: x\nscenario: scenario.yaml\ndiscovery:\n  servers:\n    - {port: 11811}\n"
                               "components:\n  - name: a\n    program: ./fake_node.sh\n    enabled: false\n");
  EXPECT_EQ(error_of([&] { hov::launch::require_selected(s); }),
            dir.str("s.yaml") + ": components (line 7): no component is enabled");
  hov::launch::select_only(s, {"a"});
  EXPECT_EQ(error_of([&] { hov::launch::require_selected(s); }), "no error");
}

// ---------------------------------------------------------------- programs

TEST(LaunchPrograms, PathDirectoriesSplitPathWithEmptyEntriesAsDot) {
  // $PATH splits at ':'; an empty entry (leading, trailing, doubled) is the working directory;
  // no $PATH is no directory.
  {
    ScopedEnv path("PATH", "/a::/b:");
    EXPECT_EQ(hov::launch::path_directories(), (std::vector<fs::path>{"/a", ".", "/b", "."}));
  }
  {
    ScopedEnv path("PATH", "");
    EXPECT_EQ(hov::launch::path_directories(), (std::vector<fs::path>{"."}));
  }
  {
    ScopedEnv path("PATH", std::nullopt);
    EXPECT_TRUE(hov::launch::path_directories().empty());
  }
}

TEST(LaunchPrograms, FindExecutableTakesTheFirstExecutableRegularFile) {
  // Directories are searched in order; a file without the execute bit and a directory of the
  // name are skipped; the result is absolute and normalised; none is an empty path.
  LaunchDir dir;
  fs::create_directories(dir.path("one/tool"));  // a directory named like the program
  fs::create_directories(dir.path("two"));
  fs::create_directories(dir.path("three"));
  fs::create_directories(dir.path("four"));
  dir.write("two/tool", "not executable\n");
  dir.write("three/tool", "#!/bin/sh\n", true);
  dir.write("four/tool", "#!/bin/sh\n", true);
  const std::vector<fs::path> dirs{dir.path("one"), dir.path("two"), dir.path("four") / ".." / "three", dir.path("four")};
  EXPECT_EQ(hov::launch::find_executable("tool", dirs), dir.path("three/tool"));
  EXPECT_EQ(hov::launch::find_executable("tool", {dir.path("four")}), dir.path("four/tool"));
  EXPECT_EQ(hov::launch::find_executable("absent", dirs), fs::path());
  EXPECT_EQ(hov::launch::find_executable("tool", {}), fs::path());
}

TEST(LaunchPrograms, BareNamesAreLookedUpInTheOwnDirectoryThenPath) {
  // A bare program name is found in the launcher's own directory before $PATH, and in $PATH
  // when it is not there; a name with a '/' is relative to the stack file's directory.
  LaunchDir dir;
  fs::create_directories(dir.path("own"));
  fs::create_directories(dir.path("path"));
  dir.write("own/hov_tool", "#!/bin/sh\n", true);
  dir.write("path/hov_tool", "#!/bin/sh\n", true);
  dir.write("path/hov_path_tool", "#!/bin/sh\n", true);
  ScopedEnv path("PATH", dir.str("path"));
  Stack s = dir.load("s.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n"
                               "  - name: own\n    program: hov_tool\n"
                               "  - name: pathy\n    program: hov_path_tool\n"
                               "  - name: relative\n    program: ./bin/../fake_node.sh\n");
  EXPECT_TRUE(hov::launch::resolve_programs(s, dir.path("own")).empty());
  EXPECT_EQ(component(s, "own").program_path, dir.path("own/hov_tool"));
  EXPECT_EQ(component(s, "pathy").program_path, dir.path("path/hov_path_tool"));
  EXPECT_EQ(component(s, "relative").program_path, dir.path("fake_node.sh"));
}

TEST(LaunchPrograms, MissingAndNonExecutableProgramsAreNamedByTheirKey) {
  // Every selected component whose program cannot run is reported (not only the first), naming
  // its program key; a component that is not selected is not looked at; the discovery server's
  // program is looked up like any bare name, with the package that has it.
  LaunchDir dir;
  fs::create_directories(dir.path("empty"));
  ScopedEnv path("PATH", dir.str("empty"));
  const fs::path file = dir.write("s.yaml",
                                  "name: x\n"
                                  "scenario: scenario.yaml\n"
                                  "components:\n"
                                  "  - name: a\n"
                                  "    program: hov_does_not_exist_anywhere\n"  // 5
                                  "  - name: b\n"
                                  "    program: ./nope.sh\n"                    // 7
                                  "  - name: c\n"
                                  "    program: ./node.yaml\n"                  // 9
                                  "  - name: d\n"
                                  "    program: ./nope_too.sh\n"
                                  "    enabled: false\n");
  const std::string f = file.string();
  Stack s = hov::launch::load_stack(file);
  std::vector<std::string> messages;
  for (const auto& e : hov::launch::resolve_programs(s, dir.path("own"))) messages.push_back(e.message);
  EXPECT_EQ(messages, (Args{f + ": components[0].program (line 5): program 'hov_does_not_exist_anywhere' not found in " +
                                dir.str("own") + " or $PATH",
                            f + ": components[1].program (line 7): program not found: " + dir.str("nope.sh"),
                            f + ": components[2].program (line 9): not an executable file: " + dir.str("node.yaml")}));
  // Without an own directory only $PATH is named; the discovery server names its package.
  Stack t = dir.load("t.yaml", "name: x\nscenario: scenario.yaml\n"
                               "discovery:\n  servers:\n    - {port: 11811}\n"  // line 5
                               "components:\n  - name: a\n    program: hov_x\n");
  messages.clear();
  for (const auto& e : hov::launch::resolve_programs(t, {})) messages.push_back(e.message);
  EXPECT_EQ(messages, (Args{dir.str("t.yaml") + ": discovery.servers[0] (line 5): program 'fast-discovery-server' not "
                                                "found in $PATH (Debian package fastdds-tools)",
                            dir.str("t.yaml") + ": components[0].program (line 8): program 'hov_x' not found in $PATH"}));
}

// ---------------------------------------------------------------- quoting

TEST(LaunchQuoting, ShellQuoteLeavesPlainWordsAndQuotesTheRest) {
  // Words of [A-Za-z0-9_@%+=:,./-] stay as they are; anything else is single-quoted, a single
  // quote written '\'' ; the empty word is ''.
  EXPECT_EQ(hov::launch::shell_quote("--csv=/tmp/a_b-1.csv"), "--csv=/tmp/a_b-1.csv");
  EXPECT_EQ(hov::launch::shell_quote("user@host:50%,+x"), "user@host:50%,+x");
  EXPECT_EQ(hov::launch::shell_quote(""), "''");
  EXPECT_EQ(hov::launch::shell_quote("two words"), "'two words'");
  EXPECT_EQ(hov::launch::shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(hov::launch::shell_quote("$HOME"), "'$HOME'");
  EXPECT_EQ(hov::launch::shell_quote("a*b"), "'a*b'");
  EXPECT_EQ(hov::launch::shell_quote("line\nbreak"), "'line\nbreak'");
  EXPECT_EQ(hov::launch::shell_join({"prog", "a b", "", "c"}), "prog 'a b' '' c");
  EXPECT_EQ(hov::launch::shell_join({}), "");
}

// ---------------------------------------------------------------- the dry run's text

TEST(LaunchDryRun, PoliciesAreDescribedInOneLine) {
  // The policy line of the dry run: restart never alone; with restarts their budget and delay;
  // then ends_stack and finish wait.
  ComponentSpec c;
  EXPECT_EQ(hov::launch::describe_policy(c), "restart never");
  c.restart = hov::launch::Restart::on_failure;
  c.restart_delay = 0.05;
  c.ends_stack = true;
  EXPECT_EQ(hov::launch::describe_policy(c), "restart on-failure, max_restarts 3, restart_delay 0.05 s, ends_stack");
  c.restart = hov::launch::Restart::always;
  c.max_restarts = 5;
  c.restart_delay = 1;
  c.ends_stack = false;
  c.finish = hov::launch::Finish::wait;
  EXPECT_EQ(hov::launch::describe_policy(c), "restart always, max_restarts 5, restart_delay 1 s, finish wait");
}

TEST(LaunchDryRun, HostsAreListedAndEveryCommandHasItsWrapper) {
  // With `hosts`: the host lines, then for every component its host, policy and command (netns
  // hosts wrapped in ip netns exec, --interface where the host has an address); a component that
  // is not selected says why.
  LaunchDir dir;
  Stack s = dir.resolved("hosts.yaml",
                         "name: hosts_test\nscenario: scenario.yaml\n"
                         "hosts:\n"
                         "  vehicle_pc: {netns: hovh1, address: 10.77.0.1}\n"
                         "  ship_pc: {address: 127.0.0.1}\n"
                         "  bare_ns: {netns: hovh2}\n"
                         "components:\n"
                         "  - {name: vehicle, host: vehicle_pc, program: ./fake_node.sh, args: [--name, vehicle]}\n"
                         "  - {name: ship, host: ship_pc, program: ./fake_node.sh, args: [--name, ship]}\n"
                         "  - {name: plain, program: ./fake_node.sh, args: [--name, plain]}\n"
                         "  - {name: bare, host: bare_ns, program: ./fake_node.sh, args: [--name, bare]}\n"
                         "  - {name: explicit, host: local, program: ./fake_node.sh, enabled: false}\n");
  s.ip_program = "/usr/sbin/ip";
  const std::string fx = dir.str("fake_node.sh");
  const std::string opts = "--scenario " + dir.str("scenario.yaml") + " --domain 0 --vehicle-id 1 --mode lockstep --log-level info";
  EXPECT_EQ(hov::launch::dry_run_text(s, false),
            "# stack hosts_test (" + dir.str("hosts.yaml") + "): domain 0, mode lockstep, vehicle_id 1, log_level info\n"
            "# host local: this computer\n"
            "# host vehicle_pc: netns hovh1, address 10.77.0.1\n"
            "# host ship_pc: this computer, address 127.0.0.1\n"
            "# host bare_ns: netns hovh2\n"
            "# vehicle on vehicle_pc\n"
            "# vehicle: restart never\n"
            "/usr/sbin/ip netns exec hovh1 " + fx + " " + opts + " --interface 10.77.0.1 --name vehicle\n"
            "# ship on ship_pc\n"
            "# ship: restart never\n" +
            fx + " " + opts + " --interface 127.0.0.1 --name ship\n"
            "# plain on local\n"
            "# plain: restart never\n" +
            fx + " " + opts + " --name plain\n"
            "# bare on bare_ns\n"
            "# bare: restart never\n"
            "/usr/sbin/ip netns exec hovh2 " + fx + " " + opts + " --name bare\n"
            "# explicit: not started (enabled: false)\n");
  // --only: the others are "not in --only" (and the programs are resolved for what is selected).
  hov::launch::select_only(s, {"explicit"});
  ASSERT_TRUE(hov::launch::resolve_programs(s, dir.path("bin")).empty());
  EXPECT_EQ(hov::launch::dry_run_text(s, true),
            "# stack hosts_test (" + dir.str("hosts.yaml") + "): domain 0, mode lockstep, vehicle_id 1, log_level info\n"
            "# host local: this computer\n"
            "# host vehicle_pc: netns hovh1, address 10.77.0.1\n"
            "# host ship_pc: this computer, address 127.0.0.1\n"
            "# host bare_ns: netns hovh2\n"
            "# vehicle: not started (not in --only)\n"
            "# ship: not started (not in --only)\n"
            "# plain: not started (not in --only)\n"
            "# bare: not started (not in --only)\n"
            "# explicit on local\n"
            "# explicit: restart never\n" +
            fx + " " + opts + "\n");
}

TEST(LaunchDryRun, WithoutHostsThereAreNoHostLines) {
  // A stack without `hosts`: no host lines and no "on HOST" lines, only policy and command.
  LaunchDir dir;
  const Stack s = dir.resolved("s.yaml", "name: one\ndomain: 4\nscenario: scenario.yaml\ncomponents:\n"
                                         "  - {name: a, program: ./fake_node.sh, args: [\"x y\"], ends_stack: true}\n");
  EXPECT_EQ(hov::launch::dry_run_text(s, false),
            "# stack one (" + dir.str("s.yaml") + "): domain 4, mode lockstep, vehicle_id 1, log_level info\n"
            "# a: restart never, ends_stack\n" +
            dir.str("fake_node.sh") + " --scenario " + dir.str("scenario.yaml") +
            " --domain 4 --vehicle-id 1 --mode lockstep --log-level info 'x y'\n");
}

// ---------------------------------------------------------------- hosts

TEST(LaunchHosts, HostsAreReadInFileOrderAfterTheImplicitLocalHost) {
  // hosts[0] is "local"; the file's hosts follow in file order with their kind, namespace or ssh
  // destination, options, address and paths (trailing slashes dropped); describe_host says it.
  LaunchDir dir;
  const Stack s = dir.load("s.yaml",
                           "name: x\nscenario: scenario.yaml\n"
                           "hosts:\n"
                           "  zeta: {netns: hovh1, address: 10.77.0.1}\n"
                           "  alpha: {ssh: hov@192.168.10.2, address: 192.168.10.2, ssh_options: [-p, \"2222\"],"
                           " paths: {/work/main/: /opt/hov/, /: /srv}}\n"
                           "  named_local: {address: 127.0.0.1}\n"
                           "components:\n  - {name: a, program: ./fake_node.sh, host: alpha}\n");
  ASSERT_EQ(s.hosts.size(), 4u);
  EXPECT_TRUE(s.has_hosts());
  EXPECT_EQ(s.hosts[0].name, "local");
  const Host& zeta = s.hosts[1];
  EXPECT_EQ(zeta.name, "zeta");
  EXPECT_EQ(zeta.kind, HostKind::netns);
  EXPECT_EQ(zeta.netns, "hovh1");
  EXPECT_EQ(zeta.address, "10.77.0.1");
  EXPECT_EQ(zeta.kind_where, dir.str("s.yaml") + ": hosts.zeta.netns (line 4)");
  const Host& alpha = s.hosts[2];
  EXPECT_EQ(alpha.kind, HostKind::ssh);
  EXPECT_EQ(alpha.ssh, "hov@192.168.10.2");
  EXPECT_EQ(alpha.ssh_options, (Args{"-p", "2222"}));
  EXPECT_EQ(alpha.paths, (std::vector<std::pair<std::string, std::string>>{{"/work/main", "/opt/hov"}, {"/", "/srv"}}));
  EXPECT_EQ(s.hosts[3].kind, HostKind::local);
  EXPECT_EQ(&s.host_of(component(s, "a")), &alpha);
  EXPECT_EQ(hov::launch::describe_host(s.hosts[0]), "this computer");
  EXPECT_EQ(hov::launch::describe_host(zeta), "netns hovh1, address 10.77.0.1");
  EXPECT_EQ(hov::launch::describe_host(alpha),
            "ssh hov@192.168.10.2, address 192.168.10.2, path /work/main -> /opt/hov, path / -> /srv");
  EXPECT_EQ(hov::launch::describe_host(s.hosts[3]), "this computer, address 127.0.0.1");
  EXPECT_EQ(hov::launch::host_names(s.hosts), "local, zeta, alpha, named_local");
}

TEST(LaunchHosts, HostMistakesNameTheKeyAndTheLine) {
  // Every mistake in `hosts` or in a component's `host` is an error naming the file, the key and
  // the line (the cases of deploy/stacks/README.md, "Hosts").
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\n";
  const std::string one = "components:\n  - name: a\n    program: ./fake_node.sh\n";
  expect_errors(
      dir,
      {
          {"unknown host",
           head + "hosts:\n  vehicle_pc: {netns: hovh1}\n  control_pc: {ssh: pc2}\ncomponents:\n  - name: a\n"
                  "    program: ./fake_node.sh\n  - name: b\n    host: vehicle_cp\n    program: ./fake_node.sh\n",
           "components[1].host (line 10): unknown host 'vehicle_cp'; hosts: local, vehicle_pc, control_pc"},
          {"unknown host, no hosts", head + "components:\n  - name: a\n    host: pc1\n    program: ./fake_node.sh\n",
           "components[0].host (line 5): unknown host 'pc1'; hosts: local (define others in the stack's `hosts` "
           "mapping)"},
          {"netns and ssh", head + "hosts:\n  pc:\n    netns: hovh1\n    ssh: hov@pc\n" + one,
           "hosts.pc (line 5): has both netns and ssh; a host is either a network namespace on this computer (netns) "
           "or another computer (ssh)"},
          {"unknown host key", head + "hosts:\n  pc: {netns: hovh1, adress: 10.77.0.1}\n" + one,
           "hosts.pc.adress (line 4): unknown key; known keys here: address, netns, paths, ssh, ssh_options"},
          {"bad address", head + "hosts:\n  pc: {netns: hovh1, address: 10.77.0.300}\n" + one,
           "hosts.pc.address (line 4): expected an IPv4 address (e.g. 10.77.0.1), got '10.77.0.300'"},
          {"ssh_options on a netns host", head + "hosts:\n  pc: {netns: hovh1, ssh_options: [-v]}\n" + one,
           "hosts.pc.ssh_options (line 4): only for a host reached by ssh"},
          {"paths on a netns host", head + "hosts:\n  pc: {netns: hovh1, paths: {/a: /b}}\n" + one,
           "hosts.pc.paths (line 4): only for a host reached by ssh"},
          {"relative path prefix", head + "hosts:\n  pc: {ssh: pc, paths: {build: /opt/hov}}\n" + one,
           "hosts.pc.paths.build (line 4): expected an absolute local path prefix, got 'build'"},
          {"relative remote path", head + "hosts:\n  pc: {ssh: pc, paths: {/build: opt}}\n" + one,
           "hosts.pc.paths./build (line 4): expected an absolute remote path, got 'opt'"},
          {"host named local", head + "hosts:\n  local: {address: 127.0.0.1}\n" + one,
           "hosts.local (line 4): 'local' is the launcher's own computer (the host of a component without `host`); "
           "give this host another name"},
          {"bad host name", head + "hosts:\n  Big: {address: 127.0.0.1}\n" + one,
           "hosts.Big (line 4): invalid host name 'Big'; use lower-case letters, digits, '_' and '-'"},
          {"bad namespace name", head + "hosts:\n  pc: {netns: a/b}\n" + one,
           "hosts.pc.netns (line 4): invalid network namespace name 'a/b'; use letters, digits, '_', '.' and '-'"},
          {"bad ssh destination", head + "hosts:\n  pc: {ssh: -oProxyCommand=x}\n" + one,
           "hosts.pc.ssh (line 4): invalid ssh destination '-oProxyCommand=x'; expected USER@HOST or HOST"},
          {"empty hosts", head + "hosts: {}\n" + one, "hosts (line 3): expected at least one host (or no `hosts` key)"},
      });
}

// ---------------------------------------------------------------- command lines

TEST(LaunchCommand, ALocalComponentGetsTheNodeOptionsThenItsArgs) {
  // program, --scenario, --config, --domain, --vehicle-id, --mode, --log-level, then the file's
  // args and the --arg values; on the local host the launcher runs exactly that.
  LaunchDir dir;
  Stack s = dir.resolved("s.yaml", "name: x\ndomain: 7\nmode: realtime\nvehicle_id: 3\nlog_level: debug\n"
                                   "scenario: scenario.yaml\ncomponents:\n"
                                   "  - {name: vehicle, program: ./fake_node.sh, config: node.yaml,"
                                   " args: [--name, vehicle, \"two words\"]}\n"
                                   "  - {name: ctl, program: ./fake_node.sh}\n");
  hov::launch::append_args(s, {"vehicle=--csv=/tmp/x.csv"});
  const Args expected{dir.str("fake_node.sh"), "--scenario", dir.str("scenario.yaml"), "--config", dir.str("node.yaml"),
                      "--domain", "7", "--vehicle-id", "3", "--mode", "realtime", "--log-level", "debug",
                      "--name", "vehicle", "two words", "--csv=/tmp/x.csv"};
  EXPECT_EQ(s.program_command(component(s, "vehicle")), expected);
  EXPECT_EQ(s.command(component(s, "vehicle")), expected);
  EXPECT_EQ(s.command(component(s, "ctl")),
            (Args{dir.str("fake_node.sh"), "--scenario", dir.str("scenario.yaml"), "--domain", "7", "--vehicle-id", "3",
                  "--mode", "realtime", "--log-level", "debug"}));
  // Before resolve_programs() the program is as written.
  const Stack raw = dir.load("raw.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n  - {name: a, program: hov_x}\n");
  EXPECT_EQ(raw.command(raw.components[0]).front(), "hov_x");
}

TEST(LaunchCommand, ANetnsHostWrapsTheCommandInIpNetnsExec) {
  // A test host's component runs under `IP netns exec NAME` with the resolved ip, gets
  // --interface ADDRESS when the host has an address, and keeps local paths.
  LaunchDir dir;
  Stack s = dir.resolved("s.yaml", "name: x\nscenario: scenario.yaml\n"
                                   "hosts:\n  vehicle_pc: {netns: hovh1, address: 10.77.0.1}\n  bare_ns: {netns: hovh2}\n"
                                   "components:\n"
                                   "  - {name: vehicle, host: vehicle_pc, program: ./fake_node.sh, args: [--name, vehicle]}\n"
                                   "  - {name: bare, host: bare_ns, program: ./fake_node.sh}\n");
  s.ip_program = "/usr/sbin/ip";
  const Args program = concat({{dir.str("fake_node.sh"), "--scenario", dir.str("scenario.yaml")}, kDefaultNodeOptions});
  EXPECT_EQ(s.program_command(component(s, "vehicle")), concat({program, {"--interface", "10.77.0.1", "--name", "vehicle"}}));
  EXPECT_EQ(s.command(component(s, "vehicle")),
            concat({{"/usr/sbin/ip", "netns", "exec", "hovh1"}, program, {"--interface", "10.77.0.1", "--name", "vehicle"}}));
  EXPECT_EQ(s.command(component(s, "bare")), concat({{"/usr/sbin/ip", "netns", "exec", "hovh2"}, program}));
  EXPECT_EQ(hov::launch::interface_args(s.hosts[2]), Args{});
}

TEST(LaunchCommand, AnSshHostGetsOneRemoteCommandWithPathsRewrittenAndTheEnvironment) {
  // ssh -o BatchMode=yes -tt OPTIONS... DEST -- 'exec env VAR=... PROGRAM ARGS...': every path
  // under a `paths` prefix rewritten (longest prefix, at a '/' boundary, also after --opt=),
  // relative ones and the ssh options (the local client's) unchanged, the profiles file passed on
  // absolute and rewritten, each word shell-quoted for the remote shell.
  LaunchDir dir;
  const std::string t = dir.str(), fx = dir.str("fx");
  fs::create_directories(dir.path("fx"));
  dir.write("fx/scenario.yaml", "name: s\n");
  dir.write("fx/node.yaml", "vehicle_id: 1\n");
  dir.write("fx/fake_node.sh", "#!/bin/sh\n", true);
  Stack s = dir.resolved("fx/ssh.yaml",
                         "name: ssh_test\nscenario: scenario.yaml\n"
                         "hosts:\n"
                         "  control_pc:\n"
                         "    ssh: hov@192.168.10.2\n"
                         "    address: 192.168.10.2\n"
                         "    ssh_options: [\"-p\", \"2222\", \"-i\", \"" + t + "/key\"]\n"
                         "    paths: {" + t + ": /srv/tmp, " + fx + "/: /opt/hov}\n"
                         "  same_paths: {ssh: pc3}\n"
                         "components:\n"
                         "  - name: ctl\n"
                         "    host: control_pc\n"
                         "    program: ./fake_node.sh\n"
                         "    config: node.yaml\n"
                         "    args: [--name, ctl, \"--csv=" + t + "/out.csv\", \"" + fx + "x/y\", \"it's\", relative/path]\n"
                         "  - name: third\n"
                         "    host: same_paths\n"
                         "    program: ./fake_node.sh\n");
  s.ssh_program = "/usr/bin/ssh";
  hov::launch::append_args(s, {"ctl=--log=" + fx});
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", fx + "/qos.xml");
  // What runs there, with local paths (the --check of a dry run is not run for it).
  EXPECT_EQ(s.program_command(component(s, "ctl")),
            concat({{fx + "/fake_node.sh", "--scenario", fx + "/scenario.yaml", "--config", fx + "/node.yaml"},
                    kDefaultNodeOptions,
                    {"--interface", "192.168.10.2", "--name", "ctl", "--csv=" + t + "/out.csv", fx + "x/y", "it's",
                     "relative/path", "--log=" + fx}}));
  EXPECT_EQ(s.command(component(s, "ctl")),
            (Args{"/usr/bin/ssh", "-o", "BatchMode=yes", "-tt", "-p", "2222", "-i", t + "/key", "hov@192.168.10.2", "--",
                  "exec env FASTRTPS_DEFAULT_PROFILES_FILE=/opt/hov/qos.xml /opt/hov/fake_node.sh --scenario "
                  "/opt/hov/scenario.yaml --config /opt/hov/node.yaml --domain 0 --vehicle-id 1 --mode lockstep "
                  "--log-level info --interface 192.168.10.2 --name ctl --csv=/srv/tmp/out.csv /srv/tmp/fxx/y "
                  "'it'\\''s' relative/path --log=/opt/hov"}));
  // Without paths: the same paths on both computers; without the variable: no env.
  ScopedEnv no_profiles("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
  EXPECT_EQ(s.command(component(s, "third")),
            (Args{"/usr/bin/ssh", "-o", "BatchMode=yes", "-tt", "pc3", "--",
                  "exec " + fx + "/fake_node.sh --scenario " + fx +
                      "/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep --log-level info"}));
}

TEST(LaunchPaths, RewritePathTakesTheLongestPrefixAtAPathBoundary) {
  // Only absolute paths (or --opt=/path) under a prefix change; the longest matching prefix
  // wins; a prefix matches at '/' boundaries only; "/" as local or remote prefix works.
  Host h;
  h.kind = HostKind::ssh;
  h.paths = {{"/work", "/a"}, {"/work/main", "/opt/hov"}};
  EXPECT_EQ(hov::launch::rewrite_path(h, "/work/main/build/bin/x"), "/opt/hov/build/bin/x");
  EXPECT_EQ(hov::launch::rewrite_path(h, "/work/main"), "/opt/hov");
  EXPECT_EQ(hov::launch::rewrite_path(h, "/work/mainly/x"), "/a/mainly/x");
  EXPECT_EQ(hov::launch::rewrite_path(h, "/workshop/x"), "/workshop/x");
  EXPECT_EQ(hov::launch::rewrite_path(h, "--csv=/work/main/a.csv"), "--csv=/opt/hov/a.csv");
  EXPECT_EQ(hov::launch::rewrite_path(h, "--csv=relative/a.csv"), "--csv=relative/a.csv");
  EXPECT_EQ(hov::launch::rewrite_path(h, "x=/work/main"), "x=/work/main");  // not an option
  EXPECT_EQ(hov::launch::rewrite_path(h, "relative/work/main"), "relative/work/main");
  EXPECT_EQ(hov::launch::rewrite_path(h, ""), "");
  Host root;
  root.paths = {{"/", "/opt/remote"}};
  EXPECT_EQ(hov::launch::rewrite_path(root, "/tmp/a b.csv"), "/opt/remote/tmp/a b.csv");
  Host to_root;
  to_root.paths = {{"/work/main", "/"}};
  EXPECT_EQ(hov::launch::rewrite_path(to_root, "/work/main/x"), "/x");
  EXPECT_EQ(hov::launch::rewrite_path(to_root, "/work/main"), "/");
  EXPECT_EQ(hov::launch::rewrite_path(Host{}, "/work/main/x"), "/work/main/x");  // no paths
  EXPECT_EQ(hov::launch::rewrite_paths(h, {"prog", "/work/x", "--o=/work/main/y"}), (Args{"prog", "/a/x", "--o=/opt/hov/y"}));
}

TEST(LaunchEnvironment, TheProfilesFileIsForwardedAbsoluteAndRewritten) {
  // FASTRTPS_DEFAULT_PROFILES_FILE, when set and not empty, is forwarded made absolute (against
  // the working directory) and rewritten for the host; otherwise nothing is forwarded.
  Host h;
  h.paths = {{"/etc/hov", "/opt/etc"}};
  {
    ScopedEnv env("FASTRTPS_DEFAULT_PROFILES_FILE", "/etc/hov/../hov/qos.xml");
    EXPECT_EQ(hov::launch::forwarded_environment(h), (Args{"FASTRTPS_DEFAULT_PROFILES_FILE=/opt/etc/qos.xml"}));
  }
  {
    ScopedEnv env("FASTRTPS_DEFAULT_PROFILES_FILE", "rel/qos.xml");
    EXPECT_EQ(hov::launch::forwarded_environment(Host{}),
              (Args{"FASTRTPS_DEFAULT_PROFILES_FILE=" + (fs::current_path() / "rel/qos.xml").string()}));
  }
  {
    ScopedEnv env("FASTRTPS_DEFAULT_PROFILES_FILE", "");
    EXPECT_TRUE(hov::launch::forwarded_environment(h).empty());
  }
  {
    ScopedEnv env("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
    EXPECT_TRUE(hov::launch::forwarded_environment(h).empty());
  }
}

TEST(LaunchHostPrograms, IpAndSshAreResolvedOnlyWhenASelectedComponentNeedsThem) {
  // ip (netns hosts) and ssh (ssh hosts) are looked up in $PATH; missing, they are errors naming
  // the first selected host that needs them; hosts of unselected components need nothing.
  LaunchDir dir;
  fs::create_directories(dir.path("tools"));
  fs::create_directories(dir.path("empty"));
  dir.write("tools/ip", "#!/bin/sh\n", true);
  dir.write("tools/ssh", "#!/bin/sh\n", true);
  const fs::path file = dir.write("s.yaml", "name: x\nscenario: scenario.yaml\n"
                                            "hosts:\n"
                                            "  vehicle_pc: {netns: hovh1}\n"   // line 4
                                            "  control_pc: {ssh: pc2}\n"       // line 5
                                            "components:\n"
                                            "  - {name: a, host: vehicle_pc, program: ./fake_node.sh}\n"
                                            "  - {name: b, host: control_pc, program: ./fake_node.sh}\n"
                                            "  - {name: c, program: ./fake_node.sh}\n");
  {
    ScopedEnv path("PATH", dir.str("tools"));
    Stack s = hov::launch::load_stack(file);
    EXPECT_TRUE(hov::launch::resolve_host_programs(s).empty());
    EXPECT_EQ(s.ip_program, dir.str("tools/ip"));
    EXPECT_EQ(s.ssh_program, dir.str("tools/ssh"));
  }
  ScopedEnv path("PATH", dir.str("empty"));
  Stack s = hov::launch::load_stack(file);
  std::vector<std::string> messages;
  for (const auto& e : hov::launch::resolve_host_programs(s)) messages.push_back(e.message);
  EXPECT_EQ(messages,
            (Args{file.string() + ": hosts.vehicle_pc.netns (line 4): program 'ip' not found in $PATH (Debian package "
                                  "iproute2; runs `ip netns exec`)",
                  file.string() + ": hosts.control_pc.ssh (line 5): program 'ssh' not found in $PATH (Debian package "
                                  "openssh-client)"}));
  hov::launch::select_only(s, {"c"});
  EXPECT_TRUE(hov::launch::resolve_host_programs(s).empty());
}

TEST(LaunchHostPrograms, AMissingNetworkNamespaceIsNamedOnce) {
  // A selected component on a netns host whose /run/netns/NAME does not exist is an error naming
  // the host's netns key, once per host; unselected components and other hosts are not checked.
  LaunchDir dir;
  const std::string ns = "hov_launch_unit_no_such_ns_" + std::to_string(::getpid());
  const fs::path file = dir.write("s.yaml", "name: x\nscenario: scenario.yaml\n"
                                            "hosts:\n"
                                            "  box: {netns: " + ns + ", address: 10.77.0.9}\n"  // line 4
                                            "  other: {netns: " + ns + "_2}\n"
                                            "components:\n"
                                            "  - {name: a, host: box, program: ./fake_node.sh}\n"
                                            "  - {name: b, host: box, program: ./fake_node.sh}\n"
                                            "  - {name: c, host: other, program: ./fake_node.sh, enabled: false}\n"
                                            "  - {name: d, program: ./fake_node.sh}\n");
  const Stack s = hov::launch::load_stack(file);
  const auto errors = hov::launch::check_namespaces(s);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, file.string() + ": hosts.box.netns (line 4): network namespace '" + ns +
                                   "' does not exist (no /run/netns/" + ns +
                                   "); create it first (ip netns add NAME; test hosts: deploy/netns/test_hosts.sh up N)");
}

// ---------------------------------------------------------------- discovery servers

TEST(LaunchDiscovery, ServersBecomeTheFirstComponentsAndEveryNodeAClient) {
  // discovery.servers[i] is component discovery_server_i (fast-discovery-server -i i -l ADDRESS
  // -p PORT on its host, restart on-failure by default), before the file's components; every
  // other component gets --discovery-server ADDRESS:PORT per server in id order, after
  // --interface and before its args.
  LaunchDir dir;
  Stack s = dir.resolved("d.yaml",
                         "name: discovery_test\nscenario: scenario.yaml\n"
                         "hosts:\n"
                         "  vehicle_pc: {netns: hovh1, address: 10.77.0.1}\n"
                         "  control_pc: {netns: hovh2, address: 10.77.0.2}\n"
                         "discovery:\n"
                         "  servers:\n"
                         "    - {host: vehicle_pc, port: 11811}\n"
                         "    - {host: control_pc, port: 11812, restart: always, restart_delay: 0.5, max_restarts: 5}\n"
                         "components:\n"
                         "  - {name: vehicle, host: vehicle_pc, program: ./fake_node.sh, args: [--name, vehicle]}\n"
                         "  - {name: ctl, host: control_pc, program: ./fake_node.sh, args: [--name, ctl]}\n"
                         "  - {name: monitor, program: ./fake_node.sh, args: [--name, monitor]}\n");
  s.ip_program = "ip";
  std::vector<std::string> names;
  for (const auto& c : s.components) names.push_back(c.name);
  EXPECT_EQ(names, (Args{"discovery_server_0", "discovery_server_1", "vehicle", "ctl", "monitor"}));
  EXPECT_EQ(s.discovery_servers, (Args{"10.77.0.1:11811", "10.77.0.2:11812"}));
  const ComponentSpec& s0 = component(s, "discovery_server_0");
  const ComponentSpec& s1 = component(s, "discovery_server_1");
  ASSERT_TRUE(s0.server && s1.server);
  EXPECT_EQ(s0.program, "fast-discovery-server");
  EXPECT_EQ(s0.host, "vehicle_pc");
  EXPECT_EQ(s0.restart, hov::launch::Restart::on_failure);
  EXPECT_EQ(s0.max_restarts, 3);
  EXPECT_DOUBLE_EQ(s0.restart_delay, 1.0);
  EXPECT_EQ(s0.where, dir.str("d.yaml") + ": discovery.servers[0] (line 8)");
  EXPECT_EQ(s1.restart, hov::launch::Restart::always);
  EXPECT_EQ(s1.max_restarts, 5);
  EXPECT_DOUBLE_EQ(s1.restart_delay, 0.5);
  EXPECT_EQ(hov::launch::discovery_server_args(*s1.server), (Args{"-i", "1", "-l", "10.77.0.2", "-p", "11812"}));
  const std::string server = dir.str("bin/fast-discovery-server");
  EXPECT_EQ(s.command(s0), (Args{"ip", "netns", "exec", "hovh1", server, "-i", "0", "-l", "10.77.0.1", "-p", "11811"}));
  const Args clients{"--discovery-server", "10.77.0.1:11811", "--discovery-server", "10.77.0.2:11812"};
  EXPECT_EQ(hov::launch::discovery_client_args(s), clients);
  const Args program = concat({{dir.str("fake_node.sh"), "--scenario", dir.str("scenario.yaml")}, kDefaultNodeOptions});
  EXPECT_EQ(s.command(component(s, "ctl")),
            concat({{"ip", "netns", "exec", "hovh2"}, program, {"--interface", "10.77.0.2"}, clients, {"--name", "ctl"}}));
  EXPECT_EQ(s.command(component(s, "monitor")), concat({program, clients, {"--name", "monitor"}}));
  // A server's --arg values follow its options; without discovery nobody is a client.
  hov::launch::append_args(s, {"discovery_server_1=-x"});
  EXPECT_EQ(s.program_command(s1), (Args{server, "-i", "1", "-l", "10.77.0.2", "-p", "11812", "-x"}));
  const Stack plain = dir.load("p.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents));
  EXPECT_TRUE(hov::launch::discovery_client_args(plain).empty());
}

TEST(LaunchDiscovery, AServerOnTheLocalHostListensOnLoopback) {
  // A server without `host` (or on host local) listens on 127.0.0.1, port 11811 by default.
  LaunchDir dir;
  const Stack s = dir.load("d.yaml", "name: x\nscenario: scenario.yaml\ndiscovery:\n  servers:\n"
                                     "    - {}\n    - {host: local, port: 14521}\n"
                                     "components:\n  - {name: a, program: ./fake_node.sh}\n");
  EXPECT_EQ(s.discovery_servers, (Args{"127.0.0.1:11811", "127.0.0.1:14521"}));
  EXPECT_EQ(component(s, "discovery_server_0").host, "local");
}

TEST(LaunchDiscovery, ServerMistakesNameTheKeyAndTheLine) {
  // A server on a host without address, two servers on one locator, a component named like a
  // server, and a malformed `discovery` are errors naming the key and the line.
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\n";
  const std::string one = "components:\n  - name: a\n    program: ./fake_node.sh\n";
  expect_errors(
      dir,
      {
          {"server on a host without address",
           head + "hosts:\n  control_pc: {ssh: hov@192.168.10.2}\ndiscovery:\n  servers:\n"
                  "    - {host: control_pc, port: 11811}\n" + one,
           "discovery.servers[0].host (line 7): host 'control_pc' has no address; a discovery server listens on its "
           "host's address: add `address` to hosts.control_pc"},
          {"two servers on one port", head + "discovery:\n  servers:\n    - {port: 11811}\n    - {host: local, port: 11811}\n" + one,
           "discovery.servers[1].port (line 6): discovery server 0 already listens on 127.0.0.1:11811"},
          {"component named like a server",
           head + "discovery:\n  servers:\n    - {port: 11811}\ncomponents:\n  - name: discovery_server_0\n"
                  "    program: ./fake_node.sh\n",
           "components[0] (line 7): the name 'discovery_server_0' belongs to the launcher's discovery server 0 "
           "(discovery.servers[0]); rename the component"},
          {"unknown server host", head + "discovery:\n  servers:\n    - {host: pc9}\n" + one,
           "discovery.servers[0].host (line 5): unknown host 'pc9'; hosts: local (define others in the stack's `hosts` "
           "mapping)"},
          {"no servers", head + "discovery:\n  servers: []\n" + one, "discovery.servers (line 4): expected at least one server"},
          {"discovery not a mapping", head + "discovery: [1]\n" + one,
           "discovery (line 3): expected a mapping, e.g. {servers: [{host: vehicle_pc, port: 11811}]}"},
          {"server not a mapping", head + "discovery:\n  servers: [11811]\n" + one,
           "discovery.servers[0] (line 4): expected a mapping, e.g. {host: vehicle_pc, port: 11811}"},
          {"port out of range", head + "discovery:\n  servers:\n    - {port: 70000}\n" + one,
           "discovery.servers[0].port (line 5): value 70000 out of range [1, 65535]"},
      });
}

// ---------------------------------------------------------------- DDS Security

TEST(LaunchSecurity, EveryNodeGetsItsIdentityAndEveryHostAddressAsPeer) {
  // With `security: SECDIR` every component but a discovery server runs with --security
  // SECDIR/identities/IDENTITY (its name by default) and --peer for every distinct host address,
  // after the discovery options and before its args; on a stack without hosts it binds only
  // loopback (--interface 127.0.0.1; issue 21: it bound 0.0.0.0).
  LaunchDir dir;
  fs::create_directories(dir.path("sec/identities/vehicle"));
  fs::create_directories(dir.path("sec/identities/ctl_id"));
  Stack s = dir.resolved("s.yaml",
                         "name: security_test\nscenario: scenario.yaml\nsecurity: sec\n"
                         "discovery:\n  servers:\n    - {port: 11811}\n"
                         "components:\n"
                         "  - {name: vehicle, program: ./fake_node.sh, args: [--name, vehicle]}\n"
                         "  - {name: ctl, program: ./fake_node.sh, identity: ctl_id}\n"
                         "  - {name: spare, program: ./fake_node.sh, identity: no_such_identity, enabled: false}\n");
  EXPECT_EQ(s.security, dir.path("sec"));
  EXPECT_EQ(s.security_where, dir.str("s.yaml") + ": security (line 3)");
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(s, std::nullopt); }), "no error");  // spare is not checked
  const Args program = concat({{dir.str("fake_node.sh"), "--scenario", dir.str("scenario.yaml")}, kDefaultNodeOptions,
                               {"--interface", "127.0.0.1", "--discovery-server", "127.0.0.1:11811"}});
  // --max-participants: the stack's three components (a disabled one too: it may run elsewhere)
  // and the default four spare places (issue 21: a flood of announcements takes only those).
  EXPECT_EQ(s.command(component(s, "vehicle")),
            concat({program, {"--security", dir.str("sec/identities/vehicle"), "--max-participants", "7", "--name", "vehicle"}}));
  EXPECT_EQ(s.command(component(s, "ctl")),
            concat({program, {"--security", dir.str("sec/identities/ctl_id"), "--max-participants", "7"}}));
  EXPECT_EQ(s.command(component(s, "discovery_server_0")),
            (Args{dir.str("bin/fast-discovery-server"), "-i", "0", "-l", "127.0.0.1", "-p", "11811"}));
  // Peers: every host's address once, in host order (hosts without address add none).
  Stack m = dir.load("m.yaml", "name: x\nscenario: scenario.yaml\nsecurity: sec\n"
                               "hosts:\n  a: {netns: n1, address: 10.77.0.1}\n  b: {netns: n2}\n"
                               "  c: {netns: n3, address: 10.77.0.2}\n  d: {address: 10.77.0.1}\n"
                               "components:\n  - {name: vehicle, host: c, program: ./fake_node.sh}\n");
  EXPECT_EQ(hov::launch::security_args(m, m.components[0]),
            (Args{"--security", dir.str("sec/identities/vehicle"), "--peer", "10.77.0.1", "--peer", "10.77.0.2",
                  "--max-participants", "5"}));
  EXPECT_EQ(hov::launch::interface_args(m, m.components[0]), (Args{"--interface", "10.77.0.2"}));
  // With hosts, a secured component's host needs an address (it would bind every interface).
  fs::create_directories(dir.path("sec/identities/monitor"));
  Stack no_address = dir.load("na.yaml", "name: x\nscenario: scenario.yaml\nsecurity: sec\n"
                                         "hosts:\n  a: {netns: n1, address: 10.77.0.1}\n  b: {netns: n2}\n"
                                         "components:\n  - {name: vehicle, host: a, program: ./fake_node.sh}\n"
                                         "  - {name: monitor, host: b, program: ./fake_node.sh}\n");
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(no_address, std::nullopt); }),
            dir.str("na.yaml") + ": components[1].host (line 9): with security every component binds only its host's address, "
                                 "and host 'b' has none (give it an `address`)");
  Stack local = dir.load("lo.yaml", "name: x\nscenario: scenario.yaml\nsecurity: sec\n"
                                    "hosts:\n  a: {netns: n1, address: 10.77.0.1}\n"
                                    "components:\n  - {name: vehicle, host: a, program: ./fake_node.sh}\n"
                                    "  - {name: monitor, program: ./fake_node.sh}\n");
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(local, std::nullopt); }),
            dir.str("lo.yaml") + ": components[1].host (line 8): with security every component binds only its host's address, and "
                                 "host 'local' has none (give it an `address`, or put the component on a host of this computer "
                                 "that has one)");
  // Without security: nothing (Fast DDS binds every interface, as before).
  Stack off = dir.load("off.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents));
  hov::launch::apply_security(off, std::nullopt);
  EXPECT_FALSE(off.security);
  EXPECT_TRUE(hov::launch::security_args(off, off.components[0]).empty());
  EXPECT_TRUE(hov::launch::interface_args(off, off.components[0]).empty());
}

TEST(LaunchSecurity, SpareParticipantsSizeEachComponentsBoundOnParticipants) {
  LaunchDir dir;
  fs::create_directories(dir.path("sec/identities/a"));
  fs::create_directories(dir.path("sec/identities/b"));
  const std::string head = "name: x\nscenario: scenario.yaml\nsecurity: sec\n";
  const std::string two = "components:\n  - {name: a, program: ./fake_node.sh}\n  - {name: b, program: ./fake_node.sh}\n";
  Stack s = dir.load("s.yaml", head + "spare_participants: 10\n" + two);
  EXPECT_EQ(s.spare_participants, 10);
  EXPECT_EQ(s.max_participants(), 12);
  EXPECT_EQ(hov::launch::security_args(s, s.components[0]),
            (Args{"--security", dir.str("sec/identities/a"), "--max-participants", "12"}));
  expect_errors(dir, {{"spare_participants -1", head + "spare_participants: -1\n" + two,
                       "spare_participants (line 4): value -1 out of range [0, 80]"},
                      {"spare_participants 81", head + "spare_participants: 81\n" + two,
                       "spare_participants (line 4): value 81 out of range [0, 80]"}});
  // More than a participant can keep (90): an error naming the file, not a refused start.
  Stack big = dir.load("big.yaml", head + "spare_participants: 80\ncomponents:\n" + [] {
    std::string list;
    for (int i = 0; i < 11; ++i) list += "  - {name: a" + std::to_string(i) + ", program: ./fake_node.sh, identity: a}\n";
    return list;
  }());
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(big, std::nullopt); }),
            dir.str("big.yaml") + ": with security each component keeps at most 90 participants, and this stack needs 91 "
                                  "(its components plus spare_participants: lower spare_participants or split the stack "
                                  "across domains)");
}

TEST(LaunchSecurity, TheSecurityOptionOverridesTheFileAndSwitchesSecurityOn) {
  // --security DIR (relative to the working directory) replaces the file's SECDIR, or switches
  // security on for a stack without it; errors then name --security.
  LaunchDir dir;
  fs::create_directories(dir.path("other/identities/a"));
  fs::create_directories(dir.path("other/identities/b"));
  Stack s = dir.load("s.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents));
  hov::launch::apply_security(s, dir.path("other"));
  EXPECT_EQ(s.security, dir.path("other"));
  EXPECT_EQ(s.security_where, "--security");
  EXPECT_EQ(hov::launch::security_args(s, s.components[1]), (Args{"--security", dir.str("other/identities/b"), "--max-participants", "6"}));
  Stack r = dir.load("r.yaml", "name: x\nscenario: scenario.yaml\ncomponents:\n" + std::string(kTwoComponents));
  const std::string relative = "hov_launch_unit_no_such_secdir";
  const std::string absolute = (fs::current_path() / relative).string();
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(r, fs::path(relative)); }),
            "--security: no such directory: " + absolute + " (make it with: hov_pki init " + absolute + ")");
}

TEST(LaunchSecurity, MissingDirectoriesAndIdentitiesNameTheirKey) {
  // A SECDIR that is missing or a file names `security` (or --security); a selected component
  // without its identity directory names its `identity` key (also when the identity is the
  // default, its name), with the hov_pki command that makes them.
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\n";
  Stack none = dir.load("none.yaml", head + "security: nosuch\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n");
  const std::string nosuch = dir.str("nosuch");
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(none, std::nullopt); }),
            dir.str("none.yaml") + ": security (line 3): no such directory: " + nosuch + " (make it with: hov_pki init " +
                nosuch + ")");
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(none, dir.path("absent")); }),
            "--security: no such directory: " + dir.str("absent") + " (make it with: hov_pki init " + dir.str("absent") +
                ")");
  Stack file = dir.load("file.yaml", head + "security: node.yaml\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n");
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(file, std::nullopt); }),
            dir.str("file.yaml") + ": security (line 3): not a directory: " + dir.str("node.yaml") +
                " (make it with: hov_pki init " + dir.str("node.yaml") + ")");
  fs::create_directories(dir.path("sec/identities/a"));
  const std::string sec = dir.str("sec");
  const std::string ids = head + "security: sec\ncomponents:\n"
                                 "  - name: a\n    program: ./fake_node.sh\n"                        // 5-6
                                 "  - name: b\n    identity: b_id\n    program: ./fake_node.sh\n"    // 7-9
                                 "  - name: c\n    program: ./fake_node.sh\n";                       // 10-11
  Stack s = dir.load("ids.yaml", ids);
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(s, std::nullopt); }),
            dir.str("ids.yaml") + ": components[1].identity (line 8): no identity 'b_id' in " + sec + " (no directory " +
                sec + "/identities/b_id; make the identities with: hov_pki init " + sec + ")");
  hov::launch::select_only(s, {"a", "c"});
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(s, std::nullopt); }),
            dir.str("ids.yaml") + ": components[2].identity (line 10): no identity 'c' in " + sec + " (no directory " +
                sec + "/identities/c; make the identities with: hov_pki init " + sec + ")");
  hov::launch::select_only(s, {"a"});
  EXPECT_EQ(error_of([&] { hov::launch::apply_security(s, std::nullopt); }), "no error");
}

// ---------------------------------------------------------------- systemd units

/// deploy/stacks/README.md's systemd example in small: a netns host with a discovery server, an
/// ssh host whose every path is under /opt/remote there, the local host, a disabled component.
constexpr const char* kSystemdStack =
    "name: sysd_test\n"
    "scenario: scenario.yaml\n"
    "stop_timeout: 7\n"
    "hosts:\n"
    "  vehicle_pc: {netns: hovh1, address: 10.77.0.1}\n"
    "  control_pc: {ssh: hov@192.168.10.2, address: 192.168.10.2, paths: {/: /opt/remote}}\n"
    "discovery:\n"
    "  servers:\n"
    "    - {host: vehicle_pc, port: 11811}\n"
    "components:\n"
    "  - name: vehicle\n"
    "    host: vehicle_pc\n"
    "    program: ./fake_node.sh\n"
    "    args: [--name, vehicle, --behave, service]\n"
    "    restart: on-failure\n"
    "    restart_delay: 0.5\n"
    "    max_restarts: 2\n"
    "  - name: ctl\n"
    "    host: control_pc\n"
    "    program: ./fake_node.sh\n"
    "    restart: always\n"
    "  - name: monitor\n"
    "    program: ./fake_node.sh\n"
    "    args: [\"--csv=/tmp/a b.csv\", \"50%\", \"$HOME\"]\n"
    "  - name: spare\n"
    "    program: ./fake_node.sh\n"
    "    enabled: false\n";

TEST(LaunchSystemd, ExecQuoteEscapesSpecifiersVariablesAndSeparators) {
  // An ExecStart= word: % -> %%, $ -> $$, a lone ';' -> \; ; a word with characters systemd
  // splits or unquotes is double-quoted with C escapes; plain words stay.
  EXPECT_EQ(hov::launch::systemd_exec_quote("--csv=/tmp/a_b-1.csv"), "--csv=/tmp/a_b-1.csv");
  EXPECT_EQ(hov::launch::systemd_exec_quote("50%"), "50%%");
  EXPECT_EQ(hov::launch::systemd_exec_quote("$HOME"), "$$HOME");
  EXPECT_EQ(hov::launch::systemd_exec_quote("${HOME}"), "\"$${HOME}\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote(";"), "\\;");
  EXPECT_EQ(hov::launch::systemd_exec_quote("a;b"), "\"a;b\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote("--csv=/tmp/a b.csv"), "\"--csv=/tmp/a b.csv\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote("%h $x"), "\"%%h $$x\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote("back\\slash"), "\"back\\\\slash\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote("tab\tnew\nline"), "\"tab\\tnew\\nline\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote("it's"), "\"it's\"");
  EXPECT_EQ(hov::launch::systemd_exec_quote(""), "\"\"");
}

TEST(LaunchSystemd, OneDirectoryPerHostWithItsServicesAndTheTarget) {
  // Every selected component (and discovery server) gets DIR/HOST/hov-STACK-NAME.service, every
  // host a DIR/HOST/hov-STACK.target, in the order of the components; nothing for a disabled one.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
  const Stack s = dir.resolved("systemd.yaml", kSystemdStack);
  const fs::path out = dir.path("units");
  const auto hosts = hov::launch::emit_systemd(s, out);
  ASSERT_EQ(hosts.size(), 3u);
  EXPECT_EQ(hosts[0].host, "vehicle_pc");
  EXPECT_EQ(hosts[0].computer, "this computer");
  EXPECT_EQ(hosts[0].dir, out / "vehicle_pc");
  EXPECT_EQ(hosts[0].target, "hov-sysd_test.target");
  EXPECT_EQ(hosts[0].files, (std::vector<fs::path>{out / "vehicle_pc/hov-sysd_test-discovery_server_0.service",
                                                   out / "vehicle_pc/hov-sysd_test-vehicle.service",
                                                   out / "vehicle_pc/hov-sysd_test.target"}));
  EXPECT_EQ(hosts[1].host, "control_pc");
  EXPECT_EQ(hosts[1].computer, "ssh hov@192.168.10.2");
  EXPECT_EQ(hosts[1].files, (std::vector<fs::path>{out / "control_pc/hov-sysd_test-ctl.service",
                                                   out / "control_pc/hov-sysd_test.target"}));
  EXPECT_EQ(hosts[2].host, "local");
  EXPECT_EQ(hosts[2].computer, "this computer");
  EXPECT_EQ(hosts[2].files, (std::vector<fs::path>{out / "local/hov-sysd_test-monitor.service",
                                                   out / "local/hov-sysd_test.target"}));
  std::vector<fs::path> on_disk;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.is_regular_file()) on_disk.push_back(e.path());
  }
  EXPECT_EQ(on_disk.size(), 7u);  // no unit for spare
  EXPECT_EQ(hov::launch::emitted_text(hosts),
            "wrote " + out.string() + "/vehicle_pc/hov-sysd_test-discovery_server_0.service\n"
            "wrote " + out.string() + "/vehicle_pc/hov-sysd_test-vehicle.service\n"
            "wrote " + out.string() + "/vehicle_pc/hov-sysd_test.target\n"
            "wrote " + out.string() + "/control_pc/hov-sysd_test-ctl.service\n"
            "wrote " + out.string() + "/control_pc/hov-sysd_test.target\n"
            "wrote " + out.string() + "/local/hov-sysd_test-monitor.service\n"
            "wrote " + out.string() + "/local/hov-sysd_test.target\n"
            "# to install, as root on each computer (an ssh host's: copy its directory there first):\n"
            "#   this computer (vehicle_pc, local): cp " + out.string() + "/vehicle_pc/hov-* " + out.string() +
            "/local/hov-* /etc/systemd/system/ && systemctl daemon-reload && systemctl enable --now hov-sysd_test.target\n"
            "#   ssh hov@192.168.10.2 (control_pc): cp " + out.string() +
            "/control_pc/hov-* /etc/systemd/system/ && systemctl daemon-reload && systemctl enable --now "
            "hov-sysd_test.target\n");
}

TEST(LaunchSystemd, ANetnsComponentsUnitRunsInItsNamespaceAfterItsHostsServer) {
  // The vehicle's unit, whole: PartOf the target, After the discovery server of its host, its
  // restart budget as a start-limit window, the forwarded environment, the namespace, the
  // unwrapped command, Restart=on-failure with its delay, the stack's stop timeout.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", dir.str("qos.xml"));
  const Stack s = dir.resolved("systemd.yaml", kSystemdStack);
  const fs::path out = dir.path("units");
  (void)hov::launch::emit_systemd(s, out);
  const std::string d = dir.str();
  EXPECT_EQ(read_text(out / "vehicle_pc/hov-sysd_test-vehicle.service"),
            "# Written by hov_launch --emit-systemd from " + d + "/systemd.yaml: stack sysd_test, component vehicle on host "
            "vehicle_pc (netns hovh1, address 10.77.0.1).\n"
            "[Unit]\n"
            "Description=HOV stack sysd_test: vehicle on vehicle_pc\n"
            "PartOf=hov-sysd_test.target\n"
            "Wants=network-online.target\n"
            "After=network-online.target hov-sysd_test-discovery_server_0.service\n"
            "StartLimitIntervalSec=600s\n"
            "StartLimitBurst=3\n"
            "\n"
            "[Service]\n"
            "Type=exec\n"
            "Environment=FASTRTPS_DEFAULT_PROFILES_FILE=" + d + "/qos.xml\n"
            "NetworkNamespacePath=/run/netns/hovh1\n"
            "ExecStart=" + d + "/fake_node.sh --scenario " + d + "/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep "
            "--log-level info --interface 10.77.0.1 --discovery-server 10.77.0.1:11811 --name vehicle --behave service\n"
            "StandardInput=null\n"
            "Restart=on-failure\n"
            "RestartSec=0.5s\n"
            "TimeoutStopSec=7s\n");
  // Its host's discovery server starts before the host's other units.
  EXPECT_EQ(read_text(out / "vehicle_pc/hov-sysd_test-discovery_server_0.service"),
            "# Written by hov_launch --emit-systemd from " + d + "/systemd.yaml: stack sysd_test, discovery server 0 on "
            "host vehicle_pc (netns hovh1, address 10.77.0.1).\n"
            "[Unit]\n"
            "Description=HOV stack sysd_test: discovery_server_0 on vehicle_pc\n"
            "PartOf=hov-sysd_test.target\n"
            "Wants=network-online.target\n"
            "After=network-online.target\n"
            "Before=hov-sysd_test-vehicle.service\n"
            "StartLimitIntervalSec=600s\n"
            "StartLimitBurst=4\n"
            "\n"
            "[Service]\n"
            "Type=exec\n"
            "Environment=FASTRTPS_DEFAULT_PROFILES_FILE=" + d + "/qos.xml\n"
            "NetworkNamespacePath=/run/netns/hovh1\n"
            "ExecStart=" + d + "/bin/fast-discovery-server -i 0 -l 10.77.0.1 -p 11811\n"
            "StandardInput=null\n"
            "Restart=on-failure\n"
            "RestartSec=1s\n"
            "TimeoutStopSec=7s\n");
}

TEST(LaunchSystemd, AnSshHostsUnitHasRemotePathsAndNoWrapper) {
  // On an ssh host the unit runs the program itself (no ssh, no namespace) with every path and
  // the profiles file rewritten for that computer; restart always maps to Restart=always.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", dir.str("qos.xml"));
  const Stack s = dir.resolved("systemd.yaml", kSystemdStack);
  const fs::path out = dir.path("units");
  (void)hov::launch::emit_systemd(s, out);
  const std::string r = "/opt/remote" + dir.str();
  EXPECT_EQ(read_text(out / "control_pc/hov-sysd_test-ctl.service"),
            "# Written by hov_launch --emit-systemd from " + dir.str() + "/systemd.yaml: stack sysd_test, component ctl on "
            "host control_pc (ssh hov@192.168.10.2, address 192.168.10.2, path / -> /opt/remote).\n"
            "[Unit]\n"
            "Description=HOV stack sysd_test: ctl on control_pc\n"
            "PartOf=hov-sysd_test.target\n"
            "Wants=network-online.target\n"
            "After=network-online.target\n"
            "StartLimitIntervalSec=600s\n"
            "StartLimitBurst=4\n"
            "\n"
            "[Service]\n"
            "Type=exec\n"
            "Environment=FASTRTPS_DEFAULT_PROFILES_FILE=" + r + "/qos.xml\n"
            "ExecStart=" + r + "/fake_node.sh --scenario " + r + "/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep "
            "--log-level info --interface 192.168.10.2 --discovery-server 10.77.0.1:11811\n"
            "StandardInput=null\n"
            "Restart=always\n"
            "RestartSec=1s\n"
            "TimeoutStopSec=7s\n");
  EXPECT_EQ(read_text(out / "control_pc/hov-sysd_test.target"),
            "# Written by hov_launch --emit-systemd from " + dir.str() + "/systemd.yaml: stack sysd_test on ssh "
            "hov@192.168.10.2 (host control_pc).\n"
            "[Unit]\n"
            "Description=HOV stack sysd_test on control_pc\n"
            "Wants=hov-sysd_test-ctl.service\n"
            "\n"
            "[Install]\n"
            "WantedBy=multi-user.target\n");
}

TEST(LaunchSystemd, ALocalUnitQuotesItsWordsAndNeverRestarts) {
  // On this computer: no namespace, ExecStart words quoted for systemd (a space, % and $),
  // restart never -> Restart=no without RestartSec or a start limit; without the profiles
  // variable no Environment=. The target of this computer Wants= the units of all its hosts and
  // is the same file in each of their directories.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
  const Stack s = dir.resolved("systemd.yaml", kSystemdStack);
  const fs::path out = dir.path("units");
  (void)hov::launch::emit_systemd(s, out);
  const std::string d = dir.str();
  EXPECT_EQ(read_text(out / "local/hov-sysd_test-monitor.service"),
            "# Written by hov_launch --emit-systemd from " + d + "/systemd.yaml: stack sysd_test, component monitor on "
            "host local (this computer).\n"
            "[Unit]\n"
            "Description=HOV stack sysd_test: monitor on local\n"
            "PartOf=hov-sysd_test.target\n"
            "Wants=network-online.target\n"
            "After=network-online.target\n"
            "\n"
            "[Service]\n"
            "Type=exec\n"
            "ExecStart=" + d + "/fake_node.sh --scenario " + d + "/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep "
            "--log-level info --discovery-server 10.77.0.1:11811 \"--csv=/tmp/a b.csv\" 50%% $$HOME\n"
            "StandardInput=null\n"
            "Restart=no\n"
            "TimeoutStopSec=7s\n");
  const std::string target = read_text(out / "local/hov-sysd_test.target");
  EXPECT_EQ(target,
            "# Written by hov_launch --emit-systemd from " + d + "/systemd.yaml: stack sysd_test on this computer (hosts "
            "vehicle_pc, local).\n"
            "[Unit]\n"
            "Description=HOV stack sysd_test on vehicle_pc, local\n"
            "Wants=hov-sysd_test-discovery_server_0.service hov-sysd_test-vehicle.service hov-sysd_test-monitor.service\n"
            "\n"
            "[Install]\n"
            "WantedBy=multi-user.target\n");
  EXPECT_EQ(read_text(out / "vehicle_pc/hov-sysd_test.target"), target);
}

TEST(LaunchSystemd, TheStartLimitWindowCoversTheRestartBudget) {
  // max_restarts restarts over a run become StartLimitBurst = max_restarts + 1 within a window
  // of at least 600 s and at least 2 (max_restarts + 1) restart_delay; timespans in seconds.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
  const Stack s = dir.resolved("s.yaml", "name: w\nscenario: scenario.yaml\nstop_timeout: 0.25\ncomponents:\n"
                                         "  - {name: a, program: ./fake_node.sh, restart: on-failure, max_restarts: 100,"
                                         " restart_delay: 5}\n");
  (void)hov::launch::emit_systemd(s, dir.path("units"));
  const std::string unit = read_text(dir.path("units/local/hov-w-a.service"));
  EXPECT_NE(unit.find("\nStartLimitIntervalSec=1010s\nStartLimitBurst=101\n"), std::string::npos) << unit;
  EXPECT_NE(unit.find("\nRestartSec=5s\nTimeoutStopSec=0.25s\n"), std::string::npos) << unit;
}

TEST(LaunchSystemd, EnvironmentValuesEscapeSpecifiersButNotDollars) {
  // Environment= has specifiers but no variable expansion: % is doubled, $ stays, a space quotes.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", "/etc/hov 50%/$q.xml");
  const Stack s = dir.resolved("s.yaml", "name: e\nscenario: scenario.yaml\ncomponents:\n  - {name: a, program: ./fake_node.sh}\n");
  (void)hov::launch::emit_systemd(s, dir.path("units"));
  const std::string unit = read_text(dir.path("units/local/hov-e-a.service"));
  EXPECT_NE(unit.find("\nEnvironment=\"FASTRTPS_DEFAULT_PROFILES_FILE=/etc/hov 50%%/$q.xml\"\n"), std::string::npos) << unit;
}

TEST(LaunchSystemd, RealtimeOptionsBecomeTheNodesFlagsAndTheUnitsSchedulingAndLimits) {
  // `realtime:` once in the stack file: the node gets --cpu/--fifo/--mlockall (after --security,
  // before the file's args), its unit also CPUAffinity=, CPUSchedulingPolicy=fifo with
  // CPUSchedulingPriority=, LimitMEMLOCK=infinity; a component without it gets none of them. A
  // launcher's HOV_DATA_DIR is passed on as FASTRTPS_DEFAULT_PROFILES_FILE is.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
  ScopedEnv data("HOV_DATA_DIR", dir.str("share"));
  const Stack s = dir.resolved("rt.yaml", "name: rt\nscenario: scenario.yaml\ncomponents:\n"
                                          "  - {name: a, program: ./fake_node.sh, realtime: {cpu: 1, fifo: 50, mlockall: true},"
                                          " args: [--x]}\n"
                                          "  - {name: b, program: ./fake_node.sh, realtime: {fifo: 98}}\n"
                                          "  - {name: c, program: ./fake_node.sh}\n");
  const std::string d = dir.str();
  EXPECT_EQ(s.program_command(s.components[0]),
            (std::vector<std::string>{d + "/fake_node.sh", "--scenario", d + "/scenario.yaml", "--domain", "0", "--vehicle-id",
                                      "1", "--mode", "lockstep", "--log-level", "info", "--cpu", "1", "--fifo", "50",
                                      "--mlockall", "--x"}));
  (void)hov::launch::emit_systemd(s, dir.path("units"));
  EXPECT_EQ(read_text(dir.path("units/local/hov-rt-a.service")),
            "# Written by hov_launch --emit-systemd from " + d + "/rt.yaml: stack rt, component a on host local (this computer).\n"
            "[Unit]\n"
            "Description=HOV stack rt: a on local\n"
            "PartOf=hov-rt.target\n"
            "Wants=network-online.target\n"
            "After=network-online.target\n"
            "\n"
            "[Service]\n"
            "Type=exec\n"
            "Environment=HOV_DATA_DIR=" + d + "/share\n"
            "ExecStart=" + d + "/fake_node.sh --scenario " + d + "/scenario.yaml --domain 0 --vehicle-id 1 --mode lockstep "
            "--log-level info --cpu 1 --fifo 50 --mlockall --x\n"
            "StandardInput=null\n"
            "Restart=no\n"
            "TimeoutStopSec=5s\n"
            "CPUAffinity=1\n"
            "CPUSchedulingPolicy=fifo\n"
            "CPUSchedulingPriority=50\n"
            "LimitMEMLOCK=infinity\n");
  const std::string b = read_text(dir.path("units/local/hov-rt-b.service"));
  EXPECT_NE(b.find("\nTimeoutStopSec=5s\nCPUSchedulingPolicy=fifo\nCPUSchedulingPriority=98\n"), std::string::npos) << b;
  EXPECT_EQ(b.find("CPUAffinity"), std::string::npos) << b;
  EXPECT_EQ(b.find("LimitMEMLOCK"), std::string::npos) << b;
  const std::string c = read_text(dir.path("units/local/hov-rt-c.service"));
  EXPECT_EQ(c.find("CPU"), std::string::npos) << c;
  EXPECT_EQ(c.find("Limit"), std::string::npos) << c;
}

TEST(LaunchStackErrors, RealtimeMistakesNameTheKeyAndTheLine) {
  // Ranges that make sense: a CPU the node can pin to (0-1023), a SCHED_FIFO priority the node
  // can raise its control thread above (1-98); a mapping with only these keys.
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n";
  expect_errors(dir, {
                         {"fifo 99", head + "    realtime: {fifo: 99}\n",
                          "components[0].realtime.fifo (line 6): value 99 out of range [1, 98]"},
                         {"fifo 0", head + "    realtime: {fifo: 0}\n",
                          "components[0].realtime.fifo (line 6): value 0 out of range [1, 98]"},
                         {"cpu -1", head + "    realtime: {cpu: -1}\n",
                          "components[0].realtime.cpu (line 6): value -1 out of range [0, 1023]"},
                         {"misspelt", head + "    realtime: {mlockal: true}\n",
                          "components[0].realtime.mlockal (line 6): unknown key; known keys here: cpu, fifo, mlockall"},
                         {"not a mapping", head + "    realtime: 50\n",
                          "components[0].realtime (line 6): expected a mapping such as {cpu: 1, fifo: 50, mlockall: true}"},
                     });
}

TEST(LaunchSystemd, AStackNameUnfitForAUnitNameAndAnUnwritableDirectoryAreErrors) {
  // The stack name is part of every unit name: one with a space is a ConfigError naming `name`;
  // a directory that cannot be made is a runtime_error naming it.
  LaunchDir dir;
  const Stack bad = dir.resolved("bad.yaml", "name: \"my stack\"\nscenario: scenario.yaml\ncomponents:\n"
                                             "  - {name: a, program: ./fake_node.sh}\n");
  EXPECT_EQ(error_of([&] { (void)hov::launch::emit_systemd(bad, dir.path("units")); }),
            dir.str("bad.yaml") + ": name (line 1): the stack name 'my stack' cannot be part of a systemd unit name "
                                  "(hov-NAME-COMPONENT.service); use letters, digits, '_', '.' and '-'");
  EXPECT_FALSE(fs::exists(dir.path("units")));
  const Stack good = dir.resolved("good.yaml", "name: g\nscenario: scenario.yaml\ncomponents:\n"
                                               "  - {name: a, program: ./fake_node.sh}\n");
  try {
    (void)hov::launch::emit_systemd(good, dir.path("node.yaml"));  // a file, not a directory
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir.str("node.yaml/local") + ": cannot create the directory: ", 0), 0u) << e.what();
  }
}

// ---------------------------------------------------------------- supervisor's names

TEST(LaunchOutput, PrefixesArePaddedToTheLongestNameAndSignalsNamed) {
  // The relayed lines' prefix "name | " is padded to the width (the longest name); names longer
  // than it are not cut. Signals are named as in the launcher's events.
  const hov::launch::Output output(11, -1);
  EXPECT_EQ(output.prefix("lines"), "lines       | ");
  EXPECT_EQ(output.prefix("longer_name"), "longer_name | ");
  EXPECT_EQ(output.prefix("much_longer_name"), "much_longer_name | ");
  EXPECT_EQ(hov::launch::signal_name(SIGTERM), "SIGTERM");
  EXPECT_EQ(hov::launch::signal_name(SIGINT), "SIGINT");
  EXPECT_EQ(hov::launch::signal_name(SIGKILL), "SIGKILL");
  EXPECT_EQ(hov::launch::signal_name(1000), "signal 1000");
}

}  // namespace

namespace {

TEST(LaunchWatchdog, TheNodeGetsStarvedExitAndTheUnitTheWatchdog) {
  // `starved_exit:` travels as the node's --starved-exit (after the realtime flags, before the
  // file's args); `watchdog:` is the launcher's own (no argument) and, in a unit, systemd's: ready
  // at READY=1 within startup_timeout, WatchdogSec=, SIGABRT then SIGKILL after stop_timeout.
  LaunchDir dir;
  ScopedEnv profiles("FASTRTPS_DEFAULT_PROFILES_FILE", std::nullopt);
  ScopedEnv data("HOV_DATA_DIR", std::nullopt);
  const Stack s = dir.resolved("wd.yaml", "name: wd\nscenario: scenario.yaml\nstartup_timeout: 20\nstop_timeout: 2\n"
                                          "components:\n"
                                          "  - {name: a, program: ./fake_node.sh, watchdog: 5, starved_exit: 12.5,"
                                          " realtime: {cpu: 1}, args: [--x]}\n"
                                          "  - {name: b, program: ./fake_node.sh}\n");
  EXPECT_DOUBLE_EQ(s.startup_timeout, 20.0);
  EXPECT_DOUBLE_EQ(s.components[0].watchdog, 5.0);
  EXPECT_DOUBLE_EQ(s.components[1].watchdog, 0.0);
  EXPECT_DOUBLE_EQ(s.components[1].starved_exit, 0.0);
  const std::string d = dir.str();
  EXPECT_EQ(s.program_command(s.components[0]),
            (std::vector<std::string>{d + "/fake_node.sh", "--scenario", d + "/scenario.yaml", "--domain", "0", "--vehicle-id",
                                      "1", "--mode", "lockstep", "--log-level", "info", "--cpu", "1", "--starved-exit",
                                      "12.5", "--x"}));
  EXPECT_EQ(hov::launch::describe_policy(s.components[0]), "restart never, watchdog 5 s");
  (void)hov::launch::emit_systemd(s, dir.path("units"));
  const std::string a = read_text(dir.path("units/local/hov-wd-a.service"));
  EXPECT_NE(a.find("\n[Service]\nType=notify\nNotifyAccess=main\nTimeoutStartSec=20s\nWatchdogSec=5s\nTimeoutAbortSec=2s\n"),
            std::string::npos)
      << a;
  EXPECT_NE(a.find(" --cpu 1 --starved-exit 12.5 --x\n"), std::string::npos) << a;
  const std::string b = read_text(dir.path("units/local/hov-wd-b.service"));
  EXPECT_NE(b.find("\n[Service]\nType=exec\n"), std::string::npos) << b;
  EXPECT_EQ(b.find("Watchdog"), std::string::npos) << b;
}

TEST(LaunchStackErrors, WatchdogMistakesNameTheKeyAndTheLine) {
  LaunchDir dir;
  const std::string head = "name: x\nscenario: scenario.yaml\ncomponents:\n  - name: a\n    program: ./fake_node.sh\n";
  expect_errors(dir, {
                         {"watchdog too short", head + "    watchdog: 0.1\n",
                          "components[0].watchdog (line 6): value 0.1 out of range [0.5, 3600]"},
                         {"starved_exit 0", head + "    starved_exit: 0\n",
                          "components[0].starved_exit (line 6): value 0 out of range [0.1, 86400]"},
                         {"startup_timeout 0", "name: x\nscenario: scenario.yaml\nstartup_timeout: 0\ncomponents:\n"
                                               "  - {name: a, program: ./fake_node.sh}\n",
                          "startup_timeout (line 3): value 0 out of range [1, 86400]"},
                         {"on an ssh host", "name: x\nscenario: scenario.yaml\nhosts:\n  far: {ssh: pilot@far}\ncomponents:\n"
                                            "  - name: a\n    program: ./fake_node.sh\n    host: far\n    watchdog: 5\n",
                          "components[0].watchdog (line 9): not available on ssh host 'far': the keep-alive socket is on "
                          "this computer (on the remote computer, use the systemd units of --emit-systemd: their "
                          "WatchdogSec= is this value)"},
                     });
}

}  // namespace
