#include "test/support/euroc_csv.hpp"

#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace fieldslam::test {

namespace {

// Reads the comma-separated numbers of every non-comment line; `columns` must match.
std::vector<std::vector<double>> ReadRows(const std::string& path, std::size_t columns,
                                          std::vector<core::Timestamp>& stamps) {
  std::ifstream in(path);
  if (!in) core::ThrowNotFound(path, "cannot open csv");
  std::vector<std::vector<double>> rows;
  std::string line;
  std::int64_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> row;
    bool first = true;
    while (std::getline(ss, cell, ',')) {
      try {
        if (first) {
          stamps.push_back(std::stoll(cell));
          first = false;
        } else {
          row.push_back(std::stod(cell));
        }
      } catch (const std::exception&) {
        core::ThrowInput(path, line_number, "not a number: '" + cell + "'");
      }
    }
    if (row.size() + 1 != columns) {
      core::ThrowInput(path, line_number,
                       "expected " + std::to_string(columns) + " columns, got " +
                           std::to_string(row.size() + 1));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

std::vector<core::ImuSample> ReadEurocImuCsv(const std::string& path) {
  std::vector<core::Timestamp> stamps;
  const auto rows = ReadRows(path, 7, stamps);
  std::vector<core::ImuSample> samples(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    samples[i].stamp_ns = stamps[i];
    samples[i].gyro = Eigen::Vector3d(rows[i][0], rows[i][1], rows[i][2]);
    samples[i].accel = Eigen::Vector3d(rows[i][3], rows[i][4], rows[i][5]);
  }
  return samples;
}

std::vector<core::NavState> ReadEurocGroundTruthCsv(const std::string& path) {
  std::vector<core::Timestamp> stamps;
  const auto rows = ReadRows(path, 17, stamps);
  std::vector<core::NavState> states(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    core::NavState& s = states[i];
    s.stamp_ns = stamps[i];
    s.T_world_body =
        core::SE3(Eigen::Quaterniond(r[3], r[4], r[5], r[6]), Eigen::Vector3d(r[0], r[1], r[2]));
    s.v_world = Eigen::Vector3d(r[7], r[8], r[9]);
    s.gyro_bias = Eigen::Vector3d(r[10], r[11], r[12]);
    s.accel_bias = Eigen::Vector3d(r[13], r[14], r[15]);
  }
  return states;
}

}  // namespace fieldslam::test
