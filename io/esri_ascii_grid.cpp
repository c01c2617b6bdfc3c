#include "io/esri_ascii_grid.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/file_bytes.hpp"
#include "io/text_lines.hpp"

namespace fieldslam::io {

namespace {

bool StartsWithLetter(std::string_view s) {
  return !s.empty() && std::isalpha(static_cast<unsigned char>(s.front())) &&
         Lower(s.substr(0, 3)) != "nan" && Lower(s.substr(0, 3)) != "inf";
}

std::size_t PositiveCount(const std::string& name, std::int64_t line, const std::string& key,
                          const std::string& text) {
  const std::optional<long long> v = core::ParseInt(text);
  if (!v || *v <= 0) {
    core::ThrowInput(name, line, key + " must be a positive integer, found '" + text + "'");
  }
  return static_cast<std::size_t>(*v);
}

}  // namespace

AsciiGrid ParseEsriAsciiGrid(const std::string& text, const std::string& name) {
  AsciiGrid g;
  g.source = name;
  std::map<std::string, std::pair<std::string, std::int64_t>> header;
  bool in_body = false;
  std::size_t expected = 0;
  std::int64_t last_line = 0;
  TextLines lines(text);
  for (std::string_view line; lines.Next(&line);) {
    const std::int64_t line_no = lines.number();
    if (line.empty()) continue;
    if (!in_body && StartsWithLetter(line)) {
      const auto words = core::Split(line, " \t");
      if (words.size() != 2) {
        core::ThrowInput(name, line_no, "header line must be 'key value'");
      }
      const std::string key = Lower(words[0]);
      if (header.count(key)) core::ThrowInput(name, line_no, "repeated header key " + key);
      header[key] = {std::string(words[1]), line_no};
      continue;
    }
    if (!in_body) {
      in_body = true;
      const auto need = [&](const std::string& key) -> const std::pair<std::string, std::int64_t>& {
        const auto it = header.find(key);
        if (it == header.end()) {
          core::ThrowInput(name, line_no, "missing header key " + key + " before the values");
        }
        return it->second;
      };
      const auto number = [&](const std::string& key) {
        const auto& [value, l] = need(key);
        const std::optional<double> v = core::ParseDouble(value);
        if (!v || !std::isfinite(*v)) {
          core::ThrowInput(name, l, key + " must be a finite number, found '" + value + "'");
        }
        return *v;
      };
      g.cols = PositiveCount(name, need("ncols").second, "ncols", need("ncols").first);
      g.rows = PositiveCount(name, need("nrows").second, "nrows", need("nrows").first);
      g.cell_size = number("cellsize");
      if (!(g.cell_size > 0.0)) core::ThrowInput(name, need("cellsize").second, "cellsize <= 0");
      const bool x_center = header.count("xllcenter") > 0;
      const bool y_center = header.count("yllcenter") > 0;
      const double half = 0.5 * g.cell_size;
      g.x_left = x_center ? number("xllcenter") - half : number("xllcorner");
      const double y_bottom = y_center ? number("yllcenter") - half : number("yllcorner");
      g.y_top = y_bottom + static_cast<double>(g.rows) * g.cell_size;
      if (header.count("nodata_value")) g.nodata = number("nodata_value");
      if (g.cols > std::numeric_limits<std::size_t>::max() / g.rows) {
        core::ThrowInput(name, need("nrows").second, "nrows x ncols does not fit in memory");
      }
      expected = g.rows * g.cols;
      // The header is not trusted with the allocation: a value takes two characters at least.
      g.values.reserve(std::min(expected, text.size() / 2 + 1));
    }
    for (std::string_view word : core::Split(line, " \t")) {
      const std::optional<double> v = core::ParseDouble(word);
      if (!v || !std::isfinite(*v)) {
        core::ThrowInput(name, line_no,
                         "expected a finite elevation, found '" + std::string(word) +
                             "' (mark missing cells with NODATA_value)");
      }
      if (g.values.size() == expected) {
        core::ThrowInput(name, line_no,
                         "more values than nrows x ncols = " + std::to_string(expected));
      }
      g.values.push_back(g.nodata && *v == *g.nodata ? std::numeric_limits<double>::quiet_NaN()
                                                     : *v);
    }
    last_line = line_no;
  }
  if (!in_body) core::ThrowInput(name, std::nullopt, "no grid values after the header");
  if (g.values.size() != expected) {
    core::ThrowInput(name, last_line,
                     "found " + std::to_string(g.values.size()) +
                         " values, expected nrows x "
                         "ncols = " +
                         std::to_string(expected));
  }
  return g;
}

AsciiGrid ReadEsriAsciiGrid(const std::string& path) {
  return ParseEsriAsciiGrid(ReadFileBytes(path), path);
}

}  // namespace fieldslam::io
