#include "io/dataset.hpp"

#include <filesystem>
#include <system_error>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/euroc_source.hpp"
#include "io/image_io.hpp"
#include "io/kitti_source.hpp"
#include "io/line_reader.hpp"
#include "io/manifest.hpp"
#include "io/merged_source.hpp"
#include "io/odometry_source.hpp"
#include "io/scan_folder_source.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::io {
namespace fs = std::filesystem;
namespace {

OdometryDatasetOptions OdometryOptionsOf(const DatasetOptions& options) {
  OdometryDatasetOptions o;
  o.trajectory = options.odometry.trajectory;
  o.times = options.odometry.times;
  o.gnss = options.odometry.gnss;
  o.gnss_clock = options.odometry.gnss_clock;
  o.gnss_enabled = options.gnss;
  o.start_s = options.start_s;
  o.duration_s = options.duration_s;
  return o;
}

// A relative path that is not there from the working folder is taken from the dataset folder
// (a config written for one dataset names its ground truth beside it).
void ApplyGroundTruthOverride(const std::string& dataset, const DatasetOptions& options,
                              DatasetInfo& info) {
  if (options.ground_truth.empty()) return;
  std::error_code ec;
  fs::path path = options.ground_truth;
  if (!fs::is_regular_file(path, ec) && path.is_relative() &&
      fs::is_regular_file(fs::path(dataset) / path, ec)) {
    path = (fs::path(dataset) / path).lexically_normal();
  }
  if (!fs::is_regular_file(path, ec)) {
    core::ThrowNotFound(options.ground_truth, "ground-truth file does not exist");
  }
  info.ground_truth_path = path.string();
  info.ground_truth_format = ToString(SniffTrajectoryFormat(info.ground_truth_path));
}

}  // namespace

EurocSensorNames EurocNamesOf(const DatasetOptions& options) {
  EurocSensorNames names;
  names.imu = options.euroc.imu;
  names.left_camera = options.euroc.left_camera;
  names.right_camera = options.euroc.right_camera;
  names.lidar = options.euroc.lidar;
  names.gnss = options.euroc.gnss;
  names.labels = options.euroc.labels;
  names.color = options.euroc.color;
  names.sonar = options.euroc.sonar;
  return names;
}

std::string DetectDatasetFormat(const std::string& path, const DatasetOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) core::ThrowNotFound(path, "dataset folder does not exist");
  CheckManifestComplete(path);
  if (options.format == "kitti" || options.format == "euroc" || options.format == "scans" ||
      options.format == "odometry") {
    return options.format;
  }
  if (options.format != "auto") {
    core::ErrorLocation location;
    location.key = "dataset.format";
    throw core::Error(
        core::ErrorKind::kConfig, location,
        "unknown format '" + options.format + "' (expected auto, kitti, euroc, scans, odometry)");
  }
  if (LooksLikeEuroc(path)) return "euroc";
  if (LooksLikeKitti(path)) return "kitti";
  if (LooksLikeScanFolder(path)) return "scans";
  if (!options.odometry.trajectory.empty()) return "odometry";
  core::ThrowInput(path, std::nullopt,
                   "not a dataset folder: neither EuRoC (mav0/), KITTI (calib.txt, "
                   "velodyne/, image_0/ or sequences/XX/) nor a folder of .pcd/.ply/.bin scans "
                   "(for another system's trajectory plus a GNSS log, set "
                   "dataset.format: odometry and dataset.odometry.trajectory)");
}

