// SPDX-License-Identifier: MIT
// curio/io/number_text.hpp: numbers as text, the same in every locale.
// printf, strtod, std::to_string(double) and iostreams follow the process's locale, which any
// plug-in may change (setlocale, std::locale::global): a German locale would turn 0.05 into
// "0,05" in every CSV, and curio could not read its own files back. Everything curio writes
// or parses as a number goes through these functions (std::to_chars and std::from_chars,
// which the standard defines without a locale).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace curio {

/// `v` with `digits` digits after the point, as printf's "%.*f" in the C locale.
std::string format_fixed(double v, int digits);

/// `v` as printf's "%.*g" in the C locale (`precision` significant digits).
std::string format_general(double v, int precision = 6);

/// `v` with the fewest digits that read back as exactly `v` ("0.1", "1e-05", "3").
std::string format_shortest(double v);

/// The whole of `text` as a number: an optional sign, digits with an optional point and
/// exponent, "inf" or "nan". Nothing else (no spaces, no trailing text, no hexadecimal, no
/// locale's decimal comma); std::nullopt otherwise. Out-of-range values give std::nullopt.
std::optional<double> parse_number_text(std::string_view text);

}  // namespace curio
