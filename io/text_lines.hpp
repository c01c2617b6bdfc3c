#pragma once
/// Text helpers shared by the io/ parsers (internal to io/): the lines of a text, trimmed and
/// numbered, and ASCII lower-casing.

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/strings.hpp"

namespace fieldslam::io {

/// The '\n'-separated lines of a text, each trimmed of blanks (CR included), numbered from 1;
/// a text ending in '\n' has a last, empty line.
///   TextLines lines(text);
///   for (std::string_view line; lines.Next(&line);) { ... lines.number() ... }
class TextLines {
 public:
  explicit TextLines(std::string_view text) : text_(text) {}
  /// The next line into `line`; false after the last.
  bool Next(std::string_view* line) {
    if (at_ > text_.size()) return false;
    std::size_t end = text_.find('\n', at_);
    if (end == std::string_view::npos) end = text_.size();
    *line = core::Trim(text_.substr(at_, end - at_));
    at_ = end + 1;
    ++number_;
    return true;
  }
  /// The number of the line Next gave last (1-based).
  std::int64_t number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t at_ = 0;
  std::int64_t number_ = 0;
};

/// `s` with ASCII letters lower-cased.
inline std::string Lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace fieldslam::io
