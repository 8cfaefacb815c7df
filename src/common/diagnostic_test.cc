#include "common/diagnostic.h"

#include <gtest/gtest.h>

namespace semloc {
namespace {

TEST(SourceLocation, PrintsWhatIsKnown) {
  EXPECT_EQ((SourceLocation{"a.dl", 3, 7}).ToString(), "a.dl:3:7");
  EXPECT_EQ((SourceLocation{"a.dl", 3, 0}).ToString(), "a.dl:3");
  EXPECT_EQ((SourceLocation{"", 1, 5}).ToString(), "1:5");
  EXPECT_EQ((SourceLocation{"a.dl", 0, 0}).ToString(), "a.dl");
}

TEST(Diagnostic, RendersCaretUnderColumn) {
  Diagnostic d;
  d.location = {"p.dl", 2, 5};
  d.message = "unexpected ')'";
  d.help = "remove it";
  std::string text = d.Render("first line\nabc )x\n");
  EXPECT_EQ(text,
            "p.dl:2:5: error: unexpected ')'\n"
            " 2 | abc )x\n"
            "   |     ^\n"
            "help: remove it\n");
}

TEST(Diagnostic, ControlCharactersAreShownEscapedAndTheCaretFollows) {
  Diagnostic d;
  d.location = {"<query>", 1, 5};
  d.message = "unexpected ')'";
  const std::string source("a\0\x1b\t)\x7f", 6);
  // a, then 4 + 4 columns for the two escapes, then the tab: 9 spaces and a tab.
  EXPECT_EQ(d.Render(source),
            "<query>:1:5: error: unexpected ')'\n"
            " 1 | a\\x00\\x1B\t)\\x7F\n"
            "   | " +
                std::string(9, ' ') + "\t^\n");
}

TEST(Diagnostic, NoSourceNoCaret) {
  Diagnostic d;
  d.severity = Diagnostic::Severity::kWarning;
  d.location = {"p.dl", 9, 1};
  d.message = "unused";
  EXPECT_EQ(d.Render(""), "p.dl:9:1: warning: unused\n");
}

// A line far longer than a terminal is shown as a window around the column,
// with the caret still under the offending character.
TEST(Diagnostic, LongLineIsShownAroundTheColumn) {
  std::string line(5000, 'a');
  line[3000] = 'X';
  Diagnostic d;
  d.location = {"f.dl", 1, 3001};
  d.message = "here";
  const std::string out = d.Render(line);
  EXPECT_LT(out.size(), 500u) << out;
  const size_t first = out.find('\n'), second = out.find('\n', first + 1);
  const std::string shown = out.substr(first + 1, second - first - 1);
  const std::string caret = out.substr(second + 1, out.find('\n', second + 1) - second - 1);
  EXPECT_NE(shown.find("..."), std::string::npos) << shown;
  ASSERT_EQ(caret.back(), '^');
  EXPECT_EQ(shown[caret.size() - 1], 'X') << shown << "\n" << caret;
  // Near the start: no leading "...", caret at the column.
  d.location.column = 3;
  const std::string start = d.Render(line);
  EXPECT_NE(start.find(" 1 | aaa"), std::string::npos) << start;
  EXPECT_NE(start.find("   |   ^"), std::string::npos) << start;
}

TEST(LineOf, HandlesEdges) {
  EXPECT_EQ(LineOf("a\nb\r\nc", 2), "b");
  EXPECT_EQ(LineOf("a\nb", 3), "");
  EXPECT_EQ(LineOf("a", 0), "");
}

}  // namespace
}  // namespace semloc
