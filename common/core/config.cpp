#include "core/config.hpp"

#include <yaml-cpp/anchor.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace hov {

namespace {
std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += ", ";
    out += items[i];
  }
  return out;
}
}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path,
                       std::shared_ptr<const std::set<std::string>> overridden)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()), overridden_(std::move(overridden)) {}

ConfigNode ConfigNode::make_child(const YAML::Node& node, const std::string& key) const {
  return ConfigNode(node, file_, child_path(key), overridden_);
}

namespace {


}  // namespace

std::string printable(const std::string& text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    }
  }
  return out;
}

const char* why_not_a_regular_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);  // follows symbolic links
  if (ec) {
    if (ec == std::errc::too_many_symbolic_link_levels) return "cannot open file (a loop of symbolic links)";
    if (ec == std::errc::permission_denied) return "cannot open file (permission denied)";
    if (ec == std::errc::no_such_file_or_directory || ec == std::errc::not_a_directory) return "cannot open file (no such file)";
    return "cannot open file";
  }
  switch (status.type()) {
    case std::filesystem::file_type::regular: return nullptr;
    case std::filesystem::file_type::not_found: return "cannot open file (no such file)";
    case std::filesystem::file_type::directory: return "is a directory, not a file";
    default: return "is not a regular file (a device, FIFO or socket)";
  }
}

/// Sees the documents of a stream go by without building them (where the second one starts).
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  YAML::Mark start;
};

