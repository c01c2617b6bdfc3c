#pragma once
/// The ultrasonic ranger of ASL-style datasets (the simulator's field world writes it):
///   <sonar>/data.csv    `#timestamp [ns],range [m],valid[,true_range [m]]` (valid 0/1; a
///                       fourth column, the simulator's noiseless range, is ignored);
///   <sonar>/sensor.yaml T_BS (beam along the sensor's +x), rate_hz, cone_deg, min_range_m,
///                       max_range_m.
/// Rows follow io/stamp_checker.hpp. A row with missing columns or a non-number throws kInput
/// naming file:line; a row with a NaN/inf or negative range, or a `valid` other than 0/1, is
/// skipped with a warning naming file:line. A valid row whose range lies outside the sensor's
/// [min, max] is yielded with valid = false (a warning names the first such line).

#include <memory>
#include <string>
#include <vector>

#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "io/merged_source.hpp"

namespace fieldslam::io {

/// What a sonar's sensor.yaml says.
struct SonarSensor {
  core::SE3 T_body_sonar;     ///< Sensor in the body frame; the beam is the sensor's +x axis.
  double rate_hz = 0.0;       ///< Reading rate, Hz (0: not given).
  double cone_deg = 15.0;     ///< Full opening angle of the beam cone, deg.
  double min_range_m = 0.02;  ///< Minimum range, m.
  double max_range_m = 4.0;   ///< Maximum range, m.
};

/// Reads a sonar sensor.yaml; absent keys keep the defaults above. Throws kNotFound for a
/// missing file, kInput naming file:line for malformed YAML or a bad value (cone outside
/// (0, 180) deg, min >= max range).
SonarSensor ReadSonarSensorYaml(const std::string& path);

/// The readings of a sonar data.csv as a stream of core::SonarRange carrying `sensor`'s cone
/// and range limits.
std::unique_ptr<StampedStream> OpenAslSonarStream(const std::string& csv_path,
                                                  const SonarSensor& sensor,
                                                  core::LoggerPtr logger);

/// All readings of a sonar data.csv (the stream above, drained).
std::vector<core::SonarRange> ReadSonarCsv(const std::string& csv_path, const SonarSensor& sensor,
                                           core::LoggerPtr logger = core::NullLogger());

}  // namespace fieldslam::io
