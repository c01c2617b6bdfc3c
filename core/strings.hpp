#pragma once
/// Small text helpers shared by the parsers: strict number parsing, splitting, suggestions.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fieldslam::core {

/// The text without leading and trailing blanks (space, tab, CR, LF).
std::string_view Trim(std::string_view s);
/// Splits on any of `delims`; empty fields between repeated delimiters are dropped when
/// `skip_empty`.
std::vector<std::string_view> Split(std::string_view s, std::string_view delims,
                                    bool skip_empty = true);
/// A double from the whole of `s` (after trimming), or nullopt. Accepts "nan"/"inf" forms;
/// callers decide whether non-finite values are allowed.
std::optional<double> ParseDouble(std::string_view s);
/// A signed 64-bit integer from the whole of `s` (after trimming), or nullopt.
std::optional<long long> ParseInt(std::string_view s);
/// Nanoseconds of a decimal number of seconds ("1403715273.262142"), exact for plain decimals
/// (no rounding through double); exponent forms fall back to double. nullopt if not a number.
std::optional<long long> ParseSecondsAsNanos(std::string_view s);
/// Levenshtein edit distance.
std::size_t EditDistance(std::string_view a, std::string_view b);
/// The candidate closest to `word` when it is close enough to be a likely typo, else "".
std::string ClosestMatch(std::string_view word, const std::vector<std::string>& candidates);
/// Shortest decimal text that reads back to exactly `v` ("0.1", "1e-06", "nan", "inf").
std::string FormatDouble(double v);
/// `s` safe inside HTML text and attribute values (& < > " escaped).
std::string HtmlEscape(std::string_view s);
/// `v` with `digits` decimals ("%.*f").
std::string FormatFixed(double v, int digits);

}  // namespace fieldslam::core
