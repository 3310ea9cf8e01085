#pragma once
// Strict, self-describing reading of YAML parameter files. Every error names the file, the full
// key path and the line, e.g. "scenarios/a.yaml: allocator.method (line 12): unknown value 'x';
// expected one of: pseudo_inverse, ...". Unknown keys are errors (a typo must never silently fall
// back to a default): call finish() once a mapping has been read.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hov {

/// `text` with every byte outside printable ASCII written as \xNN: what a file says is echoed in
/// error messages without putting raw (possibly invalid UTF-8 or control) bytes on the terminal.
std::string printable(const std::string& text);

/// Why `path` cannot be read as a file (no such file, a directory, a FIFO or device, a link loop,
/// no permission), or nullptr for a regular file: checked before anything is read, so a FIFO
/// never blocks and /dev/zero never fills memory. Config files and recordings both use it.
const char* why_not_a_regular_file(const std::filesystem::path& path);

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigNode {
 public:
  /// Parses a file. Throws ConfigError naming the file on a missing file or a YAML syntax error.
  static ConfigNode load_file(const std::filesystem::path& path);
  /// Parses a string (tests); `origin` names it in errors.
  static ConfigNode load_string(const std::string& text, const std::string& origin = "<string>");

  bool has(const std::string& key) const;
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  std::size_t size() const { return node_.size(); }

  /// Required child mapping/sequence/scalar.
  ConfigNode child(const std::string& key) const;
  std::optional<ConfigNode> optional_child(const std::string& key) const;
  /// Element of a sequence.
  ConfigNode at(std::size_t index) const;

  double get_double(const std::string& key) const;
  double get_double(const std::string& key, double fallback) const;
  /// Range-checked: lo <= value <= hi. An absent key gives `fallback`, unchecked (as get_int): a
  /// fallback outside the range can mean "none" (0 s: no watchdog).
  double get_double(const std::string& key, double fallback, double lo, double hi) const;
  double get_double_in(const std::string& key, double lo, double hi) const;
  int get_int(const std::string& key, int fallback, int lo, int hi) const;
  std::uint64_t get_uint64(const std::string& key, std::uint64_t fallback) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::string get_string(const std::string& key) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  /// One of `choices`.
  std::string get_choice(const std::string& key, const std::string& fallback,
                         const std::vector<std::string>& choices) const;
  /// A list of numbers; `expected_size` 0 means any length.
  std::vector<double> get_doubles(const std::string& key, std::size_t expected_size = 0) const;
  std::vector<double> get_doubles(const std::string& key, const std::vector<double>& fallback,
                                  std::size_t expected_size = 0) const;
  /// Range-checked lists: every element lo <= value <= hi (the error names the element).
  std::vector<double> get_doubles_in(const std::string& key, std::size_t expected_size, double lo, double hi) const;
  std::vector<double> get_doubles(const std::string& key, const std::vector<double>& fallback, std::size_t expected_size,
                                  double lo, double hi) const;

  /// The keys of this mapping in file order (empty for a non-mapping); marks none of them used.
  std::vector<std::string> keys() const;
  /// This node as one line of YAML flow text, e.g. "[0.05, 0.1]" or "{a: 1}" (for overrides).
  std::string flow_text() const;

  /// This node as a scalar of the given kind (for sequence elements).
  double as_double() const;
  std::string as_string() const;

  /// A copy of this (top-level) document with `dotted_key` (e.g. "kinematics.qpso.population")
  /// set to the YAML value `yaml_value` ("20", "[1, 2]", "{a: 1}"); missing mappings on the way are
  /// created. Paths in the copy still resolve against this file. Throws ConfigError naming the
  /// file and the key if the value is not YAML or a key on the way is not a mapping. The copy's
  /// errors about the key name it "(override)".
  ConfigNode with_override(const std::string& dotted_key, const std::string& yaml_value) const;

  /// A path written in this file, resolved against the file's directory.
  std::filesystem::path resolve_path(const std::string& written) const;
  std::filesystem::path get_path(const std::string& key) const;

  /// Throws on the first key of this mapping that no getter asked for.
  void finish() const;
  /// finish(), then `validate()`; a std::invalid_argument it throws becomes a ConfigError of this node.
  template <class Validate>
  void finish_validated(Validate&& validate) const {
    finish();
    try {
      validate();
    } catch (const std::invalid_argument& e) {
      fail("", e.what());
    }
  }

  /// "file: key.path (line N)" for error messages about `key` (or this node when empty).
  std::string where(const std::string& key = "") const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  const std::string& file() const { return *file_; }
  const std::string& key_path() const { return path_; }

 private:
  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path,
             std::shared_ptr<const std::set<std::string>> overridden = nullptr);
  /// The child node at `key` (same file, same overrides).
  ConfigNode make_child(const YAML::Node& node, const std::string& key) const;
  YAML::Node scalar(const std::string& key) const;
  std::string child_path(const std::string& key) const;
  void mark_used(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
  /// Key paths set by with_override: their errors say "(override)", not a line of the file.
  std::shared_ptr<const std::set<std::string>> overridden_;
};

}  // namespace hov
