// SPDX-License-Identifier: MIT
// One escaping function per output context (curio/engine/results/text_escape.hpp), each
// tried on a table of hostile strings.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <curio/engine/results/text_escape.hpp>

namespace curio {
namespace {

const std::vector<std::string> kHostile = {"a|b",
                                           "line\nbreak",
                                           "\\input{/etc/passwd}",
                                           "<script>alert(1)</script>",
                                           "<!--<script>",
                                           "=1+1",
                                           "+SUM(A1)",
                                           "-2",
                                           "@cmd",
                                           "\tTab",
                                           "50% & $x_1^2$ #~{}",
                                           "'=quoted",
                                           "*bold* `code`",
                                           "\"quoted\"",
                                           "plain label",
                                           ""};

// Reads escaped LaTeX as a TeX tokeniser would: every special character must come as one of
// the escapes latex_text writes.
bool only_text(const std::string& t) {
  const std::string specials = "&%$#_{}";
  for (size_t i = 0; i < t.size();) {
    bool command = false;
    for (const char* cmd : {"\\textbackslash{}", "\\textasciicircum{}", "\\textasciitilde{}"})
      if (t.compare(i, std::string(cmd).size(), cmd) == 0) {
        i += std::string(cmd).size();
        command = true;
        break;
      }
    if (command) continue;
    if (t[i] == '\\') {
      if (i + 1 >= t.size() || specials.find(t[i + 1]) == std::string::npos) return false;
      i += 2;
      continue;
    }
    if (specials.find(t[i]) != std::string::npos || t[i] == '^' || t[i] == '~' || t[i] == '\n')
      return false;
    ++i;
  }
  return true;
}

TEST(TextEscape, LatexHasNoActiveCharacterLeft) {
  for (const std::string& s : kHostile)
    EXPECT_TRUE(only_text(latex_text(s))) << s << " -> " << latex_text(s);
  EXPECT_FALSE(only_text("\\input{x}")) << "the checker itself";
  EXPECT_EQ(latex_text("skip_refused"), "skip\\_refused");
  EXPECT_EQ(latex_text("a\\b^c~d"), "a\\textbackslash{}b\\textasciicircum{}c\\textasciitilde{}d");
}

TEST(TextEscape, MarkdownCellStaysOneCell) {
  for (const std::string& s : kHostile) {
    const std::string t = markdown_cell(s);
    for (size_t i = 0; i < t.size(); ++i)
      if (t[i] == '|') {
        EXPECT_TRUE(i > 0 && t[i - 1] == '\\') << s << " -> " << t;
      }
    EXPECT_EQ(t.find('\n'), std::string::npos) << s;
    EXPECT_EQ(t.find('<'), std::string::npos) << s;
  }
  EXPECT_EQ(markdown_cell("Entropy+Context (skip_refused)"), "Entropy+Context (skip_refused)");
  EXPECT_EQ(markdown_cell("a|b<i>"), "a\\|b&lt;i&gt;");
}

TEST(TextEscape, HtmlTextHasNoMarkup) {
  for (const std::string& s : kHostile) {
    const std::string t = html_text(s);
    EXPECT_EQ(t.find('<'), std::string::npos) << s;
    EXPECT_EQ(t.find('"'), std::string::npos) << s;
  }
  EXPECT_EQ(html_text("a & <b> \"c\""), "a &amp; &lt;b&gt; &quot;c&quot;");
}

TEST(TextEscape, ScriptJsonCannotEndTheElementAndMeansTheSame) {
  for (const std::string& s : kHostile) {
    const nlohmann::json j = {{"label", s}, {"question", s + "</script><!--"}};
    const std::string t = script_json(j.dump());
    EXPECT_EQ(t.find('<'), std::string::npos) << s;
    EXPECT_EQ(t.find('>'), std::string::npos) << s;
    EXPECT_EQ(nlohmann::json::parse(t), j) << s;
  }
}

TEST(TextEscape, CsvTextCellsAreNeverFormulasAndReadBack) {
  for (const std::string& s : kHostile) {
    const std::string cell = csv_text_cell(s);
    ASSERT_GE(cell.size(), 2u);
    EXPECT_EQ(cell.front(), '"');
    EXPECT_EQ(cell.back(), '"');
    const char first = cell.size() > 2 ? cell[1] : '"';
    EXPECT_TRUE(first != '=' && first != '+' && first != '-' && first != '@' && first != '\t')
        << s << " -> " << cell;
    // What a CSV reader gives back: the quotes off, doubled quotes single.
    std::string inner;
    for (size_t i = 1; i + 1 < cell.size(); ++i) {
      inner += cell[i];
      if (cell[i] == '"') ++i;
    }
    EXPECT_EQ(csv_text_value(inner), s) << cell;
  }
  EXPECT_EQ(csv_text_cell("What color is the cube?"), "\"What color is the cube?\"");
  EXPECT_EQ(csv_text_cell("=1+1"), "\"'=1+1\"");
}

}  // namespace
}  // namespace curio
