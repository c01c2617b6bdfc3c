#include "io/euroc_source.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/asl_csv.hpp"
#include "io/asl_stamps.hpp"
#include "io/asl_streams.hpp"
#include "io/file_bytes.hpp"
#include "io/image_io.hpp"
#include "io/line_reader.hpp"
#include "io/read_ahead_stream.hpp"
#include "io/sonar_stream.hpp"
#include "io/stamp_checker.hpp"

namespace fieldslam::io {
namespace fs = std::filesystem;
namespace {

bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}
std::string FileIfExists(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) ? p.string() : std::string();
}

// ---- sensor.yaml ----------------------------------------------------------------------------

[[noreturn]] void ThrowYaml(const std::string& file, const YAML::Mark& mark,
                            const std::string& message) {
  core::ErrorLocation location;
  location.file = file;
  if (mark.line >= 0) location.line = mark.line + 1;
  throw core::Error(core::ErrorKind::kInput, location, message);
}

// Loads a sensor.yaml; OpenCV's "%YAML:1.0" directive (which yaml-cpp rejects) is blanked,
// keeping line numbers.
YAML::Node LoadSensorYaml(const std::string& path) {
  std::string text = ReadFileBytes(path);
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    if (text.compare(pos, 5, "%YAML") == 0) {
      std::fill(text.begin() + static_cast<std::ptrdiff_t>(pos),
                text.begin() + static_cast<std::ptrdiff_t>(end), ' ');
    }
    pos = end + 1;
  }
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ThrowYaml(path, e.mark, "malformed YAML: " + e.msg);
  }
}

double Number(const std::string& file, const YAML::Node& node, const char* key) {
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) ThrowYaml(file, node.Mark(), std::string(key) + " is not finite");
    return v;
  } catch (const YAML::Exception&) {
    ThrowYaml(file, node.Mark(), std::string(key) + ": expected a number");
  }
}

std::vector<double> Numbers(const std::string& file, const YAML::Node& node, const char* key,
                            std::size_t expected) {
  if (!node.IsSequence() || (expected != 0 && node.size() != expected)) {
    ThrowYaml(file, node.Mark(),
              std::string(key) + ": expected a list of " +
                  (expected ? std::to_string(expected) : std::string("some")) + " numbers");
  }
  std::vector<double> out;
  for (const auto& v : node) out.push_back(Number(file, v, key));
  return out;
}

std::optional<core::SE3> ReadTBS(const std::string& file, const YAML::Node& root) {
  const YAML::Node t = root["T_BS"];
  if (!t) return std::nullopt;
  if (t.IsMap() && !t["data"]) ThrowYaml(file, t.Mark(), "T_BS has no data (16 numbers)");
  const YAML::Node data = t.IsMap() ? t["data"] : t;
  const auto v = Numbers(file, data, "T_BS.data", 16);
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = v[static_cast<std::size_t>(k)];
  return core::SE3::FromMatrix(m);
}

struct CameraYaml {
  core::CameraIntrinsics intrinsics;
  std::optional<core::SE3> T_body_camera;
  double rate_hz = 0.0;
};

CameraYaml ReadCameraYaml(const std::string& file) {
  const YAML::Node root = LoadSensorYaml(file);
  if (!root.IsMap()) ThrowYaml(file, root.Mark(), "expected a map of camera fields");
  CameraYaml cam;
  cam.T_body_camera = ReadTBS(file, root);
  if (root["rate_hz"]) cam.rate_hz = Number(file, root["rate_hz"], "rate_hz");
  if (root["resolution"]) {
    const auto r = Numbers(file, root["resolution"], "resolution", 2);
    for (const double v : r) {
      if (!(v >= 0.0 && v <= 1e6) || v != std::floor(v)) {
        ThrowYaml(file, root["resolution"].Mark(),
                  "resolution: expected two non-negative integer pixel counts");
      }
    }
    cam.intrinsics.width = static_cast<int>(r[0]);
    cam.intrinsics.height = static_cast<int>(r[1]);
  }
  if (root["intrinsics"]) {
    const auto k = Numbers(file, root["intrinsics"], "intrinsics (fu fv cu cv)", 4);
    cam.intrinsics.fx = k[0];
    cam.intrinsics.fy = k[1];
    cam.intrinsics.cx = k[2];
    cam.intrinsics.cy = k[3];
  }
  if (const YAML::Node model = root["distortion_model"]) {
    if (!model.IsScalar()) ThrowYaml(file, model.Mark(), "distortion_model: expected a name");
    const std::string name = model.Scalar();
    if (name == "radial-tangential" || name == "radtan" || name == "plumb_bob") {
      cam.intrinsics.distortion_model = core::DistortionModel::kRadialTangential;
    } else if (name == "equidistant" || name == "fisheye") {
      cam.intrinsics.distortion_model = core::DistortionModel::kEquidistant;
    } else if (name == "none" || name.empty()) {
      cam.intrinsics.distortion_model = core::DistortionModel::kNone;
    } else {
      ThrowYaml(file, model.Mark(),
                "distortion_model: unknown '" + name +
                    "' (expected radial-tangential, equidistant or none)");
    }
  }
  if (root["distortion_coefficients"]) {
    cam.intrinsics.distortion_coefficients =
        Numbers(file, root["distortion_coefficients"], "distortion_coefficients", 0);
  }
  return cam;
}

