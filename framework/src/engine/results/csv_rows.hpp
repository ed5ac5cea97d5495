// SPDX-License-Identifier: MIT
// results/csv_rows.hpp: reading curio's own CSV files strictly, with errors located at the
// file, line and column (private to the results folder).
#pragma once

#include <charconv>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <curio/errors.hpp>
#include <curio/io/number_text.hpp>

namespace curio {

/// One CSV line's cells, honouring double quotes.
std::vector<std::string> split_csv(const std::string& line);

/// One CSV row's cells, read strictly: the whole cell must be the number, within range.
struct Cells {
  const std::string& file;
  int line;
  const std::vector<std::string>& cells;

  ConfigError bad(size_t k, const std::string& name, const std::string& what) const {
    return ConfigError(file, line, 1,
                       "column '" + name + "': " + what + ", got '" + cells[k] + "'");
  }
  int integer(size_t k, const std::string& name, int lo) const {
    const std::string& t = cells[k];
    int v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
      throw bad(k, name, "expected an integer");
    if (v < lo) throw bad(k, name, "expected at least " + std::to_string(lo));
    return v;
  }
  double number(size_t k, const std::string& name, double lo, double hi) const {
    const std::string& t = cells[k];
    const std::optional<double> parsed = parse_number_text(t);
    if (!parsed || !std::isfinite(*parsed)) throw bad(k, name, "expected a number");
    const double v = *parsed;
    if (v < lo || v > hi)
      throw bad(k, name,
                "expected a value in [" + format_fixed(lo, 0) + ", " + format_fixed(hi, 0) + "]");
    return v;
  }
  bool flag(size_t k, const std::string& name) const {
    if (cells[k] != "0" && cells[k] != "1") throw bad(k, name, "expected 0 or 1");
    return cells[k] == "1";
  }
};

/// Calls `row` with every non-empty data line of a curio CSV: the file must open, its first
/// line must be `header`, and every row must have `columns` cells ("not a curio <kind> CSV").
void for_each_csv_row(const std::string& path, const std::string& header, size_t columns,
                      const char* kind, const std::function<void(const Cells&)>& row);

}  // namespace curio
