#pragma once
/// EuRoC / ASL datasets: a `mav0` folder with imu0/data.csv (ns, gyro xyz rad/s, accel xyz
/// m/s^2), cam0/ and cam1/ data.csv (ns, file name) + data/ images, each sensor's sensor.yaml,
/// and state_groundtruth_estimate0/data.csv (located, not read); the simulator's lidar0/ and
/// gnss0/ when present, and its label0/ (class-label images) and color0/ (colour images) when
/// asked for (io/asl_streams.hpp).
///
/// Rows: lines starting with '#' are headers, blank lines are ignored; a row with fewer columns
/// than expected or a non-number throws kInput naming file:line and the expected count. Stamp
/// order follows io/stamp_checker.hpp (duplicated or backward rows skipped with a warning), the
/// IMU's io/asl_stamps.hpp (the same, at most four warnings per run of such rows, and a clock that
/// jumps back and runs on is re-based with one warning naming file:line and the stamp). IMU rows
/// with NaN/inf values are skipped with a warning naming file:line. cam0 and cam1 rows are paired
/// by equal stamps (within stereo_sync_tolerance_ns); an unpaired frame is skipped with a warning;
/// an unreadable image skips its frame with a warning naming the file.

#include <memory>
#include <string>

#include "core/calibration.hpp"
#include "core/logger.hpp"
#include "io/measurement_source.hpp"
#include "io/merged_source.hpp"

namespace fieldslam::io {

/// The files of one EuRoC mav0 folder, found without reading them (empty strings when absent).
struct EurocLayout {
  std::string mav0_dir;          ///< The mav0 folder.
  std::string imu_csv;           ///< <imu>/data.csv.
  std::string imu_yaml;          ///< <imu>/sensor.yaml.
  std::string left_csv;          ///< <left camera>/data.csv.
  std::string left_yaml;         ///< <left camera>/sensor.yaml.
  std::string left_data_dir;     ///< <left camera>/data.
  std::string right_csv;         ///< <right camera>/data.csv.
  std::string right_yaml;        ///< <right camera>/sensor.yaml.
  std::string right_data_dir;    ///< <right camera>/data.
  std::string ground_truth_csv;  ///< state_groundtruth_estimate0/data.csv.
  std::string lidar_csv;         ///< <lidar>/data.csv (simulator datasets).
  std::string lidar_data_dir;    ///< <lidar>/data.
  std::string gnss_csv;          ///< <gnss>/data.csv (simulator datasets).
  std::string lidar_yaml;        ///< <lidar>/sensor.yaml (T_BS), when present.
  std::string gnss_yaml;         ///< <gnss>/sensor.yaml (T_BS translation = lever arm).
  std::string labels_csv;        ///< <labels>/data.csv (class-label images).
  std::string labels_data_dir;   ///< <labels>/data.
  std::string labels_yaml;       ///< <labels>/sensor.yaml (camera fields, label_image: true).
  std::string color_csv;         ///< <color>/data.csv (colour images).
  std::string color_data_dir;    ///< <color>/data.
  std::string color_yaml;        ///< <color>/sensor.yaml (camera fields, color_image: true).
  std::string sonar_csv;         ///< <sonar>/data.csv (simulator datasets; io/sonar_stream.hpp).
  std::string sonar_yaml;        ///< <sonar>/sensor.yaml (T_BS, cone_deg, range limits).
};

/// Folder names of the sensors inside mav0.
struct EurocSensorNames {
  std::string imu = "imu0";           ///< IMU folder.
  std::string left_camera = "cam0";   ///< Left camera folder.
  std::string right_camera = "cam1";  ///< Right camera folder.
  std::string lidar = "lidar0";       ///< LiDAR folder (io/asl_streams.hpp).
  std::string gnss = "gnss0";         ///< GNSS folder (io/asl_streams.hpp).
  std::string labels = "label0";      ///< Class-label image folder (io/asl_streams.hpp).
  std::string color = "color0";       ///< Colour image folder (io/asl_streams.hpp).
  std::string sonar = "sonar0";       ///< Sonar folder (io/sonar_stream.hpp).
};

/// True when `path` is a mav0 folder or holds one.
bool LooksLikeEuroc(const std::string& path);

/// Finds the files of `path` (the mav0 folder or the folder holding it). Throws kNotFound
/// naming the path when there is no mav0 folder.
EurocLayout FindEurocLayout(const std::string& path, const EurocSensorNames& names = {});

/// Calibration from the sensor.yaml files present: stereo rig (T_left_right from the two
/// T_BS), IMU noise, T_body_sensor with body = the IMU frame (EuRoC's B), and `cameras` (the
/// intrinsics of cam0, cam1 and of the label and colour cameras, by folder name). Throws kInput
/// naming file:line for malformed YAML or a field of the wrong shape.
core::SensorRigCalibration ReadEurocCalibration(const EurocLayout& layout,
                                                const EurocSensorNames& names = {});

/// What an EuRoC source yields.
struct EurocSourceOptions {
  EurocSensorNames names;                  ///< Sensor folders.
  bool imu = true;                         ///< Yield ImuSamples.
  bool stereo = true;                      ///< Yield StereoFrames.
  bool lidar = true;                       ///< Yield LidarScans when <lidar>/ exists.
  bool gnss = true;                        ///< Yield GnssFixes when <gnss>/ exists.
  bool labels = false;                     ///< Yield LabelImages (<labels>/ must exist).
  bool color = false;                      ///< Yield ColorImages (<color>/ must exist).
  bool sonar = false;                      ///< Yield SonarRanges when <sonar>/ exists.
  bool decode_images = true;               ///< Load pixels (false: paths only).
  long long stereo_sync_tolerance_ns = 0;  ///< Max |t_cam0 - t_cam1| of a pair, ns.
  double start_s = 0.0;                    ///< Window start after the first stamp, s.
  double duration_s = 0.0;                 ///< Window length, s (0 = to the end).
};

/// The IMU rows of a data.csv as a stream (exposed for tests and other ASL-style readers).
std::unique_ptr<StampedStream> OpenEurocImuStream(const std::string& csv_path,
                                                  core::LoggerPtr logger);

/// Opens an EuRoC dataset as one time-ordered stream (at equal stamps: IMU, stereo, label,
/// colour, LiDAR, GNSS). Throws kNotFound naming the data.csv when a selected IMU, camera,
/// label or colour sensor has none.
std::unique_ptr<MeasurementSource> OpenEuroc(const std::string& path,
                                             const EurocSourceOptions& options,
                                             core::LoggerPtr logger = core::NullLogger());

}  // namespace fieldslam::io
