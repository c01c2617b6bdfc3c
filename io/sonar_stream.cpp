#include "io/sonar_stream.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>

#include "core/error.hpp"
#include "core/units.hpp"
#include "io/asl_csv.hpp"
#include "io/file_bytes.hpp"
#include "io/line_reader.hpp"
#include "io/read_ahead_stream.hpp"
#include "io/stamp_checker.hpp"

namespace fieldslam::io {

namespace {

[[noreturn]] void ThrowYamlAt(const std::string& file, const YAML::Mark& mark,
                              const std::string& message) {
  core::ThrowInput(file, mark.line >= 0 ? std::optional<std::int64_t>(mark.line + 1) : std::nullopt,
                   message);
}

double YamlNumber(const std::string& file, const YAML::Node& node, const char* key) {
  try {
    const double v = node.as<double>();
    if (std::isfinite(v)) return v;
  } catch (const YAML::Exception&) {
  }
  ThrowYamlAt(file, node.Mark(), std::string(key) + ": expected a finite number");
}

core::SE3 YamlTbs(const std::string& file, const YAML::Node& t) {
  const YAML::Node data = t.IsMap() ? t["data"] : t;
  if (!data || !data.IsSequence() || data.size() != 16) {
    ThrowYamlAt(file, t.Mark(), "T_BS: expected 16 numbers (row-major 4x4)");
  }
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = YamlNumber(file, data[k], "T_BS.data");
  return core::SE3::FromMatrix(m);
}

class SonarStream : public ReadAheadStream<core::SonarRange> {
 public:
  SonarStream(const std::string& path, const SonarSensor& sensor, core::LoggerPtr logger)
      : reader_(path),
        checker_(path, logger),
        logger_(std::move(logger)),
        sensor_(sensor),
        size_(CountDataLines(path)) {}

  std::size_t SizeHint() const override { return size_; }

 private:
  std::string Where() const { return reader_.path() + ":" + std::to_string(reader_.line_number()); }

  // Parses one row; false skips it (after a warning).
  bool Parse(const std::vector<std::string_view>& cells, core::SonarRange& r) {
    r.range_m = ParseCell(reader_, cells, 1);
    const double valid = ParseCell(reader_, cells, 2);
    if (valid != 0.0 && valid != 1.0) {
      logger_->Warn(Where() + ": sonar 'valid' must be 0 or 1; row skipped");
      return false;
    }
    r.valid = valid == 1.0;
    if (!std::isfinite(r.range_m) || r.range_m < 0.0) {
      logger_->Warn(Where() + ": sonar range is not a finite non-negative number; row skipped");
      return false;
    }
    if (r.valid && (r.range_m < sensor_.min_range_m || r.range_m > sensor_.max_range_m)) {
      if (!warned_range_) {
        logger_->Warn(Where() + ": sonar range outside the sensor's [min, max]; such rows are " +
                      "taken as no echo");
        warned_range_ = true;
      }
      r.valid = false;
    }
    r.min_range_m = sensor_.min_range_m;
    r.max_range_m = sensor_.max_range_m;
    r.cone_rad = core::DegToRad(sensor_.cone_deg);
    return true;
  }

  void ReadNext() override {
    std::vector<std::string_view> cells;
    while (NextRow(reader_, 3, "timestamp [ns], range [m], valid", cells, line_)) {
      core::SonarRange r;
      r.stamp_ns = ParseStamp(reader_, cells[0]);
      if (!Parse(cells, r)) continue;
      if (!checker_.Accept(r.stamp_ns, reader_.line_number())) continue;
      Found(r);
      return;
    }
    End();
  }

  LineReader reader_;
  StampChecker checker_;
  core::LoggerPtr logger_;
  SonarSensor sensor_;
  std::size_t size_;
  std::string line_;
  bool warned_range_ = false;
};

}  // namespace

SonarSensor ReadSonarSensorYaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::Load(ReadFileBytes(path));
  } catch (const YAML::Exception& e) {
    ThrowYamlAt(path, e.mark, "malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) core::ThrowInput(path, std::nullopt, "expected a map of sonar fields");
  SonarSensor s;
  if (root["T_BS"]) s.T_body_sonar = YamlTbs(path, root["T_BS"]);
  auto get = [&](const char* key, double& out) {
    if (root[key]) out = YamlNumber(path, root[key], key);
  };
  get("rate_hz", s.rate_hz);
  get("cone_deg", s.cone_deg);
  get("min_range_m", s.min_range_m);
  get("max_range_m", s.max_range_m);
  if (!(s.cone_deg > 0.0 && s.cone_deg < 180.0)) {
    ThrowYamlAt(path, root["cone_deg"].Mark(), "cone_deg: expected a value in (0, 180) deg");
  }
  if (!(s.min_range_m >= 0.0 && s.min_range_m < s.max_range_m)) {
    core::ThrowInput(path, std::nullopt, "expected 0 <= min_range_m < max_range_m");
  }
  return s;
}

std::unique_ptr<StampedStream> OpenAslSonarStream(const std::string& csv_path,
                                                  const SonarSensor& sensor,
                                                  core::LoggerPtr logger) {
  return std::make_unique<SonarStream>(csv_path, sensor,
                                       logger ? std::move(logger) : core::NullLogger());
}

std::vector<core::SonarRange> ReadSonarCsv(const std::string& csv_path, const SonarSensor& sensor,
                                           core::LoggerPtr logger) {
  auto stream = OpenAslSonarStream(csv_path, sensor, std::move(logger));
  std::vector<core::SonarRange> out;
  out.reserve(stream->SizeHint());
  while (stream->PeekStamp()) {
    if (auto m = stream->Take()) out.push_back(std::get<core::SonarRange>(*m));
  }
  return out;
}

}  // namespace fieldslam::io