class EurocImuStream : public ReadAheadStream<core::ImuSample> {
 public:
  EurocImuStream(const std::string& path, core::LoggerPtr logger)
      : reader_(path),
        guard_(path, logger),
        logger_(std::move(logger)),
        size_(CountDataLines(path)) {}

  std::size_t SizeHint() const override { return size_; }

 private:
  struct Row {
    core::ImuSample sample;  // stamp as in the file
    std::int64_t line = 0;
  };

  // The next finite row of the file (NaN/inf rows warned about and passed over).
  std::optional<Row> ReadRow() {
    static constexpr const char* kColumns =
        "timestamp [ns], w_x w_y w_z [rad/s], a_x a_y a_z [m/s^2]";
    std::vector<std::string_view> cells;
    while (NextRow(reader_, 7, kColumns, cells, line_)) {
      Row row;
      row.sample.stamp_ns = ParseStamp(reader_, cells[0]);
      row.line = reader_.line_number();
      double v[6];
      bool finite = true;
      for (int k = 0; k < 6; ++k) {
        const auto value = core::ParseDouble(cells[static_cast<std::size_t>(k + 1)]);
        if (!value) {
          core::ThrowInput(reader_.path(), reader_.line_number(),
                           "column " + std::to_string(k + 2) + " is not a number: '" +
                               std::string(cells[static_cast<std::size_t>(k + 1)]) + "'");
        }
        v[k] = *value;
        finite = finite && std::isfinite(*value);
      }
      if (!finite) {
        logger_->Warn(reader_.path() + ":" + std::to_string(reader_.line_number()) +
                      ": NaN/inf IMU value; sample skipped");
        continue;
      }
      row.sample.gyro = Eigen::Vector3d(v[0], v[1], v[2]);
      row.sample.accel = Eigen::Vector3d(v[3], v[4], v[5]);
      return row;
    }
    return std::nullopt;
  }

  void ReadNext() override {
    while (true) {
      std::optional<Row> row = std::move(lookahead_);
      lookahead_.reset();
      if (!row) row = ReadRow();
      if (!row) break;
      std::optional<core::Timestamp> next_raw;
      if (guard_.NeedsNext(row->sample.stamp_ns)) {
        lookahead_ = ReadRow();  // the next row tells a clock jump from one bad row
        if (lookahead_) next_raw = lookahead_->sample.stamp_ns;
      }
      const auto stamp = guard_.Check(row->sample.stamp_ns, row->line, next_raw);
      if (!stamp) continue;
      row->sample.stamp_ns = *stamp;
      Found(row->sample);
      return;
    }
    End();
  }

  LineReader reader_;
  StampGuard guard_;
  core::LoggerPtr logger_;
  std::size_t size_;
  std::string line_;
  std::optional<Row> lookahead_;
};

// The rows (stamp, file name) of one camera's data.csv, in accepted stamp order.
class ImageList {
 public:
  struct Row {
    core::Timestamp stamp_ns;
    std::string file;
    std::int64_t line;
  };
  ImageList(const std::string& path, core::LoggerPtr logger)
      : reader_(path), checker_(path, std::move(logger)), size_(CountDataLines(path)) {}

