// `fieldslam dataset info`: streams a dataset through io::OpenDataset and reports what it holds.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/set_overrides.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/asl_stamps.hpp"
#include "io/dataset.hpp"
#include "io/euroc_source.hpp"

namespace fieldslam::apps {
namespace {

/// Forwards records to the console's logger and counts warnings and errors.
class CountingLogger : public core::Logger {
 public:
  explicit CountingLogger(core::LoggerPtr next) : next_(std::move(next)) {}
  void Write(core::LogLevel level, std::string_view message) override {
    if (level >= core::LogLevel::kWarning) ++warnings_;
    next_->Write(level, message);
  }
  std::size_t warnings() const { return warnings_.load(); }

 private:
  core::LoggerPtr next_;
  std::atomic<std::size_t> warnings_{0};
};

/// What the stream held for one measurement kind.
struct KindStats {
  std::size_t count = 0;
  core::Timestamp first_ns = 0;
  core::Timestamp last_ns = 0;
  std::size_t points = 0;               // LiDAR points in all scans
  int width = 0, height = 0;            // first stereo frame's left image, first label/colour image
  std::vector<core::Timestamp> stamps;  // as the stream yields them (gaps, rate changes)

  double DurationS() const { return core::ToSeconds(last_ns - first_ns); }
  double RateHz() const {
    const double d = DurationS();
    return count > 1 && d > 0.0 ? static_cast<double>(count - 1) / d : 0.0;
  }
};

struct InfoArgs {
  std::string dataset;
  std::string config;
  std::vector<std::string> sets;
  std::string out;
};

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

core::VisitFn DatasetSection(io::DatasetOptions& options) {
  return [&options](core::ConfigVisitor& v) {
    v.Section("dataset", options, "dataset readers (io/dataset.hpp)");
  };
}

io::DatasetOptions ResolveOptions(const InfoArgs& args) {
  const std::vector<core::ConfigOverride> overrides =
      SectionOverrides(args.sets, {"dataset"}, "dataset", "dataset.kitti.scan_rate_hz=10");
  io::DatasetOptions options;
  if (!args.config.empty()) {
    core::LoadYamlSection(args.config, "dataset", overrides, core::VisitOf(options));
  } else {
    core::LoadYamlText("{}", "--set", overrides, DatasetSection(options));
  }
  return options;
}

nlohmann::json MatrixJson(const core::SE3& T) {
  const Eigen::Matrix4d m = T.Matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  }
  return rows;
}

nlohmann::json CameraJson(const core::CameraIntrinsics& c) {
  return {{"fx_px", c.fx},
          {"fy_px", c.fy},
          {"cx_px", c.cx},
          {"cy_px", c.cy},
          {"width_px", c.width},
          {"height_px", c.height},
          {"distortion_model", core::ToString(c.distortion_model)},
          {"distortion_coefficients", c.distortion_coefficients}};
}

nlohmann::json CalibrationJson(const core::SensorRigCalibration& calib) {
  nlohmann::json j;
  j["body_frame"] = calib.body_frame;
  j["camera_rate_hz"] = calib.camera_rate_hz;
  if (calib.stereo) {
    j["stereo"] = {{"left", CameraJson(calib.stereo->left)},
                   {"right", CameraJson(calib.stereo->right)},
                   {"T_left_right", MatrixJson(calib.stereo->T_left_right)},
                   {"baseline_m", calib.stereo->Baseline()},
                   {"rectified", calib.stereo->rectified}};
  }
  if (calib.imu) {
    j["imu"] = {{"gyroscope_noise_density", calib.imu->gyroscope_noise_density},
                {"gyroscope_random_walk", calib.imu->gyroscope_random_walk},
                {"accelerometer_noise_density", calib.imu->accelerometer_noise_density},
                {"accelerometer_random_walk", calib.imu->accelerometer_random_walk},
                {"rate_hz", calib.imu->rate_hz}};
  }
  nlohmann::json extrinsics = nlohmann::json::object();
  for (const auto& [name, T] : calib.T_body_sensor) extrinsics[name] = MatrixJson(T);
  j["T_body_sensor"] = extrinsics;
  return j;
}

void PrintCalibration(Console& console, const core::SensorRigCalibration& calib) {
  if (calib.stereo) {
    const auto& s = *calib.stereo;
    console.Out("  stereo: fx " + Fixed(s.left.fx, 3) + " fy " + Fixed(s.left.fy, 3) + " cx " +
                Fixed(s.left.cx, 3) + " cy " + Fixed(s.left.cy, 3) + " px, " +
                std::to_string(s.left.width) + "x" + std::to_string(s.left.height) + ", baseline " +
                Fixed(s.Baseline(), 4) + " m, " + (s.rectified ? "rectified" : "not rectified") +
                ", distortion " + core::ToString(s.left.distortion_model));
  } else {
    console.Out("  stereo: no calibration");
  }
  if (calib.imu) {
    const auto& n = *calib.imu;
    console.Out("  imu: gyro noise " + core::FormatDouble(n.gyroscope_noise_density) +
                " rad/s/sqrt(Hz), gyro walk " + core::FormatDouble(n.gyroscope_random_walk) +
                " rad/s^2/sqrt(Hz), accel noise " +
                core::FormatDouble(n.accelerometer_noise_density) + " m/s^2/sqrt(Hz), accel walk " +
                core::FormatDouble(n.accelerometer_random_walk) + " m/s^3/sqrt(Hz), " +
                core::FormatDouble(n.rate_hz) + " Hz");
  }
  std::string extrinsics;
  for (const auto& [name, T] : calib.T_body_sensor) {
    extrinsics += (extrinsics.empty() ? "" : ", ") + name + " at (" + Fixed(T.translation.x(), 3) +
                  ", " + Fixed(T.translation.y(), 3) + ", " + Fixed(T.translation.z(), 3) + ") m";
  }
  if (!extrinsics.empty()) {
    console.Out("  extrinsics (body = " + calib.body_frame + "): " + extrinsics);
  }
}

/// The sensor files of an EuRoC/ASL dataset by stream kind (their raw stamps show clock jumps the
/// readers repair or skip).
std::map<std::string, std::string> SensorFiles(const std::string& dataset,
                                               const io::DatasetOptions& options,
                                               const std::string& format) {
  std::map<std::string, std::string> files;
  if (format != "euroc") return files;
  const io::EurocLayout layout = io::FindEurocLayout(dataset, io::EurocNamesOf(options));
  for (const auto& [kind, path] : std::map<std::string, std::string>{{"imu", layout.imu_csv},
                                                                     {"lidar", layout.lidar_csv},
                                                                     {"gnss", layout.gnss_csv},
                                                                     {"stereo", layout.left_csv},
                                                                     {"label", layout.labels_csv},
                                                                     {"color", layout.color_csv},
                                                                     {"sonar", layout.sonar_csv}})
    if (!path.empty()) files[kind] = path;
  return files;
}

/// "1 (largest 2.000 s at t=1700000020.000 s)"
std::string EventText(const io::StampEvent& e) {
  if (e.count == 0) return "0";
  return std::to_string(e.count) + " (largest " + Fixed(e.largest_s, 3) +
         " s at t=" + core::FormatSeconds(e.at_ns) + " s)";
}

nlohmann::json EventJson(const io::StampEvent& e) {
  return {{"count", e.count}, {"largest_s", e.largest_s}, {"at_stamp_ns", e.at_ns}};
}

/// The stream's gaps and rate changes, and the file's backward steps, as one report line.
std::string StampLine(const io::StampStats& stream, const io::StampStats* file) {
  std::string line = "gaps (> " + Fixed(io::kGapPeriods, 0) + " periods of " +
                     Fixed(stream.period_s * 1e3, 1) + " ms): " + EventText(stream.gaps) +
                     "; rate changes: " + std::to_string(stream.rate_changes.count);
  if (stream.rate_changes.count > 0)
    line += " (first at t=" + core::FormatSeconds(stream.rate_changes.at_ns) + " s, " +
            Fixed(stream.first_rate_hz, 1) + " -> " +
            Fixed(1.0 / stream.rate_changes.largest_s, 1) + " Hz)";
  if (file)
    line += "; in the file, stamps going back: " + EventText(file->backward) +
            (file->backward.count > 0 ? " at data row " + std::to_string(file->backward.index + 1)
                                      : "");
  return line;
}

void RunInfo(const InfoArgs& args, Console& console) {
  io::DatasetOptions options = ResolveOptions(args);
  const auto start = std::chrono::steady_clock::now();
  const io::DatasetInfo info = io::InspectDataset(args.dataset, options);
  auto logger = std::make_shared<CountingLogger>(console.logger());
  // Label and colour images are off by default only so that runs stay as they were; the
  // inspection reads every such stream the dataset has.
  io::DatasetOptions read = options;
  read.labels = options.labels || info.has_labels;
  read.color = options.color || info.has_color;
  read.sonar = options.sonar || info.has_sonar;
  auto source = io::OpenDataset(args.dataset, read, logger);

  std::map<std::string, KindStats> stats;
  std::uint64_t total = 0;
  {
    Progress progress(console, "reading " + info.format, source->SizeHint(), "measurements");
    while (auto m = source->Next()) {
      const core::Timestamp t = core::StampOf(*m);
      KindStats& s = stats[core::KindOf(*m)];
      if (s.count == 0) s.first_ns = t;
      s.last_ns = t;
      ++s.count;
      s.stamps.push_back(t);
      if (const auto* scan = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m)) {
        s.points += (*scan)->points.size();
      } else if (const auto* frame = std::get_if<std::shared_ptr<const core::StereoFrame>>(&*m)) {
        if (s.count == 1) {
          s.width = (*frame)->left.width;
          s.height = (*frame)->left.height;
        }
      } else if (const auto* labels = std::get_if<std::shared_ptr<const core::LabelImage>>(&*m)) {
        if (s.count == 1) {
          s.width = (*labels)->labels.width;
          s.height = (*labels)->labels.height;
        }
      } else if (const auto* color = std::get_if<std::shared_ptr<const core::ColorImage>>(&*m)) {
        if (s.count == 1) {
          s.width = (*color)->width;
          s.height = (*color)->height;
        }
      }
      progress.Update(++total);
    }
    progress.Finish();
  }
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  console.Out("dataset " + info.path + " (" + info.format + ")");
  std::string sensors;
  for (const auto& [kind, present] : std::map<std::string, bool>{{"imu", info.has_imu},
                                                                 {"lidar", info.has_lidar},
                                                                 {"stereo", info.has_stereo},
                                                                 {"gnss", info.has_gnss},
                                                                 {"odometry", info.has_odometry},
                                                                 {"label", info.has_labels},
                                                                 {"color", info.has_color},
                                                                 {"sonar", info.has_sonar}}) {
    if (present) sensors += (sensors.empty() ? "" : ", ") + kind;
  }
  console.Out("  sensors: " + (sensors.empty() ? std::string("none") : sensors) +
              (info.has_times ? "" : " (no times.txt: index clock)"));
  console.Out("  ground truth: " +
              (info.ground_truth_path.empty()
                   ? std::string("none found")
                   : info.ground_truth_path + " (" + info.ground_truth_format + ")"));
  for (const auto& [kind, s] : stats) {
    std::string line = "  " + kind + ": " + std::to_string(s.count) + " from " +
                       std::to_string(s.first_ns) + " to " + std::to_string(s.last_ns) + " ns, " +
                       Fixed(s.DurationS(), 3) + " s, " + Fixed(s.RateHz(), 2) + " Hz";
    if (kind == "lidar") {
      line += ", " + std::to_string(s.count ? s.points / s.count : 0) + " points/scan";
    }
    if ((kind == "stereo" || kind == "label" || kind == "color") && s.width > 0) {
      line += ", " + std::to_string(s.width) + "x" + std::to_string(s.height) + " px";
    }
    console.Out(line);
  }
  if (stats.empty()) console.Out("  no measurements in the selected sensors and window");
  std::map<std::string, io::StampStats> stream_stamps, file_stamps;
  for (const auto& [kind, path] : SensorFiles(args.dataset, options, info.format))
    file_stamps[kind] = io::AnalyzeStamps(io::ReadCsvStamps(path));
  for (const auto& [kind, s] : stats) {
    stream_stamps[kind] = io::AnalyzeStamps(s.stamps);
    const auto file = file_stamps.find(kind);
    console.Out(
        "  " + kind + " " +
        StampLine(stream_stamps[kind], file == file_stamps.end() ? nullptr : &file->second));
  }
  console.Out("  warnings: " + std::to_string(logger->warnings()));
  PrintCalibration(console, info.calibration);

