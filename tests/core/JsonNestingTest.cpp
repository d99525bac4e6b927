#include "latnav/core/JsonNesting.hpp"

#include <gtest/gtest.h>

#include <string>

using latnav::core::jsonNestingExcess;

TEST(JsonNesting, ShallowTextPasses) {
  EXPECT_FALSE(jsonNestingExcess("{\"a\": [1, 2, {\"b\": [3]}]}", 4));
  EXPECT_TRUE(jsonNestingExcess("{\"a\": [1, 2, {\"b\": [3]}]}", 3));
  EXPECT_FALSE(jsonNestingExcess("", 1));
  EXPECT_FALSE(jsonNestingExcess("[[]] [[]]", 2));  // depth goes back down between values
}

TEST(JsonNesting, ReportsTheBracketThatGoesTooDeep) {
  const auto at = jsonNestingExcess("{\n  \"a\": [[[1]]]\n}", 3);
  ASSERT_TRUE(at);
  EXPECT_EQ(at->line, 2u);
  EXPECT_EQ(at->column, 10u);  // the third '[' of line 2 opens level 4
  const auto deep = jsonNestingExcess(std::string(100000, '[') + std::string(100000, ']'));
  ASSERT_TRUE(deep);
  EXPECT_EQ(deep->line, 1u);
  EXPECT_EQ(deep->column, static_cast<std::size_t>(latnav::core::kMaxJsonDepth) + 1);
}

TEST(JsonNesting, BracketsInStringsAndEscapesDoNotCount) {
  EXPECT_FALSE(jsonNestingExcess("{\"a\": \"[[[[{{{{\"}", 1));
  EXPECT_FALSE(jsonNestingExcess("[\"\\\"[[[\"]", 1));  // an escaped quote does not end the string
  EXPECT_TRUE(jsonNestingExcess("[\"\\\\\", [[1]]]", 2));  // an escaped backslash does
  // Unbalanced closers never make the depth negative.
  EXPECT_TRUE(jsonNestingExcess("]]]]{{", 1));
}
