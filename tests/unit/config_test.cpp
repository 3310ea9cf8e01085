// The strict YAML reader (common/core/config.hpp).
#include <gtest/gtest.h>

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

}  // namespace