  if (args.out.empty()) return;
  nlohmann::json j;
  j["dataset"] = args.dataset;
  j["path"] = info.path;
  j["format"] = info.format;
  j["sensors"] = {{"imu", info.has_imu},       {"lidar", info.has_lidar},
                  {"stereo", info.has_stereo}, {"odometry", info.has_odometry},
                  {"gnss", info.has_gnss},     {"label", info.has_labels},
                  {"color", info.has_color},   {"sonar", info.has_sonar}};
  j["has_times"] = info.has_times;
  j["ground_truth"] = {{"path", info.ground_truth_path}, {"format", info.ground_truth_format}};
  j["file_counts"] = info.counts;
  nlohmann::json streams = nlohmann::json::object();
  for (const auto& [kind, s] : stats) {
    streams[kind] = {{"count", s.count},
                     {"first_stamp_ns", s.first_ns},
                     {"last_stamp_ns", s.last_ns},
                     {"duration_s", s.DurationS()},
                     {"rate_hz", s.RateHz()}};
    if (kind == "lidar") streams[kind]["points"] = s.points;
    const io::StampStats& st = stream_stamps[kind];
    streams[kind]["period_s"] = st.period_s;
    streams[kind]["gaps"] = EventJson(st.gaps);
    streams[kind]["rate_changes"] = EventJson(st.rate_changes);
    if (const auto file = file_stamps.find(kind); file != file_stamps.end()) {
      streams[kind]["file_backward"] = EventJson(file->second.backward);
      streams[kind]["file_backward"]["row"] = file->second.backward.index + 1;
    }
    if (kind == "stereo" || kind == "label" || kind == "color") {
      streams[kind]["width_px"] = s.width;
      streams[kind]["height_px"] = s.height;
    }
  }
  j["streams"] = streams;
  j["total_measurements"] = total;
  j["warnings"] = logger->warnings();
  j["calibration"] = CalibrationJson(info.calibration);
  j["elapsed_s"] = elapsed;
  const std::filesystem::path out(args.out);
  core::WriteFileAtomically((out / "dataset_summary.json").string(), j.dump(2) + "\n");
  core::WriteFileAtomically(
      (out / "config.yaml").string(),
      core::WriteYaml(DatasetSection(options),
                      "Resolved by `fieldslam dataset info` for " + args.dataset));
  console.Out("wrote " + (out / "dataset_summary.json").string() + " and " +
              (out / "config.yaml").string());
}

}  // namespace

