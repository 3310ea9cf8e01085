// hov_pki_policy: the reader of hov_pki's policy files (deploy/security/policy.yaml: who may publish
// what under DDS Security; a PKI's extra_identities.yaml). hov_pki (tools/pki/hov_pki, bash and
// openssl) runs it from its own bin/ directory (or $HOV_PKI_POLICY) and reads what it prints
// instead of parsing YAML itself.
//
//   hov_pki_policy FILE                          check FILE, print one line per identity
//   hov_pki_policy --identity NAME --publish L   check one identity given on the command line
//
// A policy is a YAML mapping, one identity per key: `name: [topic, ...]`, the topics it may
// publish, or equivalently `name: {publish: [topic, ...]}`; the long form may add `domains: replay`
// (the identity publishes its topics only on the PKI's replay domains, hov_pki init
// --replay-domains: the player) or `domains: all` (the default). It is read strictly (core/config.hpp):
// every error names the file, the key and the line. A topic that is not one of the system's
// (common/middleware/topics.hpp, the one topic table) is a warning, not an error: most likely a
// typo, but a policy may grant a topic ahead of its code.
//
// Output, on success: one line per identity, in the file's order, `NAME LINE DOMAINS [TOPIC ...]`
// (space-separated; LINE is the line of NAME in the file, "-" for --identity; DOMAINS `all` or
// `replay`, always `all` for --identity; duplicates of --publish dropped). Messages on stderr: `warning: ...` (exit status unchanged), `error: ...`.
// Exit 0 valid, 1 invalid, 2 bad command line.
#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "middleware/topics.hpp"

namespace {

using hov::ConfigError;
using hov::ConfigNode;
using hov::printable;

struct Identity {
  std::string name;
  std::string line;  ///< of its name in the file; "-" when given on the command line
  std::vector<std::string> topics;
  std::string domains = "all";  ///< where it may publish them: "all" the PKI's domains, "replay" its replay domains
};

constexpr const char* kNameRule = "expected a letter, then letters, digits, _ or - (at most 63)";
constexpr const char* kTopicRule = "expected a topic name (letters, digits, _ and /, e.g. hov/state)";

bool is_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

/// A letter, then letters, digits, _ or -, at most 63: the CN of its certificate and a directory name.
bool valid_identity_name(const std::string& name) {
  if (name.empty() || name.size() > 63 || !is_letter(name[0])) return false;
  for (const char c : name) {
    if (!is_letter(c) && !is_digit(c) && c != '_' && c != '-') return false;
  }
  return true;
}

/// Segments of letters, digits and _, separated by single slashes ("hov/state").
bool valid_topic_name(const std::string& topic) {
  if (topic.empty() || topic.front() == '/' || topic.back() == '/') return false;
  char previous = '/';
  for (const char c : topic) {
    if (c == '/') {
      if (previous == '/') return false;
    } else if (!is_letter(c) && !is_digit(c) && c != '_') {
      return false;
    }
    previous = c;
  }
  return true;
}

/// Whether `topic` is in the system's topic table (mw::for_each_topic).
bool known_topic(const std::string& topic) {
  return hov::mw::with_topic(topic, [](const auto&) {});
}

void warn_unknown_topic(const std::string& where, const std::string& topic) {
  std::cerr << "warning: " << where << ": topic '" << printable(topic) << "' is not one of the system's topics ("
            << hov::mw::topic_names() << ")\n";
}

/// The topics of one identity: a YAML list of topic names, none twice.
std::vector<std::string> read_topics(const ConfigNode& list) {
  if (!list.is_sequence()) {
    const std::string got = list.is_map() ? std::string("a mapping") : "'" + printable(list.as_string()) + "'";
    list.fail("", "expected the list of topics it may publish, [topic, ...], got " + got);
  }
  std::vector<std::string> topics;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const ConfigNode item = list.at(i);
    if (item.is_map() || item.is_sequence()) item.fail("", "expected a topic name, got a list or mapping");
    if (!item.is_scalar()) item.fail("", "empty topic in the list");
    std::string topic;
    try {
      topic = item.as_string();
    } catch (const ConfigError&) {  // the one reason for a scalar: it is empty ("")
      item.fail("", "empty topic in the list");
    }
    if (!valid_topic_name(topic)) item.fail("", "topic '" + printable(topic) + "': " + kTopicRule);
    if (!known_topic(topic)) warn_unknown_topic(item.where(), topic);
    for (const auto& earlier : topics) {
      if (earlier == topic) item.fail("", "topic '" + topic + "' listed twice");
    }
    topics.push_back(topic);
  }
  return topics;
}