DatasetInfo InspectDataset(const std::string& path, const DatasetOptions& options) {
  DatasetInfo info;
  info.format = DetectDatasetFormat(path, options);
  if (info.format == "odometry") {
    const OdometryDatasetLayout layout = FindOdometryLayout(path, OdometryOptionsOf(options));
    info.path = layout.folder;
    info.calibration.body_frame = "body";
    info.has_odometry = true;
    info.has_gnss = !layout.gnss.empty();
    info.counts["odometry"] = CountOdometryPoses(layout);
    if (info.has_gnss) {
      info.counts["gnss"] = CountDataLines(layout.gnss) - (layout.gnss_format == "asl" ? 0 : 1);
    }
    ApplyGroundTruthOverride(path, options, info);
    if (info.ground_truth_format == "kitti") info.ground_truth_times_path = layout.times;
    return info;
  }
  if (info.format == "scans") {
    const ScanFolderLayout layout = FindScanFolderLayout(path, options.scans.extension);
    ReadScanFolderStamps(layout, options.scans.scan_rate_hz, core::NullLogger());  // validates
    info.path = layout.folder;
    info.calibration.body_frame = "lidar";
    info.calibration.T_body_sensor["lidar"] = core::SE3::Identity();
    info.has_lidar = true;
    info.has_times = !layout.times_path.empty();
    info.counts["lidar"] = layout.scans.size();
  } else if (info.format == "kitti") {
    const KittiLayout layout = FindKittiLayout(path, options.kitti.sequence);
    info.path = layout.sequence_dir;
    int width = 0, height = 0;
    if (!layout.left_images.empty()) {
      if (const auto size = ImageSize(layout.left_images.front())) {
        width = size->first;
        height = size->second;
      }
    }
    if (!layout.calib_path.empty()) {
      info.calibration = ToRigCalibration(ReadKittiCalibration(layout.calib_path), width, height);
    } else {
      info.calibration.body_frame = "cam0";
    }
    info.has_lidar = !layout.scans.empty();
    info.has_stereo = !layout.left_images.empty() && !layout.right_dir.empty();
    info.has_times = !layout.times_path.empty();
    if (info.has_lidar) info.counts["lidar"] = layout.scans.size();
    if (info.has_stereo) info.counts["stereo"] = layout.left_images.size();
    if (!info.has_times) info.calibration.camera_rate_hz = options.kitti.scan_rate_hz;
    if (!layout.ground_truth_path.empty()) {
      info.ground_truth_path = layout.ground_truth_path;
      info.ground_truth_format = "kitti";
    }
  } else {
    const EurocSensorNames names = EurocNamesOf(options);
    const EurocLayout layout = FindEurocLayout(path, names);
    info.path = layout.mav0_dir;
    info.calibration = ReadEurocCalibration(layout, names);
    info.has_imu = !layout.imu_csv.empty();
    info.has_stereo = !layout.left_csv.empty() && !layout.right_csv.empty();
    info.has_lidar = !layout.lidar_csv.empty();
    info.has_gnss = !layout.gnss_csv.empty();
    info.has_labels = !layout.labels_csv.empty();
    info.has_color = !layout.color_csv.empty();
    info.has_sonar = !layout.sonar_csv.empty();
    if (info.has_imu) info.counts["imu"] = CountDataLines(layout.imu_csv);
    if (info.has_lidar) info.counts["lidar"] = CountDataLines(layout.lidar_csv);
    if (info.has_gnss) info.counts["gnss"] = CountDataLines(layout.gnss_csv);
    if (info.has_labels) info.counts["label"] = CountDataLines(layout.labels_csv);
    if (info.has_color) info.counts["color"] = CountDataLines(layout.color_csv);
    if (info.has_sonar) info.counts["sonar"] = CountDataLines(layout.sonar_csv);
    if (info.has_stereo) {
      info.counts["stereo"] =
          std::min(CountDataLines(layout.left_csv), CountDataLines(layout.right_csv));
    }
    if (!layout.ground_truth_csv.empty()) {
      info.ground_truth_path = layout.ground_truth_csv;
      info.ground_truth_format = "euroc";
    }
  }
  ApplyGroundTruthOverride(path, options, info);
  return info;
}

std::unique_ptr<MeasurementSource> OpenDataset(const std::string& path,
                                               const DatasetOptions& options,
                                               core::LoggerPtr logger) {
  if (!logger) logger = core::NullLogger();
  const std::string format = DetectDatasetFormat(path, options);
  if (format != "euroc" && (options.labels || options.color)) {
    logger->Warn(path + ": " + format +
                 " datasets have no label or colour images; dataset.labels/color ignored");
  }
  if (format == "odometry") {
    const OdometryDatasetOptions odometry = OdometryOptionsOf(options);
    return OpenOdometryDataset(FindOdometryLayout(path, odometry), odometry, logger);
  }
  if (format == "scans") {
    ScanFolderSourceOptions scans;
    scans.extension = options.scans.extension;
    scans.scan_rate_hz = options.scans.scan_rate_hz;
    scans.start_s = options.start_s;
    scans.duration_s = options.duration_s;
    if (!options.lidar) {
      logger->Warn(path +
                   ": a scan folder holds only LiDAR scans and dataset.lidar is false; "
                   "nothing to read");
      return std::make_unique<MergedSource>(std::vector<std::unique_ptr<StampedStream>>{});
    }
    return OpenScanFolder(path, scans, logger);
  }
  if (format == "kitti") {
    KittiSourceOptions kitti;
    kitti.sequence = options.kitti.sequence;
    kitti.scan_rate_hz = options.kitti.scan_rate_hz;
    kitti.lidar = options.lidar;
    kitti.stereo = options.stereo;
    kitti.decode_images = options.decode_images;
    kitti.start_s = options.start_s;
    kitti.duration_s = options.duration_s;
    return OpenKitti(path, kitti, logger);
  }
  EurocSourceOptions euroc;
  euroc.names = EurocNamesOf(options);
  euroc.imu = options.imu;
  euroc.stereo = options.stereo;
  euroc.lidar = options.lidar;
  euroc.gnss = options.gnss;
  euroc.labels = options.labels;
  euroc.color = options.color;
  euroc.sonar = options.sonar;
  euroc.decode_images = options.decode_images;
  euroc.stereo_sync_tolerance_ns = options.euroc.stereo_sync_tolerance_ns;
  euroc.start_s = options.start_s;
  euroc.duration_s = options.duration_s;
  // A dataset without one of the selected sensors just yields the others (label and colour
  // images excepted: asked for, they must be there).
  const EurocLayout layout = FindEurocLayout(path, euroc.names);
  euroc.imu = euroc.imu && !layout.imu_csv.empty();
  euroc.stereo = euroc.stereo && !layout.left_csv.empty() && !layout.right_csv.empty();
  return OpenEuroc(path, euroc, logger);
}

}  // namespace fieldslam::io