/// The one document of `text` (a second one would be silently ignored: an error). Not
/// YAML::LoadAll: on some garbage (",\x9e\x085", found by tests/fuzz/config_fuzz.cpp) yaml-cpp 0.7's
/// parser reports documents without end and LoadAll never returns, growing memory until it is
/// killed. The parser is asked for at most two documents.
YAML::Node single_document(const std::string& text, const std::string& name) {
  try {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    DocumentCounter counter;
    if (parser.HandleNextDocument(counter) && parser.HandleNextDocument(counter)) {
      throw ConfigError(name + ": line " + std::to_string(counter.start.line + 1) +
                        ": a second YAML document ('---'); a configuration file holds exactly one");
    }
    return YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {  // yaml-cpp says "bad file" for this
    throw ConfigError(name + ": line " + std::to_string(e.mark.line + 1) + ": nesting deeper than " +
                      std::to_string(e.depth() - 1) + " levels (lists or mappings inside each other)");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(name + ": line " + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + printable(e.msg));
  } catch (const YAML::Exception& e) {  // e.g. nesting deeper than the parser allows
    throw ConfigError(name + ": YAML error: " + printable(e.what()));
  }
}

ConfigNode ConfigNode::load_file(const std::filesystem::path& path) {
  auto name = std::make_shared<const std::string>(path.string());
  if (const char* why = why_not_a_regular_file(path)) throw ConfigError(*name + ": " + why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(*name + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return ConfigNode(single_document(text.str(), *name), name, "");
}

ConfigNode ConfigNode::load_string(const std::string& text, const std::string& origin) {
  auto name = std::make_shared<const std::string>(origin);
  return ConfigNode(single_document(text, *name), name, "");
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> keys;
  if (!node_.IsMap()) return keys;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) fail("", "a key that is not a plain value");
    keys.push_back(entry.first.Scalar());
  }
  return keys;
}

std::string ConfigNode::flow_text() const {
  YAML::Emitter out;
  out << YAML::Flow << node_;
  return out.c_str();
}

ConfigNode ConfigNode::with_override(const std::string& dotted_key, const std::string& yaml_value) const {
  const std::string what = *file_ + ": override " + printable(dotted_key) + " = " + printable(yaml_value);
  if (!path_.empty()) throw ConfigError(what + ": overrides apply to the whole file, not to " + path_);
  if (!node_.IsMap()) throw ConfigError(what + ": the file is not a mapping");
  YAML::Node value;
  try {
    value = YAML::Load(yaml_value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(what + ": not a YAML value (" + e.msg + ")");
  }
  std::vector<std::string> keys;
  for (std::size_t start = 0;;) {
    const std::size_t dot = dotted_key.find('.', start);
    keys.push_back(dotted_key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (keys.back().empty()) throw ConfigError(what + ": an empty key in the path");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node root = YAML::Clone(node_);
  YAML::Node map = root;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next = map[keys[i]];
    if (!next.IsDefined() || next.IsNull()) {
      map[keys[i]] = YAML::Node(YAML::NodeType::Map);
    } else if (!next.IsMap()) {
      throw ConfigError(what + ": '" + printable(keys[i]) + "' is not a mapping in the file");
    }
    map.reset(map[keys[i]]);  // rebinds (assignment would write through to the document)
  }
  map[keys.back()] = value;
  auto overridden = std::make_shared<std::set<std::string>>(overridden_ ? *overridden_ : std::set<std::string>{});
  overridden->insert(dotted_key);
  return ConfigNode(root, file_, "", overridden);
}

std::string ConfigNode::child_path(const std::string& key) const {
  if (key.empty()) return path_;
  if (path_.empty()) return key;
  if (!key.empty() && key.front() == '[') return path_ + key;
  return path_ + "." + key;
}

std::string ConfigNode::where(const std::string& key) const {
  std::ostringstream out;
  out << *file_ << ": " << (child_path(key).empty() ? std::string("<top level>") : printable(child_path(key)));
  // Initialised, never assigned: assigning to a YAML::Node writes through to the document.
  const YAML::Node target = (!key.empty() && node_.IsMap() && node_[key]) ? node_[key] : node_;
  bool from_override = false;
  if (overridden_) {
    const std::string full = child_path(key);
    for (const std::string& o : *overridden_) {  // the key itself or inside an overridden value
      if (full == o || full.rfind(o + ".", 0) == 0 || full.rfind(o + "[", 0) == 0) from_override = true;
    }
  }
  if (from_override) {
    out << " (override)";
  } else if (target.Mark().line >= 0 && !target.Mark().is_null()) {
    out << " (line " << target.Mark().line + 1 << ")";
  }
  return out.str();
}

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  throw ConfigError(where(key) + ": " + message);
}

bool ConfigNode::has(const std::string& key) const { return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull(); }

void ConfigNode::mark_used(const std::string& key) const {
  used_->insert(key);
  // A key written with no value ("kd:") must not silently mean "use the default".
  if (node_.IsMap() && node_[key].IsDefined() && node_[key].IsNull()) {
    fail(key, "empty value; give a value or remove the key to use the default");
  }
}

ConfigNode ConfigNode::child(const std::string& key) const {
  mark_used(key);
  if (!node_.IsMap()) fail("", "expected a mapping");
  if (!has(key)) fail(key, "missing required key");
  return make_child(node_[key], key);
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  mark_used(key);
  if (!has(key)) return std::nullopt;
  return make_child(node_[key], key);
}

ConfigNode ConfigNode::at(std::size_t index) const {
  if (!node_.IsSequence()) fail("", "expected a list");
  if (index >= node_.size()) fail("", "index " + std::to_string(index) + " out of range");
  std::string element = "[";
  element += std::to_string(index);
  element += ']';
  return make_child(node_[index], element);
}

YAML::Node ConfigNode::scalar(const std::string& key) const {
  mark_used(key);
  if (!node_.IsMap()) fail("", "expected a mapping");
  YAML::Node value = node_[key];
  if (!value.IsDefined() || value.IsNull()) fail(key, "missing required key");
  if (!value.IsScalar()) fail(key, "expected a single value, got a list or mapping");
  return value;
}

static double parse_double(const YAML::Node& value, const ConfigNode& owner, const std::string& key) {
  try {
    const double v = value.as<double>();
    if (!std::isfinite(v)) owner.fail(key, "expected a finite number, got '" + printable(value.Scalar()) + "'");
    return v;
  } catch (const YAML::BadConversion&) {
    owner.fail(key, "expected a number, got '" + printable(value.Scalar()) + "'");
  }
}

double ConfigNode::get_double(const std::string& key) const { return parse_double(scalar(key), *this, key); }

double ConfigNode::get_double(const std::string& key, double fallback) const {
  mark_used(key);
  return has(key) ? get_double(key) : fallback;
}

double ConfigNode::get_double(const std::string& key, double fallback, double lo, double hi) const {
  mark_used(key);
  if (!has(key)) return fallback;  // unchecked, as get_int: a fallback outside may mean "none"
  const double v = get_double(key, fallback);
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << "value " << v << " out of range [" << lo << ", " << hi << "]";
    fail(key, msg.str());
  }
  return v;
}

double ConfigNode::get_double_in(const std::string& key, double lo, double hi) const {
  const double v = get_double(key);
  if (v < lo || v > hi) {
    std::ostringstream msg;
    msg << "value " << v << " out of range [" << lo << ", " << hi << "]";
    fail(key, msg.str());
  }
  return v;
}

int ConfigNode::get_int(const std::string& key, int fallback, int lo, int hi) const {
  mark_used(key);
  if (!has(key)) return fallback;
  const YAML::Node value = scalar(key);
  long long v = 0;
  try {
    v = value.as<long long>();
  } catch (const YAML::BadConversion&) {
    fail(key, "expected an integer, got '" + printable(value.Scalar()) + "'");
  }
  if (v < lo || v > hi) {
    fail(key, "value " + std::to_string(v) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(v);
}

std::uint64_t ConfigNode::get_uint64(const std::string& key, std::uint64_t fallback) const {
  mark_used(key);
  if (!has(key)) return fallback;
  const YAML::Node value = scalar(key);
  try {
    if (!value.Scalar().empty() && value.Scalar()[0] == '-') throw YAML::BadConversion(value.Mark());
    return value.as<std::uint64_t>();
  } catch (const YAML::BadConversion&) {
    fail(key, "expected a non-negative integer, got '" + printable(value.Scalar()) + "'");
  }
}

bool ConfigNode::get_bool(const std::string& key, bool fallback) const {
  mark_used(key);
  if (!has(key)) return fallback;
  const YAML::Node value = scalar(key);
  try {
    return value.as<bool>();
  } catch (const YAML::BadConversion&) {
    fail(key, "expected true or false, got '" + printable(value.Scalar()) + "'");
  }
}

std::string ConfigNode::get_string(const std::string& key) const { return scalar(key).Scalar(); }

std::string ConfigNode::get_string(const std::string& key, const std::string& fallback) const {
  mark_used(key);
  return has(key) ? get_string(key) : fallback;
}

std::string ConfigNode::get_choice(const std::string& key, const std::string& fallback,
                                   const std::vector<std::string>& choices) const {
  const std::string v = get_string(key, fallback);
  for (const auto& c : choices) {
    if (c == v) return v;
  }
  fail(key, "unknown value '" + printable(v) + "'; expected one of: " + join(choices));
}

std::vector<double> ConfigNode::get_doubles(const std::string& key, std::size_t expected_size) const {
  mark_used(key);
  if (!node_.IsMap()) fail("", "expected a mapping");
  if (!has(key)) fail(key, "missing required key");
  const YAML::Node seq = node_[key];
  if (!seq.IsSequence()) fail(key, "expected a list of numbers");
  if (expected_size != 0 && seq.size() != expected_size) {
    fail(key, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(seq.size()));
  }
  std::vector<double> out;
  out.reserve(seq.size());
  for (std::size_t i = 0; i < seq.size(); ++i) {
    std::string element_key = key;
    element_key += '[';
    element_key += std::to_string(i);
    element_key += ']';
    if (!seq[i].IsScalar()) fail(element_key, "expected a number");
    try {
      const double v = seq[i].as<double>();
      if (!std::isfinite(v)) fail(element_key, "expected a finite number, got '" + printable(seq[i].Scalar()) + "'");
      out.push_back(v);
    } catch (const YAML::BadConversion&) {
      fail(element_key, "expected a number, got '" + printable(seq[i].Scalar()) + "'");
    }
  }
  return out;
}

std::vector<double> ConfigNode::get_doubles(const std::string& key, const std::vector<double>& fallback,
                                            std::size_t expected_size) const {
  mark_used(key);
  return has(key) ? get_doubles(key, expected_size) : fallback;
}

std::vector<double> ConfigNode::get_doubles_in(const std::string& key, std::size_t expected_size, double lo,
                                               double hi) const {
  const std::vector<double> values = get_doubles(key, expected_size);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] < lo || values[i] > hi) {
      std::ostringstream msg;
      msg << "value " << values[i] << " out of range [" << lo << ", " << hi << "]";
      fail(key + "[" + std::to_string(i) + "]", msg.str());
    }
  }
  return values;
}

