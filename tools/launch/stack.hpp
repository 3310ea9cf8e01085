#pragma once
// A stack file (deploy/stacks/*.yaml, format in deploy/stacks/README.md): which component programs
// make one run, with which arguments, and how the launcher supervises them. Reading is strict
// (core/config.hpp): every error is a hov::ConfigError naming the file, the key and the line.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hov::launch {

enum class Restart { never, on_failure, always };
enum class Finish { stop, wait };

const char* to_string(Restart restart);

struct ComponentSpec {
  std::string name;
  std::string program;                         ///< as written in the file
  std::filesystem::path program_path;          ///< absolute; set by resolve_programs()
  std::optional<std::filesystem::path> config; ///< absolute
  std::vector<std::string> args;               ///< from the file, then the --arg values
  Restart restart = Restart::never;
  int max_restarts = 3;
  double restart_delay = 1.0;
  bool ends_stack = false;
  Finish finish = Finish::stop;
  bool enabled = true;
  bool selected = true;  ///< enabled, or named by --only

  std::string where;          ///< "file: components[i] (line N)"
  std::string program_where;  ///< "file: components[i].program (line N)"
};

struct Stack {
  std::filesystem::path file;  ///< as given on the command line
  std::string name;
  int domain = 0;
  std::string mode = "lockstep";
  int vehicle_id = 1;
  std::filesystem::path scenario;  ///< absolute
  std::string log_level = "info";
  double stop_timeout = 5.0;
  double finish_timeout = 30.0;
  std::vector<ComponentSpec> components;
  std::string components_where;  ///< "file: components (line N)"

  const ComponentSpec* find(const std::string& component) const;
  ComponentSpec* find(const std::string& component);
  /// The argument vector of one component (argv[0] is the resolved program path).
  std::vector<std::string> command(const ComponentSpec& component) const;
};

/// Reads and checks a stack file. Throws hov::ConfigError.
Stack load_stack(const std::filesystem::path& file);

/// A program that cannot be found or executed; the launcher exits 2 on it.
struct ProgramError {
  std::string message;
};

/// Resolves the program of every selected component: a bare name is looked up in `own_dir`
/// (the launcher's directory), then in $PATH; a name with a '/' is a path relative to the stack
/// file. Returns the errors (empty when every program is an executable file).
std::vector<ProgramError> resolve_programs(Stack& stack, const std::filesystem::path& own_dir);

/// Shell-quotes one argument when it needs it (for logs and --dry-run).
std::string shell_quote(const std::string& arg);
std::string shell_join(const std::vector<std::string>& args);

}  // namespace hov::launch