  const std::optional<Row>& Peek() {
    if (!next_ && !ended_) {
      std::vector<std::string_view> cells;
      std::string line;
      while (NextRow(reader_, 2, "timestamp [ns], filename", cells, line)) {
        const core::Timestamp stamp = ParseStamp(reader_, cells[0]);
        if (!checker_.Accept(stamp, reader_.line_number())) continue;
        next_ = Row{stamp, std::string(cells[1]), reader_.line_number()};
        break;
      }
      ended_ = !next_.has_value();
    }
    return next_;
  }
  Row Pop() {
    Peek();
    Row row = std::move(*next_);
    next_.reset();
    return row;
  }
  const std::string& path() const { return reader_.path(); }
  std::size_t size() const { return size_; }

 private:
  LineReader reader_;
  StampChecker checker_;
  std::size_t size_;
  std::optional<Row> next_;
  bool ended_ = false;
};

class EurocStereoStream : public StampedStream {
 public:
  EurocStereoStream(const EurocLayout& layout, const EurocSourceOptions& options,
                    core::LoggerPtr logger)
      : left_(layout.left_csv, logger),
        right_(layout.right_csv, logger),
        left_dir_(layout.left_data_dir),
        right_dir_(layout.right_data_dir),
        tolerance_ns_(std::max(0LL, options.stereo_sync_tolerance_ns)),
        decode_(options.decode_images),
        logger_(std::move(logger)) {}

  std::optional<core::Timestamp> PeekStamp() override {
    while (true) {
      const auto& a = left_.Peek();
      const auto& b = right_.Peek();
      if (!a && !b) return std::nullopt;
      if (a && b && std::llabs(a->stamp_ns - b->stamp_ns) <= tolerance_ns_) return a->stamp_ns;
      ImageList& lone = (!b || (a && a->stamp_ns < b->stamp_ns)) ? left_ : right_;
      const auto row = lone.Pop();
      ImageList& other = &lone == &left_ ? right_ : left_;
      logger_->Warn(lone.path() + ":" + std::to_string(row.line) + ": frame " +
                    std::to_string(row.stamp_ns) + " ns has no partner in " + other.path() +
                    "; skipped");
    }
  }
  std::optional<core::Measurement> Take() override {
    if (!PeekStamp()) return std::nullopt;
    const auto l = left_.Pop();
    const auto r = right_.Pop();
    auto frame = std::make_shared<core::StereoFrame>();
    frame->stamp_ns = l.stamp_ns;
    frame->index = index_++;
    frame->left_path = (fs::path(left_dir_) / l.file).string();
    frame->right_path = (fs::path(right_dir_) / r.file).string();
    if (decode_) {
      for (auto [path, image] : {std::make_pair(&frame->left_path, &frame->left),
                                 std::make_pair(&frame->right_path, &frame->right)}) {
        auto loaded = LoadGrayImage(*path);
        if (!loaded) {
          logger_->Warn(*path + ": unreadable or corrupt image; stereo frame skipped");
          return std::nullopt;
        }
        *image = std::move(*loaded);
      }
    }
    return core::Measurement(std::shared_ptr<const core::StereoFrame>(std::move(frame)));
  }
  void Skip() override {
    if (!PeekStamp()) return;
    left_.Pop();
    right_.Pop();
    ++index_;
  }
  std::size_t SizeHint() const override { return std::min(left_.size(), right_.size()); }

 private:
  ImageList left_, right_;
  std::string left_dir_, right_dir_;
  long long tolerance_ns_;
  bool decode_;
  core::LoggerPtr logger_;
  std::int64_t index_ = 0;
};

}  // namespace

bool LooksLikeEuroc(const std::string& path) {
  const fs::path p(path);
  return IsDir(p / "mav0") || (p.filename() == "mav0" && IsDir(p));
}

