#pragma once
// Small helpers for reading a stack file strictly (core/config.hpp), shared by stack.cpp,
// placement.cpp and discovery.cpp. ConfigNode checks keys, types and values; what it has no
// accessor for (the text of list elements, the keys of a free-form mapping) is read from the same
// file parsed directly with yaml-cpp, node for node.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace hov::launch {

std::filesystem::path absolute_normal(const std::filesystem::path& p);

/// The optional list of strings `key` of `node` (`raw` is the same mapping, parsed directly);
/// empty when absent. `example` shows the expected form in the error.
std::vector<std::string> read_strings(const ConfigNode& node, const YAML::Node& raw, const std::string& key,
                                      const std::string& example);

/// The keys of the mapping `raw`, in file order (duplicates are left to ConfigNode::finish()).
std::vector<std::string> map_keys(const YAML::Node& raw);

/// Every character is a lower-case letter, a digit or one of `extra`; not empty.
bool valid_name(const std::string& name, const std::string& extra = "_");

/// A name usable as one file name: letters, digits, '_', '.', '-'; not "." or "..".
bool valid_file_name(const std::string& name);

}  // namespace hov::launch
