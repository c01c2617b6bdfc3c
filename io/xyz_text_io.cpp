#include "io/xyz_text_io.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/cloud_builder.hpp"
#include "io/line_reader.hpp"

namespace fieldslam::io {
namespace {

constexpr std::string_view kSeparators = ", ;\t";

// Column of each LidarPoint member; nullopt when the file has none.
struct Columns {
  std::size_t x = 0, y = 1, z = 2;
  std::optional<std::size_t> intensity, ring, time;
  std::size_t needed = 3;  // cells a row must have
};

bool AllNumbers(const std::vector<std::string_view>& cells) {
  for (const auto& c : cells) {
    if (!core::ParseDouble(c)) return false;
  }
  return true;
}

Columns ColumnsOfHeader(const std::vector<std::string_view>& cells, const std::string& path,
                        std::int64_t line, std::vector<std::string>* names) {
  Columns columns;
  std::optional<std::size_t> x, y, z;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    names->emplace_back(cells[k]);
    switch (RoleOfField(names->back())) {
      case FieldRole::kX:
        x = k;
        break;
      case FieldRole::kY:
        y = k;
        break;
      case FieldRole::kZ:
        z = k;
        break;
      case FieldRole::kIntensity:
        columns.intensity = k;
        break;
      case FieldRole::kRing:
        columns.ring = k;
        break;
      case FieldRole::kTime:
        columns.time = k;
        break;
      case FieldRole::kOther:
        break;
    }
  }
  if (!x || !y || !z) {
    core::ThrowInput(path, line, "header row names no x, y and z columns");
  }
  columns.x = *x;
  columns.y = *y;
  columns.z = *z;
  for (const auto& c : {x, y, z, columns.intensity, columns.ring, columns.time}) {
    if (c) columns.needed = std::max(columns.needed, *c + 1);
  }
  return columns;
}

}  // namespace

PointCloudReadResult ReadXyzText(const std::string& path, const PointCloudReadOptions& options) {
  LineReader reader(path);
  std::string line;
  std::optional<Columns> columns;
  std::optional<CloudBuilder> builder;
  std::vector<std::string> names;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty() || text.front() == '#' || text.substr(0, 2) == "//") continue;
    const auto cells = core::Split(text, kSeparators);
    if (!columns) {
      if (AllNumbers(cells)) {
        columns = Columns{};
        names = {"x", "y", "z"};
      } else {
        columns = ColumnsOfHeader(cells, path, reader.line_number(), &names);
        continue;
      }
    }
    if (!builder) {
      builder.emplace(
          path, columns->ring.has_value(),
          columns->time ? std::optional<ScalarType>(ScalarType::kFloat64) : std::nullopt,
          options.time_unit, 0);
    }
    if (cells.size() < columns->needed) {
      core::ThrowInput(path, reader.line_number(),
                       "row has " + std::to_string(cells.size()) + " values, expected at least " +
                           std::to_string(columns->needed));
    }
    auto value = [&](std::size_t k) {
      const auto v = core::ParseDouble(cells[k]);
      if (!v) {
        core::ThrowInput(path, reader.line_number(),
                         "column " + std::to_string(k + 1) + " is not a number: '" +
                             std::string(cells[k].substr(0, 40)) + "'");
      }
      return *v;
    };
    ScalarValue ring, time;
    if (columns->ring) {
      ring.real = value(*columns->ring);
      ring.integer = std::isfinite(ring.real)
                         ? static_cast<std::int64_t>(std::clamp(ring.real, 0.0, 65535.0))
                         : 0;
    }
    if (columns->time) time.real = value(*columns->time);
    builder->Add(value(columns->x), value(columns->y), value(columns->z),
                 columns->intensity ? value(*columns->intensity) : 0.0, ring, time);
  }
  if (!builder) builder.emplace(path, false, std::nullopt, options.time_unit, 0);
  PointCloudReadResult result = builder->Finish(options.logger);
  result.fields = std::move(names);
  result.encoding = "ascii";
  return result;
}

}  // namespace fieldslam::io