EurocLayout FindEurocLayout(const std::string& path, const EurocSensorNames& names) {
  const fs::path p(path);
  std::error_code ec;
  if (!fs::exists(p, ec)) core::ThrowNotFound(path, "dataset folder does not exist");
  fs::path mav0;
  if (IsDir(p / "mav0")) {
    mav0 = p / "mav0";
  } else if (IsDir(p / names.imu) || IsDir(p / names.left_camera)) {
    mav0 = p;
  } else {
    core::ThrowNotFound(path, "no EuRoC mav0 folder here (expected mav0/ or " + names.imu +
                                  "/ and " + names.left_camera + "/)");
  }
  EurocLayout l;
  l.mav0_dir = mav0.string();
  l.imu_csv = FileIfExists(mav0 / names.imu / "data.csv");
  l.imu_yaml = FileIfExists(mav0 / names.imu / "sensor.yaml");
  l.left_csv = FileIfExists(mav0 / names.left_camera / "data.csv");
  l.left_yaml = FileIfExists(mav0 / names.left_camera / "sensor.yaml");
  l.left_data_dir = (mav0 / names.left_camera / "data").string();
  l.right_csv = FileIfExists(mav0 / names.right_camera / "data.csv");
  l.right_yaml = FileIfExists(mav0 / names.right_camera / "sensor.yaml");
  l.right_data_dir = (mav0 / names.right_camera / "data").string();
  l.ground_truth_csv = FileIfExists(mav0 / "state_groundtruth_estimate0" / "data.csv");
  l.lidar_csv = FileIfExists(mav0 / names.lidar / "data.csv");
  l.lidar_data_dir = (mav0 / names.lidar / "data").string();
  l.gnss_csv = FileIfExists(mav0 / names.gnss / "data.csv");
  l.lidar_yaml = FileIfExists(mav0 / names.lidar / "sensor.yaml");
  l.gnss_yaml = FileIfExists(mav0 / names.gnss / "sensor.yaml");
  l.labels_csv = FileIfExists(mav0 / names.labels / "data.csv");
  l.labels_data_dir = (mav0 / names.labels / "data").string();
  l.labels_yaml = FileIfExists(mav0 / names.labels / "sensor.yaml");
  l.color_csv = FileIfExists(mav0 / names.color / "data.csv");
  l.color_data_dir = (mav0 / names.color / "data").string();
  l.color_yaml = FileIfExists(mav0 / names.color / "sensor.yaml");
  l.sonar_csv = FileIfExists(mav0 / names.sonar / "data.csv");
  l.sonar_yaml = FileIfExists(mav0 / names.sonar / "sensor.yaml");
  return l;
}

namespace {

// Runs a sensor.yaml parse, turning any yaml-cpp exception that escaped the field checks into
// a kInput error naming the file.
template <class F>
auto GuardYaml(const std::string& file, F parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const YAML::Exception& e) {
    ThrowYaml(file, e.mark, "unexpected YAML structure: " + e.msg);
  }
}

}  // namespace

core::SensorRigCalibration ReadEurocCalibration(const EurocLayout& layout,
                                                const EurocSensorNames& names) {
  core::SensorRigCalibration rig;
  rig.body_frame = names.imu;
  if (!layout.imu_yaml.empty())
    GuardYaml(layout.imu_yaml, [&] {
      const YAML::Node root = LoadSensorYaml(layout.imu_yaml);
      if (!root.IsMap()) ThrowYaml(layout.imu_yaml, root.Mark(), "expected a map of IMU fields");
      core::ImuNoise noise;
      auto get = [&](const char* key, double& out) {
        if (root[key]) out = Number(layout.imu_yaml, root[key], key);
      };
      get("gyroscope_noise_density", noise.gyroscope_noise_density);
      get("gyroscope_random_walk", noise.gyroscope_random_walk);
      get("accelerometer_noise_density", noise.accelerometer_noise_density);
      get("accelerometer_random_walk", noise.accelerometer_random_walk);
      get("rate_hz", noise.rate_hz);
      rig.imu = noise;
      rig.T_body_sensor[names.imu] = ReadTBS(layout.imu_yaml, root).value_or(core::SE3());
    });
  // LiDAR, GNSS antenna and sonar extrinsics of simulated datasets (T_BS of their sensor.yaml).
  for (const auto& [yaml, name] :
       {std::pair{layout.lidar_yaml, names.lidar}, std::pair{layout.gnss_yaml, names.gnss},
        std::pair{layout.sonar_yaml, names.sonar}}) {
    if (yaml.empty()) continue;
    GuardYaml(yaml, [&, yaml = yaml, name = name] {
      if (auto T = ReadTBS(yaml, LoadSensorYaml(yaml))) rig.T_body_sensor[name] = *T;
    });
  }
  std::optional<CameraYaml> left, right;
  if (!layout.left_yaml.empty()) {
    left = GuardYaml(layout.left_yaml, [&] { return ReadCameraYaml(layout.left_yaml); });
  }
  if (!layout.right_yaml.empty()) {
    right = GuardYaml(layout.right_yaml, [&] { return ReadCameraYaml(layout.right_yaml); });
  }
  if (left) rig.cameras[names.left_camera] = left->intrinsics;
  if (right) rig.cameras[names.right_camera] = right->intrinsics;
  // The label and colour cameras (the simulator's label0/color0 share cam0's model and pose).
  for (const auto& [yaml, name] :
       {std::pair{layout.labels_yaml, names.labels}, std::pair{layout.color_yaml, names.color}}) {
    if (yaml.empty()) continue;
    const CameraYaml cam = GuardYaml(yaml, [&, yaml = yaml] { return ReadCameraYaml(yaml); });
    rig.cameras[name] = cam.intrinsics;
    if (cam.T_body_camera) rig.T_body_sensor[name] = *cam.T_body_camera;
  }
  if (left) {
    rig.camera_rate_hz = left->rate_hz;
    if (left->T_body_camera) rig.T_body_sensor[names.left_camera] = *left->T_body_camera;
  }
  if (right && right->T_body_camera) {
    rig.T_body_sensor[names.right_camera] = *right->T_body_camera;
  }
  if (left && right) {
    core::StereoCalibration stereo;
    stereo.left = left->intrinsics;
    stereo.right = right->intrinsics;
    stereo.rectified = false;
    if (left->T_body_camera && right->T_body_camera) {
      stereo.T_left_right = left->T_body_camera->Inverse() * *right->T_body_camera;
    }
    rig.stereo = stereo;
  }
  return rig;
}

