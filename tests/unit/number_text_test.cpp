// SPDX-License-Identifier: MIT
// Numbers as text in every locale (curio/io/number_text.hpp).
#include <clocale>
#include <cmath>
#include <cstdio>
#include <limits>
#include <locale>
#include <string>

#include <gtest/gtest.h>

#include <curio/io/number_text.hpp>

namespace {

std::string printf_text(const char* format, int digits, double v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, digits, v);
  return buf;
}

const double kValues[] = {0.0,    -0.0, 0.05, 0.5,        1.0 / 3.0, 2.0 / 3.0, 12.345,
                          -7.125, 1e-4, 1e-7, 123456.789, 1e15,      1e21,      -1e300,
                          0.125,  2.5,  3.5,  0.005,      0.015,     99.95,     1e-310};

TEST(NumberText, FixedAndGeneralMatchPrintfInTheCLocale) {
  ASSERT_STREQ(std::setlocale(LC_NUMERIC, nullptr), "C");
  for (const double v : kValues)
    for (int digits : {0, 1, 2, 3, 4, 6, 9}) {
      EXPECT_EQ(curio::format_fixed(v, digits), printf_text("%.*f", digits, v))
          << v << " " << digits;
      EXPECT_EQ(curio::format_general(v, digits), printf_text("%.*g", digits, v))
          << v << " " << digits;
    }
  EXPECT_EQ(curio::format_general(1e-4), "0.0001");
  EXPECT_EQ(curio::format_general(3e-5), "3e-05");
}

TEST(NumberText, ShortestReadsBackExactly) {
  for (const double v : kValues) {
    const auto back = curio::parse_number_text(curio::format_shortest(v));
    ASSERT_TRUE(back.has_value()) << v;
    EXPECT_EQ(*back, v);
  }
  EXPECT_EQ(curio::format_shortest(0.1), "0.1");
}

TEST(NumberText, ParseTakesTheWholeTextOrNothing) {
  EXPECT_EQ(curio::parse_number_text("0.05"), 0.05);
  EXPECT_EQ(curio::parse_number_text("+1.5"), 1.5);
  EXPECT_EQ(curio::parse_number_text("-2e3"), -2000.0);
  EXPECT_EQ(curio::parse_number_text(".5"), 0.5);
  EXPECT_TRUE(std::isinf(*curio::parse_number_text("inf")));
  for (const char* bad :
       {"", "+", "+-1", "++1", " 1", "1 ", "0,05", "1.5x", "0x10", "1e999", "e5", "--1"})
    EXPECT_FALSE(curio::parse_number_text(bad).has_value()) << "'" << bad << "'";
}

// A decimal comma and grouped thousands as the C++ global locale: iostreams would write
// "1.234,5"; curio's text does not change.
struct CommaPunct : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

TEST(NumberText, AGlobalLocaleWithADecimalCommaChangesNothing) {
  const std::locale before;
  std::locale::global(std::locale(std::locale::classic(), new CommaPunct));
  const std::string fixed = curio::format_fixed(1234.5, 1), general = curio::format_general(0.05);
  const auto parsed = curio::parse_number_text("1234.5");
  std::locale::global(before);
  EXPECT_EQ(fixed, "1234.5");
  EXPECT_EQ(general, "0.05");
  EXPECT_EQ(parsed, 1234.5);
}

}  // namespace