void AddDatasetCommand(CLI::App& app, Console& console) {
  CLI::App* dataset = app.add_subcommand(
      "dataset", "Inspect a dataset (KITTI odometry, EuRoC/ASL) through the streaming readers");
  dataset->require_subcommand(1);

  auto args = std::make_shared<InfoArgs>();
  CLI::App* info = dataset->add_subcommand(
      "info",
      "Stream the whole dataset and report per-sensor counts, first/last stamps, rates, "
      "warnings and the calibration");
  info->add_option("--dataset", args->dataset,
                   "Dataset folder: a KITTI sequence (or the folder holding sequences/), or an "
                   "EuRoC mav0 folder (or the folder holding mav0)")
      ->required();
  info->add_option("--config", args->config,
                   "Experiment YAML; only its top-level `dataset:` section is read "
                   "(e.g. configs/kitti.yaml)");
  info->add_option("--set", args->sets,
                   "Override one option, key=value with the full key, e.g. "
                   "dataset.kitti.scan_rate_hz=10 (repeatable)");
  info->add_option("--out", args->out,
                   "Folder for dataset_summary.json and the resolved config.yaml (created)");
  info->footer(
      "Examples:\n"
      "  fieldslam dataset info --dataset ../shared/data/kitti06_stereo\n"
      "  fieldslam dataset info --dataset ../shared/data/euroc_v101_excerpt \\\n"
      "      --config configs/euroc.yaml --set dataset.duration_s=5 --out runs/euroc\n\n"
      "Dataset options (--set dataset.<key>=value, or the config's dataset: section):\n" +
      core::DescribeOptions([](core::ConfigVisitor& v) {
        io::DatasetOptions defaults;
        v.Section("dataset", defaults, "dataset readers");
      }) +
      "\nExit codes: 0 ok, 3 config error, 4 bad input data (file:line in the message), "
      "5 dataset or file not found, 6 read/write failure.");
  info->callback([args, &console] { RunInfo(*args, console); });
}

}  // namespace fieldslam::apps
