#include "io/position_log.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/text_lines.hpp"

namespace fieldslam::io {

std::vector<core::GnssFix> ReadPositionLog(const std::string& path, double time_shift_s,
                                           const core::LoggerPtr& logger) {
  std::ifstream in(path);
  if (!in) core::ThrowNotFound(path, "cannot open the position log");
  std::string line;
  std::int64_t line_no = 0;
  std::map<std::string, std::size_t> column;
  std::vector<core::GnssFix> fixes;
  const auto shift_ns = static_cast<long long>(std::llround(time_shift_s * 1e9));
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view text = core::Trim(line);
    if (text.empty() || text.front() == '#') continue;
    const auto fields = core::Split(text, ",; \t");
    if (column.empty()) {
      for (std::size_t i = 0; i < fields.size(); ++i) column[Lower(core::Trim(fields[i]))] = i;
      for (const char* t : {"time", "t", "timestamp"})
        if (column.count(t)) column["@time"] = column[t];
      for (const char* s : {"sigma", "accuracy", "accuracy_m", "sigma_m"})
        if (column.count(s)) column["@sigma"] = column[s];
      if (!column.count("@time") || !column.count("x") || !column.count("y") || !column.count("z"))
        core::ThrowInput(path, line_no,
                         "expected a header naming time (or t, timestamp), x, y and z columns");
      continue;
    }
    const auto field = [&](const std::string& key) -> std::string_view {
      const std::size_t i = column.at(key);
      if (i >= fields.size())
        core::ThrowInput(path, line_no,
                         "expected " + std::to_string(column.size()) + " columns, got " +
                             std::to_string(fields.size()));
      return fields[i];
    };
    const auto stamp = core::ParseSecondsAsNanos(field("@time"));
    const auto x = core::ParseDouble(field("x"));
    const auto y = core::ParseDouble(field("y"));
    const auto z = core::ParseDouble(field("z"));
    if (!stamp || !x || !y || !z)
      core::ThrowInput(path, line_no, "expected numbers in the time, x, y and z columns");
    core::GnssFix fix;
    fix.stamp_ns = *stamp + shift_ns;
    fix.local = true;
    fix.local_position_m = Eigen::Vector3d(*x, *y, *z);
    if (column.count("@sigma")) {
      const auto sigma = core::ParseDouble(field("@sigma"));
      if (!sigma) core::ThrowInput(path, line_no, "expected a number in the sigma column");
      fix.horizontal_accuracy_m = *sigma;
      fix.vertical_accuracy_m = *sigma;
    }
    if (!fixes.empty() && fix.stamp_ns <= fixes.back().stamp_ns) {
      logger->Warn(path + ":" + std::to_string(line_no) +
                   ": stamp not after the previous row; row skipped");
      continue;
    }
    fixes.push_back(fix);
  }
  if (column.empty()) core::ThrowInput(path, std::nullopt, "empty position log (no header)");
  return fixes;
}

}  // namespace fieldslam::io
