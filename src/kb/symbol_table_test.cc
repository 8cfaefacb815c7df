#include "kb/symbol_table.h"

#include <gtest/gtest.h>

#include <string>

namespace semloc::kb {
namespace {

TEST(SymbolTableTest, InternsInFirstSeenOrder) {
  SymbolTable t;
  EXPECT_EQ(t.size(), 0u);
  EXPECT_EQ(t.Intern("robot"), 0u);
  EXPECT_EQ(t.Intern("o2"), 1u);
  EXPECT_EQ(t.Intern("robot"), 0u);
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(t.Text(1), "o2");
  EXPECT_EQ(t.Find("o2"), 1u);
  EXPECT_FALSE(t.Find("o3").has_value());
}

TEST(SymbolTableTest, UnicodeEmptyAndEmbeddedNulTexts) {
  SymbolTable t;
  const std::string kanji = "\xe5\xbb\x8a\xe4\xb8\x8b";  // 廊下 (corridor)
  const std::string emoji = "\xf0\x9f\xa4\x96";          // 🤖
  const std::string with_nul("a\0b", 3);
  const uint32_t a = t.Intern(kanji);
  const uint32_t b = t.Intern(emoji);
  const uint32_t c = t.Intern("");
  const uint32_t d = t.Intern(with_nul);
  EXPECT_EQ(t.size(), 4u);
  EXPECT_EQ(t.Text(a), kanji);
  EXPECT_EQ(t.Text(b), emoji);
  EXPECT_EQ(t.Text(c), "");
  EXPECT_EQ(t.Text(d), with_nul);
  EXPECT_EQ(t.Find(std::string_view("a\0b", 3)), d);
  EXPECT_FALSE(t.Find("a").has_value());
}

TEST(SymbolTableTest, TextViewsStayValidWhileTheTableGrows) {
  SymbolTable t;
  std::string_view first = t.Text(t.Intern("first-symbol-long-enough-to-allocate"));
  for (int i = 0; i < 10000; ++i) t.Intern("s" + std::to_string(i));
  EXPECT_EQ(first, "first-symbol-long-enough-to-allocate");
  // Rebuilding by interning the same texts in the same order gives the same ids.
  SymbolTable again;
  for (uint32_t id = 0; id < t.size(); ++id) EXPECT_EQ(again.Intern(t.Text(id)), id);
}

TEST(SymbolTableTest, TruncateForgetsTheNewestSymbolsOnly) {
  SymbolTable t;
  t.Intern("kept");
  t.Intern("gone");
  t.Intern("also gone");
  t.Truncate(1);
  EXPECT_EQ(t.size(), 1u);
  EXPECT_EQ(t.text_bytes(), 4u);
  EXPECT_EQ(t.Text(0), "kept");
  EXPECT_FALSE(t.Find("gone").has_value());
  EXPECT_EQ(t.Intern("also gone"), 1u);  // the freed id is given again
  EXPECT_EQ(t.Intern("kept"), 0u);
  t.Truncate(5);  // beyond the size: nothing happens
  EXPECT_EQ(t.size(), 2u);
}

}  // namespace
}  // namespace semloc::kb