std::unique_ptr<StampedStream> OpenEurocImuStream(const std::string& csv_path,
                                                  core::LoggerPtr logger) {
  return std::make_unique<EurocImuStream>(csv_path, logger ? logger : core::NullLogger());
}

std::unique_ptr<MeasurementSource> OpenEuroc(const std::string& path,
                                             const EurocSourceOptions& options,
                                             core::LoggerPtr logger) {
  if (!logger) logger = core::NullLogger();
  const EurocLayout layout = FindEurocLayout(path, options.names);
  std::vector<std::unique_ptr<StampedStream>> streams;
  if (options.imu) {
    if (layout.imu_csv.empty()) {
      core::ThrowNotFound((fs::path(layout.mav0_dir) / options.names.imu / "data.csv").string(),
                          "IMU data.csv missing (set dataset.imu: false to run without IMU)");
    }
    streams.push_back(std::make_unique<EurocImuStream>(layout.imu_csv, logger));
  }
  if (options.stereo) {
    for (const auto* csv : {&layout.left_csv, &layout.right_csv}) {
      if (csv->empty()) {
        core::ThrowNotFound(
            (fs::path(layout.mav0_dir) /
             (csv == &layout.left_csv ? options.names.left_camera : options.names.right_camera) /
             "data.csv")
                .string(),
            "camera data.csv missing (set dataset.stereo: false to run without cameras)");
      }
    }
    streams.push_back(std::make_unique<EurocStereoStream>(layout, options, logger));
  }
  // Label and colour images are mapper inputs a config asks for: a missing folder is an error.
  auto require = [&](const std::string& csv, const std::string& name, const char* what) {
    if (csv.empty()) {
      core::ThrowNotFound((fs::path(layout.mav0_dir) / name / "data.csv").string(), what);
    }
  };
  if (options.labels) {
    require(layout.labels_csv, options.names.labels,
            "label image data.csv missing (set dataset.labels: false to run without class-label "
            "images)");
    streams.push_back(OpenAslLabelStream(layout.labels_csv, layout.labels_data_dir,
                                         options.decode_images, logger));
  }
  if (options.color) {
    require(layout.color_csv, options.names.color,
            "colour image data.csv missing (set dataset.color: false to run without colour "
            "images)");
    streams.push_back(
        OpenAslColorStream(layout.color_csv, layout.color_data_dir, options.decode_images, logger));
  }
  if (options.lidar && !layout.lidar_csv.empty()) {
    streams.push_back(OpenAslLidarStream(layout.lidar_csv, layout.lidar_data_dir, logger));
  }
  if (options.gnss && !layout.gnss_csv.empty()) {
    streams.push_back(OpenAslGnssStream(layout.gnss_csv, logger));
  }
  if (options.sonar && !layout.sonar_csv.empty()) {
    const SonarSensor sensor =
        layout.sonar_yaml.empty() ? SonarSensor{} : ReadSonarSensorYaml(layout.sonar_yaml);
    streams.push_back(OpenAslSonarStream(layout.sonar_csv, sensor, logger));
  }
  TimeWindow window;
  window.start_s = options.start_s;
  window.duration_s = options.duration_s;
  return std::make_unique<MergedSource>(std::move(streams), window);
}

}  // namespace fieldslam::io
