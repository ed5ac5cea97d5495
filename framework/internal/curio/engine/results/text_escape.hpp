// SPDX-License-Identifier: MIT
// curio/engine/results/text_escape.hpp: text from users (policy labels, split and schema
// names, questions, answers) written into another language stays text there. One function
// per context, since what is harmless in one is markup in the next: a '|' breaks a Markdown
// table, "\input{x}" runs in LaTeX, "</script>" ends a script, "=1+1" is a spreadsheet formula.
#pragma once

#include <string>
#include <string_view>

namespace curio {

/// For LaTeX text mode: the ten special characters become their text commands ("\&", "\_",
/// "\textbackslash{}", ...), control characters become spaces.
std::string latex_text(std::string_view s);

/// For one cell of a Markdown table (GitHub's dialect): '|', '\', '`' and '*' are escaped
/// with a backslash, '<', '>' and '&' become HTML entities (rendered Markdown passes HTML
/// through), line breaks and other control characters become spaces.
std::string markdown_cell(std::string_view s);

/// For HTML text and double-quoted attribute values (the only kind curio writes): & < > "
/// as entities.
std::string html_text(std::string_view s);

/// JSON text (nlohmann's dump) made safe inside an HTML <script> element: every '<', '>' and
/// '&' becomes its \u escape, so no string can end the element ("</script>") or start an HTML
/// comment ("<!--") whatever it holds; the JSON means the same.
std::string script_json(std::string_view json);

/// One text cell of a CSV file: always in double quotes (inner quotes doubled). A cell that
/// begins with '=', '+', '-', '@', a tab or a carriage return would be run as a formula by a
/// spreadsheet; it is written with a leading apostrophe, which csv_text_value() removes.
std::string csv_text_cell(std::string_view s);

/// The text of a cell written by csv_text_cell, after the CSV reader took off the quotes.
std::string csv_text_value(std::string_view cell);

}  // namespace curio
