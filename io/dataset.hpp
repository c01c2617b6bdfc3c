#pragma once
/// The dataset façade: options, inspection and opening of KITTI odometry and EuRoC/ASL
/// datasets and plain scan folders as one time-ordered MeasurementSource, with format
/// auto-detection (EuRoC mav0/, then a KITTI sequence, then a folder of .pcd/.ply/.bin scans;
/// io/scan_folder_source.hpp).
///
/// Policies shared by the readers (details in io/kitti_source.hpp, io/euroc_source.hpp):
///   - stamps per sensor file: duplicated or backward rows are skipped with a warning naming
///     file:line (io/stamp_checker.hpp);
///   - NaN/inf IMU rows are skipped with a warning naming file:line; NaN/inf LiDAR points are
///     dropped with one warning per scan giving the count;
///   - an unreadable or corrupt image skips its stereo frame with a warning naming the file; a
///     missing, corrupt or wrong-format label or colour image skips that frame with a warning
///     naming the file and stamp;
///   - label and colour images (EuRoC/ASL label0/, color0/) are read only when asked for
///     (`labels`, `color`); asked for and absent, they throw kNotFound; KITTI and scan folders
///     have none (a warning, the run goes on);
///   - rows with missing columns, non-numbers, truncated scans and malformed calibration throw
///     core::Error kInput naming file and line or byte offset; missing folders and files throw
///     kNotFound naming the path;
///   - scan folders: a times.txt whose stamp count differs from the scans' throws kInput naming
///     times.txt and the line; an unreadable or corrupt scan is skipped with a warning; mixed
///     scan extensions throw kInput unless `scans.extension` picks one.

#include <cstddef>
#include <map>
#include <memory>
#include <string>

#include "core/calibration.hpp"
#include "core/config.hpp"
#include "core/logger.hpp"
#include "io/euroc_source.hpp"
#include "io/measurement_source.hpp"

namespace fieldslam::io {

/// Options of the dataset readers; the `dataset:` section of an experiment config.
struct DatasetOptions {
  /// KITTI odometry specifics.
  struct KittiOptions {
    std::string sequence;        ///< Sequence id ("06") when the path holds several.
    double scan_rate_hz = 10.0;  ///< Frame rate of the index clock when times.txt is missing, Hz.
    /// Describes the fields to the config machinery (core/config.hpp).
    void Visit(core::ConfigVisitor& v) {
      v.Field("sequence", sequence,
              core::Spec("",
                         "sequence folder under sequences/ when the path holds several "
                         "(empty: the path is the sequence, or holds only one)"));
      v.Field("scan_rate_hz", scan_rate_hz,
              core::Spec("Hz",
                         "frame rate used to stamp frames by index when times.txt is "
                         "missing (a warning is logged)")
                  .Range(0.01, 1000.0));
    }
  };
  /// EuRoC / ASL specifics.
  struct EurocOptions {
    std::string imu = "imu0";                ///< IMU folder inside mav0.
    std::string left_camera = "cam0";        ///< Left camera folder inside mav0.
    std::string right_camera = "cam1";       ///< Right camera folder inside mav0.
    std::string lidar = "lidar0";            ///< LiDAR folder inside mav0 (simulator).
    std::string gnss = "gnss0";              ///< GNSS folder inside mav0 (simulator).
    std::string labels = "label0";           ///< Class-label image folder inside mav0.
    std::string color = "color0";            ///< Colour image folder inside mav0.
    std::string sonar = "sonar0";            ///< Sonar folder inside mav0 (simulator).
    long long stereo_sync_tolerance_ns = 0;  ///< Max stamp difference of a stereo pair, ns.
    /// Describes the fields to the config machinery (core/config.hpp).
    void Visit(core::ConfigVisitor& v) {
      v.Field("imu", imu, core::Spec("", "IMU sensor folder inside mav0"));
      v.Field("left_camera", left_camera, core::Spec("", "left camera folder inside mav0"));
      v.Field("right_camera", right_camera, core::Spec("", "right camera folder inside mav0"));
      v.Field("lidar", lidar,
              core::Spec("", "LiDAR folder inside mav0 (data.csv + data/ scans; simulator)"));
      v.Field("gnss", gnss, core::Spec("", "GNSS folder inside mav0 (data.csv; simulator)"));
      v.Field("labels", labels,
              core::Spec("",
                         "class-label image folder inside mav0 (data.csv + data/ 8-bit "
                         "class-id PNGs; read when dataset.labels is true)"));
      v.Field("color", color,
              core::Spec("",
                         "colour image folder inside mav0 (data.csv + data/ 8-bit colour PNGs; "
                         "read when dataset.color is true)"));
      v.Field("sonar", sonar,
              core::Spec("",
                         "sonar folder inside mav0 (data.csv + sensor.yaml; the simulator's "
                         "field world; read when dataset.sonar is true)"));
      v.Field("stereo_sync_tolerance_ns", stereo_sync_tolerance_ns,
              core::Spec("ns",
                         "largest |t_left - t_right| paired into one stereo frame "
                         "(0: equal stamps only); unpaired frames are skipped")
                  .Range(0.0, 1e9));
    }
  };

