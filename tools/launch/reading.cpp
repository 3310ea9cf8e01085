#include "reading.hpp"

#include <system_error>

namespace hov::launch {

namespace fs = std::filesystem;

fs::path absolute_normal(const fs::path& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) a = p;
  return a.lexically_normal();
}

std::vector<std::string> read_strings(const ConfigNode& node, const YAML::Node& raw, const std::string& key,
                                      const std::string& example) {
  std::vector<std::string> out;
  const auto list = node.optional_child(key);
  if (!list) return out;
  if (!list->is_sequence()) node.fail(key, "expected a list of strings, e.g. " + example);
  const YAML::Node raw_list = raw[key];
  for (std::size_t i = 0; i < list->size(); ++i) {
    const ConfigNode element = list->at(i);
    if (!element.is_scalar()) element.fail("", "expected a string, got a list or mapping");
    out.push_back(raw_list[i].Scalar());
  }
  return out;
}

std::vector<std::string> map_keys(const YAML::Node& raw) {
  std::vector<std::string> keys;
  if (!raw.IsMap()) return keys;
  for (const auto& item : raw) keys.push_back(item.first.Scalar());
  return keys;
}

bool valid_name(const std::string& name, const std::string& extra) {
  if (name.empty()) return false;
  for (const char c : name) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || extra.find(c) != std::string::npos)) return false;
  }
  return true;
}

bool valid_file_name(const std::string& name) {
  if (name.empty() || name == "." || name == "..") return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace hov::launch
