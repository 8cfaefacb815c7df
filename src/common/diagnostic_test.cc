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

TEST(Diagnostic, NoSourceNoCaret) {
  Diagnostic d;
  d.severity = Diagnostic::Severity::kWarning;
  d.location = {"p.dl", 9, 1};
  d.message = "unused";
  EXPECT_EQ(d.Render(""), "p.dl:9:1: warning: unused\n");
}

TEST(LineOf, HandlesEdges) {
  EXPECT_EQ(LineOf("a\nb\r\nc", 2), "b");
  EXPECT_EQ(LineOf("a\nb", 3), "");
  EXPECT_EQ(LineOf("a", 0), "");
}

}  // namespace
}  // namespace semloc