std::vector<double> ConfigNode::get_doubles(const std::string& key, const std::vector<double>& fallback,
                                            std::size_t expected_size, double lo, double hi) const {
  mark_used(key);
  return has(key) ? get_doubles_in(key, expected_size, lo, hi) : fallback;
}

std::string ConfigNode::as_string() const {
  if (!node_.IsScalar() || node_.Scalar().empty()) fail("", "expected a non-empty string");
  return node_.Scalar();
}

double ConfigNode::as_double() const {
  if (!node_.IsScalar()) fail("", "expected a number");
  try {
    const double v = node_.as<double>();
    if (!std::isfinite(v)) fail("", "expected a finite number");
    return v;
  } catch (const YAML::BadConversion&) {
    fail("", "expected a number, got '" + printable(node_.Scalar()) + "'");
  }
}

std::filesystem::path ConfigNode::resolve_path(const std::string& written) const {
  std::filesystem::path p(written);
  if (p.is_absolute()) return p;
  return std::filesystem::path(*file_).parent_path() / p;
}

std::filesystem::path ConfigNode::get_path(const std::string& key) const { return resolve_path(get_string(key)); }

void ConfigNode::finish() const {
  if (!node_.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& item : node_) {
    if (!item.first.IsScalar()) {
      throw ConfigError(*file_ + ": " + (path_.empty() ? std::string("<top level>") : printable(path_)) + " (line " +
                        std::to_string(item.first.Mark().line + 1) + "): a key must be a plain name, not a list or mapping");
    }
    const std::string key = item.first.Scalar();
    if (!seen.insert(key).second) {
      throw ConfigError(*file_ + ": " + printable(child_path(key)) + " (line " + std::to_string(item.first.Mark().line + 1) +
                        "): duplicate key");
    }
    if (used_->count(key) == 0) {
      std::string known;
      for (const auto& k : *used_) known += (known.empty() ? "" : ", ") + k;
      fail(key, "unknown key" + (known.empty() ? std::string() : "; known keys here: " + known));
    }
  }
}

}  // namespace hov
