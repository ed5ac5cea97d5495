// SPDX-License-Identifier: MIT
// Locale-independent number text (curio/io/number_text.hpp).
#include <curio/io/number_text.hpp>

#include <charconv>
#include <system_error>

namespace curio {
namespace {

// 1e308 with 400 digits after the point needs about 710 characters.
constexpr int kMaxDigits = 400;

template <class... Format>
std::string to_text(double v, Format... format) {
  char buf[1024];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, format...);
  if (r.ec != std::errc()) return "nan";  // cannot happen within kMaxDigits
  return std::string(buf, r.ptr);
}

int clamp_digits(int digits) { return digits < 0 ? 0 : digits > kMaxDigits ? kMaxDigits : digits; }

}  // namespace

std::string format_fixed(double v, int digits) {
  return to_text(v, std::chars_format::fixed, clamp_digits(digits));
}

std::string format_general(double v, int precision) {
  // printf treats a precision of 0 as 1 for %g; to_chars does the same.
  return to_text(v, std::chars_format::general, clamp_digits(precision));
}

std::string format_shortest(double v) { return to_text(v); }

std::optional<double> parse_number_text(std::string_view text) {
  if (text.empty()) return std::nullopt;
  // from_chars takes a leading '-' but not '+'; "+-1" must stay an error.
  if (text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') return std::nullopt;
  }
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != end) return std::nullopt;
  return v;
}

}  // namespace curio
