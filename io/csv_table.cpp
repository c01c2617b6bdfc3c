#include "io/csv_table.hpp"

#include <cmath>
#include <set>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/file_bytes.hpp"
#include "io/text_lines.hpp"

namespace fieldslam::io {

namespace {

std::vector<std::string> Cells(std::string_view line) {
  std::vector<std::string> out;
  for (std::string_view cell : core::Split(line, ",", false)) {
    out.emplace_back(core::Trim(cell));
  }
  return out;
}

}  // namespace

std::optional<std::size_t> CsvTable::ColumnIndex(const std::string& name) const {
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c] == name) return c;
  }
  return std::nullopt;
}

std::vector<double> CsvTable::NumericColumn(const std::string& name) const {
  const std::optional<std::size_t> c = ColumnIndex(name);
  if (!c) {
    std::string list;
    for (const auto& h : header) list += (list.empty() ? "" : ", ") + h;
    const std::string close = core::ClosestMatch(name, header);
    throw core::Error(
        core::ErrorKind::kInput,
        core::ErrorLocation{source, header_line, std::nullopt, std::nullopt, std::nullopt, name},
        "no column '" + name + "'" + (close.empty() ? "" : " (did you mean '" + close + "'?)") +
            "; the columns are: " + list);
  }
  std::vector<double> v(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::optional<double> x = core::ParseDouble(rows[r][*c]);
    if (!x || !std::isfinite(*x)) {
      throw core::Error(core::ErrorKind::kInput,
                        core::ErrorLocation{source, lines[r], static_cast<std::int64_t>(*c + 1),
                                            std::nullopt, std::nullopt, name},
                        "expected a finite number, found '" + rows[r][*c] + "'");
    }
    v[r] = *x;
  }
  return v;
}

CsvTable ParseCsvTable(const std::string& text, const std::string& name) {
  CsvTable t;
  t.source = name;
  TextLines lines(text);
  for (std::string_view line; lines.Next(&line);) {
    const std::int64_t line_no = lines.number();
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string> cells = Cells(line);
    if (t.header.empty()) {
      std::set<std::string> seen;
      for (const auto& h : cells) {
        if (h.empty() || !seen.insert(h).second) {
          core::ThrowInput(
              name, line_no,
              "header: column names must be non-empty and distinct (found '" + h + "')");
        }
      }
      t.header = std::move(cells);
      t.header_line = line_no;
      continue;
    }
    if (cells.size() != t.header.size()) {
      core::ThrowInput(name, line_no,
                       "expected " + std::to_string(t.header.size()) +
                           " comma-separated cells (as in the header), found " +
                           std::to_string(cells.size()));
    }
    t.rows.push_back(std::move(cells));
    t.lines.push_back(line_no);
  }
  if (t.header.empty()) core::ThrowInput(name, std::nullopt, "no header line (empty file)");
  return t;
}

CsvTable ReadCsvTable(const std::string& path) { return ParseCsvTable(ReadFileBytes(path), path); }

}  // namespace fieldslam::io
