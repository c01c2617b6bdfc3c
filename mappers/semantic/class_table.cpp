#include "mappers/semantic/class_table.hpp"

#include <cmath>
#include <map>

#include "core/error.hpp"
#include "io/csv_table.hpp"

namespace fieldslam::mappers::semantic {

ClassTable ClassTable::Default() {
  ClassTable t;
  t.classes_ = {{0, "none", {0, 0, 0}},       {1, "ground", {150, 120, 90}},
                {2, "water", {40, 90, 200}},  {3, "bank", {170, 150, 100}},
                {4, "bush", {60, 150, 60}},   {5, "floating", {250, 120, 30}},
                {6, "trunk", {110, 70, 40}},  {7, "crown", {20, 100, 30}},
                {8, "fuel", {230, 200, 40}},  {9, "crop", {120, 220, 80}},
                {10, "weed", {220, 60, 160}}, {11, "canal_bed", {200, 180, 140}}};
  return t;
}

ClassTable ClassTable::FromCsv(const std::string& path) {
  const io::CsvTable csv = io::ReadCsvTable(path);
  const auto id_col = csv.ColumnIndex("id");
  const auto name_col = csv.ColumnIndex("name");
  if (!id_col || !name_col)
    core::ThrowInput(path, csv.header_line, "class table needs columns id and name");
  const auto r = csv.ColumnIndex("r"), g = csv.ColumnIndex("g"), b = csv.ColumnIndex("b");
  std::map<int, SemanticClass> by_id;
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const auto& row = csv.rows[k];
    const auto number = [&](std::size_t col, double lo, double hi) {
      char* end = nullptr;
      const double v = std::strtod(row[col].c_str(), &end);
      if (end == row[col].c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi ||
          v != std::floor(v))
        core::ThrowInput(path, csv.lines[k],
                         "'" + row[col] + "' is not a whole number in " +
                             std::to_string(static_cast<int>(lo)) + ".." +
                             std::to_string(static_cast<int>(hi)));
      return static_cast<int>(v);
    };
    SemanticClass c;
    c.id = number(*id_col, 0, 255);
    c.name = row[*name_col];
    if (r && g && b)
      c.color = {static_cast<std::uint8_t>(number(*r, 0, 255)),
                 static_cast<std::uint8_t>(number(*g, 0, 255)),
                 static_cast<std::uint8_t>(number(*b, 0, 255))};
    if (!by_id.emplace(c.id, c).second)
      core::ThrowInput(path, csv.lines[k], "class id " + std::to_string(c.id) + " repeated");
  }
  if (by_id.empty()) core::ThrowInput(path, csv.header_line, "class table has no classes");
  ClassTable t;
  const int n = by_id.rbegin()->first + 1;
  for (int id = 0; id < n; ++id) {
    const auto it = by_id.find(id);
    t.classes_.push_back(it != by_id.end()
                             ? it->second
                             : SemanticClass{id, "class_" + std::to_string(id), {128, 128, 128}});
  }
  return t;
}

std::optional<int> ClassTable::Find(const std::string& name) const {
  for (const auto& c : classes_)
    if (c.name == name) return c.id;
  return std::nullopt;
}

}  // namespace fieldslam::mappers::semantic
