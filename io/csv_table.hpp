#pragma once
/// A small comma-separated table with a header row, for series such as widths and heights
/// measured along a canal (the irrigation paper's segmentation accuracy input).
///
/// Layout: the first line that is neither blank nor starts with '#' is the header (column
/// names, trimmed); every following non-blank, non-'#' line is a row with exactly as many
/// comma-separated cells as the header. Cells are trimmed; CRLF files read like LF files.
/// A row with a different cell count is a core::Error kInput naming "file:line"; so is a
/// header with an empty or repeated name.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fieldslam::io {

/// A table as read: header, cells as text, source lines.
struct CsvTable {
  std::string source;                          ///< Path the table was read from.
  std::vector<std::string> header;             ///< Column names, in file order.
  std::vector<std::vector<std::string>> rows;  ///< Cells per row (header.size() each).
  std::vector<std::int64_t> lines;             ///< 1-based source line of each row.
  std::int64_t header_line = 0;                ///< 1-based line of the header.

  /// Index of a column, or nullopt.
  std::optional<std::size_t> ColumnIndex(const std::string& name) const;
  /// The column's cells as finite numbers. Throws core::Error kInput for an unknown column
  /// (listing the header, with a did-you-mean) and for a cell that is not a finite number
  /// (naming file:line:column and the text found).
  std::vector<double> NumericColumn(const std::string& name) const;
};

/// Parses CSV text (`name` is used in error locations).
CsvTable ParseCsvTable(const std::string& text, const std::string& name);
/// Reads a CSV file. Throws core::Error kNotFound, kIo, or kInput (no header, bad row).
CsvTable ReadCsvTable(const std::string& path);

}  // namespace fieldslam::io