  /// Plain scan folders (io/scan_folder_source.hpp).
  struct ScanFolderOptions {
    double scan_rate_hz = 10.0;      ///< Scan rate stamping scans by index without times.txt, Hz.
    std::string extension = "auto";  ///< Scan files: "pcd", "ply", "bin", "auto" = the only kind.
    /// Describes the fields to the config machinery (core/config.hpp).
    void Visit(core::ConfigVisitor& v) {
      v.Field("scan_rate_hz", scan_rate_hz,
              core::Spec("Hz",
                         "scan rate used to stamp scans by file order when the folder has no "
                         "times.txt (a warning is logged)")
                  .Range(0.01, 1000.0));
      v.Field("extension", extension,
              core::Spec("",
                         "scan files to read (auto: the folder's only kind; a folder mixing "
                         "kinds is an error)")
                  .Choices({"auto", "pcd", "ply", "bin"}));
    }
  };

  /// Odometry datasets: another system's trajectory plus a GNSS log (io/odometry_source.hpp).
  struct OdometryFiles {
    std::string trajectory;           ///< Trajectory file (TUM, KITTI poses, EuRoC csv).
    std::string times;                ///< Stamps of KITTI poses (s, one per line).
    std::string gnss;                 ///< GNSS log; empty = found in the folder.
    std::string gnss_clock = "same";  ///< "same" or "first_pose".
    /// Describes the fields to the config machinery (core/config.hpp).
    void Visit(core::ConfigVisitor& v) {
      v.Field("trajectory", trajectory,
              core::Spec("",
                         "the odometry's trajectory (TUM, KITTI poses or EuRoC csv; relative "
                         "paths from the dataset folder), yielded as relative-pose "
                         "measurements for the odometry frontend"));
      v.Field("times", times,
              core::Spec("", "stamps of KITTI poses, one per line in s (KITTI's times.txt)"));
      v.Field("gnss", gnss,
              core::Spec("",
                         "GNSS log: a position log (time, x, y, z columns; local metric "
                         "frame) or an ASL gnss csv; empty: the folder's gnss0/data.csv or "
                         "its only position log"));
      v.Field("gnss_clock", gnss_clock,
              core::Spec("",
                         "same: the log's stamps are on the odometry's clock; first_pose: "
                         "shifted so the first fix has the first pose's stamp (the GNSS "
                         "frontend estimates the rest: gnss.estimate_time_offset)")
                  .Choices({"same", "first_pose"}));
    }
  };

  std::string format = "auto";  ///< "auto", "kitti", "euroc", "scans" or "odometry".
  bool lidar = true;            ///< Yield LiDAR scans when the dataset has them.
  bool stereo = true;           ///< Yield stereo frames when the dataset has them.
  bool imu = true;              ///< Yield IMU samples when the dataset has them.
  bool gnss = true;             ///< Yield GNSS fixes when the dataset has them.
  bool labels = false;          ///< Yield class-label images (EuRoC/ASL <labels>/ must exist).
  bool color = false;           ///< Yield colour images (EuRoC/ASL <color>/ must exist).
  bool sonar = false;           ///< Yield sonar ranges when the dataset has them (mav0/sonar0).
  bool decode_images = true;    ///< Decode image pixels (false: frames carry file paths only).
  double start_s = 0.0;         ///< Skip this long after the first stamp, s.
  double duration_s = 0.0;      ///< Stop this long after start_s, s (0: to the end).
  std::string ground_truth;     ///< Ground-truth file overriding the located one ("" = auto).
  KittiOptions kitti;           ///< KITTI odometry options.
  EurocOptions euroc;           ///< EuRoC / ASL options.
  ScanFolderOptions scans;      ///< Plain scan folder options.
  OdometryFiles odometry;       ///< Odometry dataset files.

