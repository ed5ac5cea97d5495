// SPDX-License-Identifier: MIT
// Strict reading of curio's CSV files (results/csv_rows.hpp).
#include "engine/results/csv_rows.hpp"

#include <fstream>

namespace curio {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool in_quotes = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        in_quotes = false;
      else
        cur += c;
    } else if (c == '"') {
      in_quotes = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

void for_each_csv_row(const std::string& path, const std::string& header, size_t columns,
                      const char* kind, const std::function<void(const Cells&)>& row) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  std::string line;
  std::getline(in, line);
  if (line != header)
    throw ConfigError(path, 1, 1, std::string("not a curio ") + kind + " CSV (unexpected header)");
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    if (cells.size() != columns)
      throw ConfigError(
          path, line_no, 1,
          "expected " + std::to_string(columns) + " columns, got " + std::to_string(cells.size()));
    row(Cells{path, line_no, cells});
  }
}

}  // namespace curio