/// Every identity of a policy file, in the file's order.
std::vector<Identity> read_policy(const std::string& file) {
  const ConfigNode root = ConfigNode::load_file(file);
  if (!root.is_map()) {
    if (!root.is_scalar() && !root.is_sequence()) return {};  // empty, or only comments: no identities
    root.fail("", "expected a mapping, one identity per line: name: [topic, ...]");
  }
  // The lines of the names (ConfigNode gives those of the values), and the duplicates, which a
  // ConfigNode looks up as the first of them. As hov_launch reads its stack files' argument lists.
  YAML::Node raw;
  try {
    raw = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": " + e.what());
  }
  std::vector<Identity> identities;
  std::map<std::string, std::string> line_of;
  for (const auto& entry : raw) {
    const std::string line = std::to_string(entry.first.Mark().line + 1);
    if (!entry.first.IsScalar()) {
      throw ConfigError(file + ": <top level> (line " + line + "): an identity's name must be a plain name, not a list or mapping");
    }
    Identity identity{entry.first.Scalar(), line, {}, "all"};
    const std::string where = file + ": " + printable(identity.name) + " (line " + line + ")";
    if (!valid_identity_name(identity.name)) {
      throw ConfigError(where + ": identity name '" + printable(identity.name) + "': " + kNameRule);
    }
    if (const auto first = line_of.find(identity.name); first != line_of.end()) {
      throw ConfigError(where + ": identity '" + identity.name + "' is already defined at line " + first->second);
    }
    line_of[identity.name] = line;
    if (!root.has(identity.name)) {
      throw ConfigError(where + ": no list of topics; write '" + identity.name +
                        ": []' for an identity that publishes only its status");
    }
    const ConfigNode value = root.child(identity.name);
    if (value.is_map()) {  // the long form, {publish: [...], domains: all | replay}
      const std::optional<ConfigNode> publish = value.optional_child("publish");
      identity.domains = value.get_choice("domains", "all", {"all", "replay"});
      value.finish();
      if (publish) identity.topics = read_topics(*publish);
    } else {
      identity.topics = read_topics(value);
    }
    identities.push_back(std::move(identity));
  }
  root.finish();
  return identities;
}

/// An identity given on the command line (hov_pki identity DIR NAME --publish LIST): LIST is
/// comma-separated, a topic listed twice counts once, '' is none.
Identity read_command_line_identity(const std::string& name, const std::string& publish) {
  if (!valid_identity_name(name)) throw ConfigError("identity name '" + printable(name) + "': " + kNameRule);
  Identity identity{name, "-", {}, "all"};
  if (publish.empty()) return identity;
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(publish + ",");  // every item ends with a comma
  while (std::getline(in, item, ',')) items.push_back(item);
  for (const auto& t : items) {
    if (t.empty()) throw ConfigError("--publish: empty topic in '" + printable(publish) + "'");
  }
  for (const auto& t : items) {
    if (!valid_topic_name(t)) throw ConfigError("--publish: topic '" + printable(t) + "': " + kTopicRule);
    if (!known_topic(t)) warn_unknown_topic("--publish", t);
    bool seen = false;
    for (const auto& earlier : identity.topics) seen = seen || earlier == t;
    if (!seen) identity.topics.push_back(t);
  }
  return identity;
}

void print(const std::vector<Identity>& identities) {
  std::string out;
  for (const auto& identity : identities) {
    out += identity.name + " " + identity.line + " " + identity.domains;
    for (const auto& t : identity.topics) out += " " + t;
    out += "\n";
  }
  std::fputs(out.c_str(), stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Check a DDS Security policy of hov_pki (who may publish what) and print it, one line per identity.",
               "hov_pki_policy"};
  std::string file, identity_name, publish;
  auto* file_option = app.add_option("file", file, "Policy file (YAML), e.g. deploy/security/policy.yaml");
  auto* identity_option =
      app.add_option("--identity", identity_name, "Check one identity NAME given on the command line (with --publish), not a file");
  auto* publish_option = app.add_option("--publish", publish, "Its comma-separated topics ('' for none)");
  identity_option->excludes(file_option)->needs(publish_option);
  publish_option->needs(identity_option);
  app.footer(
      "A policy is a YAML mapping, one identity per key: `name: [topic, ...]`, the topics it may publish\n"
      "(or `name: {publish: [topic, ...], domains: replay}`: only on the PKI's replay domains). Names: a\n"
      "letter, then letters, digits, _ or - (at most 63).\n"
      "Every error names the file, the key and the line; a topic that is not one of the system's is a\n"
      "warning. The system's topics (common/middleware/topics.hpp, mw::for_each_topic):\n  " +
      hov::mw::topic_names() +
      "\n\n"
      "Prints, when the policy is valid, one line per identity in the file's order: NAME LINE DOMAINS\n"
      "[TOPIC ...] (LINE: the line of NAME in the file; \"-\" for --identity, whose duplicate topics are\n"
      "dropped; DOMAINS: all or replay).\n"
      "Messages on stderr (\"warning: ...\", \"error: ...\"). Exit 0 valid, 1 invalid, 2 bad command line.\n"
      "hov_pki (tools/pki/hov_pki) runs this program from its own directory, or $HOV_PKI_POLICY.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!*file_option && !*identity_option) {
    std::cerr << "error: expected a policy FILE, or --identity NAME --publish LIST (see hov_pki_policy --help)\n";
    return 2;
  }
  try {
    if (*identity_option) {
      print({read_command_line_identity(identity_name, publish)});
    } else {
      print(read_policy(file));
    }
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