  /// Describes the fields to the config machinery (core/config.hpp).
  void Visit(core::ConfigVisitor& v) {
    v.Field("format", format,
            core::Spec("",
                       "dataset layout; auto detects mav0/ (euroc), a KITTI sequence, or a "
                       "folder of .pcd/.ply/.bin scans (scans); odometry: another system's "
                       "trajectory plus a GNSS log (dataset.odometry)")
                .Choices({"auto", "kitti", "euroc", "scans", "odometry"}));
    v.Field("lidar", lidar,
            core::Spec("",
                       "read LiDAR scans (KITTI velodyne/, mav0/lidar0/ of simulated data, "
                       "scan folders)"));
    v.Field("stereo", stereo, core::Spec("", "read stereo image pairs"));
    v.Field("imu", imu, core::Spec("", "read IMU samples (EuRoC imu0/)"));
    v.Field("gnss", gnss, core::Spec("", "read GNSS fixes (mav0/gnss0/ of simulated datasets)"));
    v.Field("labels", labels,
            core::Spec("",
                       "read class-label images (mav0/label0/, one class-id PNG per camera "
                       "frame, as a segmentation network writes them) for the semantic mapper"));
    v.Field("color", color,
            core::Spec("",
                       "read colour images (mav0/color0/) for the semantic mapper's classical "
                       "labeler"));
    v.Field("sonar", sonar,
            core::Spec("",
                       "read sonar ranges (mav0/sonar0/ of simulated field datasets) for the "
                       "plant mapper (fieldslam vegetation); no estimator uses them"));
    v.Field("decode_images", decode_images,
            core::Spec("",
                       "decode image pixels; false yields frames with file paths only "
                       "(fast inspection)"));
    v.Field("start_s", start_s,
            core::Spec("s", "skip measurements earlier than the first stamp + start_s").Min(0.0));
    v.Field("duration_s", duration_s,
            core::Spec("s", "stop after this long from the window start (0: to the end)").Min(0.0));
    v.Field("ground_truth", ground_truth,
            core::Spec("",
                       "ground-truth trajectory file (a relative path not found from the "
                       "working folder is taken from the dataset folder); empty: poses/XX.txt "
                       "beside sequences/ (KITTI) or mav0/state_groundtruth_estimate0/data.csv "
                       "(EuRoC)"));
    v.Section("kitti", kitti, "KITTI odometry sequences");
    v.Section("euroc", euroc, "EuRoC / ASL mav0 datasets");
    v.Section("scans", scans, "plain folders of .pcd/.ply/.bin scans (optional times.txt)");
    v.Section("odometry", odometry,
              "odometry datasets: another system's trajectory plus a GNSS log");
  }
};

/// What a dataset holds, found without streaming it.
struct DatasetInfo {
  std::string format;                      ///< "kitti", "euroc", "scans" or "odometry".
  std::string path;                        ///< The resolved sequence / mav0 folder.
  core::SensorRigCalibration calibration;  ///< Calibration from the dataset's files.
  bool has_lidar = false;                  ///< The dataset has LiDAR scans.
  bool has_stereo = false;                 ///< The dataset has stereo pairs.
  bool has_imu = false;                    ///< The dataset has IMU samples.
  bool has_gnss = false;                   ///< The dataset has GNSS fixes.
  bool has_odometry = false;               ///< The dataset has another system's odometry.
  bool has_labels = false;                 ///< The dataset has class-label images.
  bool has_color = false;                  ///< The dataset has colour images.
  bool has_sonar = false;                  ///< The dataset has sonar ranges (mav0/sonar0).
  bool has_times = true;                   ///< Stamps come from the data (false: KITTI index).
  std::string ground_truth_path;           ///< Ground-truth file, empty when none.
  std::string ground_truth_format;         ///< "kitti", "euroc" or empty (io/trajectory_io.hpp).
  /// Stamps of a KITTI ground truth when not the sequence's times.txt (odometry datasets).
  std::string ground_truth_times_path;
  /// Items per sensor kind ("imu", "lidar", "stereo", "gnss", "label", "color", "sonar",
  /// "odometry") in
  /// the files,
  /// before any skipping.
  std::map<std::string, std::size_t> counts;
};

/// The EuRoC/ASL sensor folder names of the options (dataset.euroc.*).
EurocSensorNames EurocNamesOf(const DatasetOptions& options);

/// The format of a dataset folder ("kitti", "euroc" or "scans") for options.format "auto",
/// else the option itself. Throws kNotFound when the path is missing, kInput when it is none.
std::string DetectDatasetFormat(const std::string& path, const DatasetOptions& options = {});

/// Inspects a dataset: layout, calibration, ground truth and cheap counts (file listings and
/// csv line counts; images are opened only to learn the KITTI image size).
DatasetInfo InspectDataset(const std::string& path, const DatasetOptions& options = {});

/// Opens a dataset as one time-ordered stream of the selected sensors.
std::unique_ptr<MeasurementSource> OpenDataset(const std::string& path,
                                               const DatasetOptions& options = {},
                                               core::LoggerPtr logger = core::NullLogger());

}  // namespace fieldslam::io
