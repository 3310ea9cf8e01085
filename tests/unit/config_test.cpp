// The strict YAML reader (common/core/config.hpp).
#include <gtest/gtest.h>

#include <filesystem>

#include "core/config.hpp"

namespace {

using hov::ConfigError;
using hov::ConfigNode;

TEST(Config, ErrorsNameTheFileTheKeyAndTheLine) {
  const ConfigNode node = ConfigNode::load_string("a: 1\nb:\n  c: x\n", "test.yaml");
  try {
    node.child("b").get_double("c");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "test.yaml: b.c (line 3): expected a number, got 'x'");
  }
}

TEST(Config, WhereDoesNotChangeTheDocument) {
  // Bug: where(key) assigned node_[key] to a copy of node_, and a yaml-cpp Node copy is a reference:
  // the document's top level was replaced by the value of `key`.
  const ConfigNode node = ConfigNode::load_string("a: 1\nb: 2\n", "test.yaml");
  EXPECT_EQ(node.where("a"), "test.yaml: a (line 1)");
  EXPECT_TRUE(node.has("a"));
  EXPECT_TRUE(node.has("b"));
  EXPECT_EQ(node.get_double("a"), 1.0);
  EXPECT_EQ(node.get_double("b"), 2.0);
  node.finish();
  // And unknown keys are still found afterwards.
  const ConfigNode other = ConfigNode::load_string("a: 1\ntypo: 2\n", "test.yaml");
  (void)other.where("a");
  (void)other.get_double("a");
  EXPECT_THROW(other.finish(), ConfigError);
}

TEST(Config, UnknownKeysAndEmptyValuesAreErrors) {
  const ConfigNode node = ConfigNode::load_string("a: 1\nb:\n", "test.yaml");
  EXPECT_THROW(node.get_double("b", 0.0), ConfigError);
  const ConfigNode typo = ConfigNode::load_string("vehicle_id: 1\nvehicle_idd: 2\n", "test.yaml");
  (void)typo.get_int("vehicle_id", 1, 0, 10);
  try {
    typo.finish();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle_idd"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

// Issue 13: what a file says is checked and echoed safely.
std::string error_of(const std::string& text) {
  try {
    const ConfigNode node = ConfigNode::load_string(text, "t.yaml");
    node.get_doubles_in("v", 3, -1.0, 1.0);
    node.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ASecondDocumentIsAnErrorNotIgnored) {
  EXPECT_NE(error_of("v: [0, 0, 0]\n---\nv: [5, 5, 5]\n").find("t.yaml: line 2: a second YAML document"), std::string::npos)
      << error_of("v: [0, 0, 0]\n---\nv: [5, 5, 5]\n");
}

TEST(Config, ListElementsAreRangeCheckedByName) {
  EXPECT_NE(error_of("v: [0, 2, 0]\n").find("t.yaml: v[1] (line 1): value 2 out of range [-1, 1]"), std::string::npos)
      << error_of("v: [0, 2, 0]\n");
}

TEST(Config, ANonScalarKeyIsNamedNotABadConversion) {
  const std::string error = error_of("v: [0, 0, 0]\n? [a, b]\n: 1\n");
  EXPECT_NE(error.find("key must be a plain name"), std::string::npos) << error;
  EXPECT_EQ(error.find("bad conversion"), std::string::npos) << error;
}

TEST(Config, NonPrintableBytesAreEscapedInMessages) {
  const std::string error = error_of("v: [0, \xff\xfe, 0]\n");
  EXPECT_NE(error.find("'\\xff\\xfe'"), std::string::npos) << error;
  for (const char c : error) EXPECT_TRUE(static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f);
  EXPECT_EQ(hov::printable("a\tb\xc3\xa9"), "a\\x09b\\xc3\\xa9");
}

TEST(Config, AnOverrideReplacesOneDottedKeyAndKeepsTheFile) {
  const ConfigNode base = ConfigNode::load_string("a: {b: 1, c: [1, 2]}\nd: x\n", "/some/dir/t.yaml");
  const ConfigNode changed = base.with_override("a.b", "2").with_override("e.f.g", "[3, 4]").with_override("a.c", "{k: 5}");
  EXPECT_EQ(changed.child("a").get_int("b", 0, 0, 9), 2);
  EXPECT_EQ(changed.child("e").child("f").get_doubles("g"), (std::vector<double>{3, 4}));
  EXPECT_EQ(changed.child("a").child("c").get_int("k", 0, 0, 9), 5);
  EXPECT_EQ(changed.get_string("d"), "x");
  EXPECT_EQ(changed.resolve_path("v.yaml"), std::filesystem::path("/some/dir/v.yaml"));
  EXPECT_EQ(base.child("a").get_int("b", 0, 0, 9), 1);  // the original is unchanged
  EXPECT_EQ(base.child("a").keys(), (std::vector<std::string>{"b", "c"}));
  EXPECT_EQ(base.child("a").child("c").flow_text(), "[1, 2]");
  auto error = [&](const std::string& key, const std::string& value) {
    try {
      (void)base.with_override(key, value);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("d.x", "1").find("/some/dir/t.yaml: override d.x = 1: 'd' is not a mapping"), std::string::npos)
      << error("d.x", "1");
  EXPECT_NE(error("a.b", "[1,").find("not a YAML value"), std::string::npos) << error("a.b", "[1,");
  EXPECT_NE(error("a..b", "1").find("an empty key"), std::string::npos) << error("a..b", "1");
  EXPECT_THROW((void)base.child("a").with_override("b", "1"), ConfigError);  // the whole file only
  // An error about an overridden value says so, not a line of the file it never was in.
  const std::string range = [&] {
    try {
      (void)changed.child("a").get_int("b", 0, 5, 9);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  }();
  EXPECT_NE(range.find("/some/dir/t.yaml: a.b (override): value 2 out of range"), std::string::npos) << range;
}

// Found by tests/fuzz/config_fuzz.cpp: on these four bytes yaml-cpp 0.7's YAML::LoadAll never
// returns (it reports documents without end, memory grows until the process is killed), so every
// program hung on such a file. The loader asks the parser for at most two documents.
TEST(Config, GarbageThatMadeTheParserLoopForeverIsAnError) {
  EXPECT_THROW(ConfigNode::load_string(",\x9e\x08" "5", "garbage.yaml"), ConfigError);
}

}  // namespace
